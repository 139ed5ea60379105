// animat.evolve: `animat evolve` itself (tools/src/evolve_run.hpp, the command's batch runner:
// run directories, checkpoints, resume, signals), called with the command's options.
#include "bindings.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <csignal>

#include "command.hpp"
#include "evolve_run.hpp"

namespace animat::python {

void bind_evolve(py::module_& m) {
  m.def(
      "_evolve",
      [](std::optional<std::string> stage, std::optional<std::string> from_, std::optional<std::string> scene,
         const py::object& set, std::optional<std::string> backend, std::optional<std::uint64_t> seed, std::size_t runs,
         std::optional<std::size_t> generations, std::optional<std::size_t> population,
         std::optional<std::size_t> children, std::optional<double> p_xover, std::optional<double> p_mut,
         std::optional<double> mutation_range, std::size_t threads, const std::filesystem::path& out, bool resume,
         bool render) {
        tools::evolve::EvolveOptions o;
        o.stage = stage;
        o.from = from_.value_or("");
        o.scene = scene.value_or("");
        o.sets = override_list(set);
        o.backend = backend;
        o.seed = seed;
        o.runs = runs;
        o.runs_given = true;
        o.given.generations = generations;
        o.given.population = population;
        o.given.children = children;
        o.given.p_xover = p_xover;
        o.given.p_mut = p_mut;
        o.given.mutation_range = mutation_range;
        o.threads = threads;
        o.out = out.string();
        o.resume = resume;
        o.render = render;
        int status = 0;
        try {
          py::gil_scoped_release release;
          status = tools::evolve::run_evolve(o);
        } catch (const tools::UserError& e) {
          throw py::value_error(e.what());
        } catch (const scenes::jobs::JobError& e) {  // a job the runner refuses (an earlier result, a lock)
          throw py::value_error(e.what());
        }
        // The runner stops cleanly on SIGINT (its checkpoint intact) and says so by its status;
        // to Python that is a KeyboardInterrupt.
        if (status == 128 + SIGINT) {
          PyErr_SetNone(PyExc_KeyboardInterrupt);
          throw py::error_already_set();
        }
        return status;
      },
      py::kw_only(), py::arg("stage") = py::none(), py::arg("from_") = py::none(), py::arg("scene") = py::none(),
      py::arg("set") = py::none(), py::arg("backend") = py::none(), py::arg("seed") = py::none(), py::arg("runs") = 1,
      py::arg("generations") = py::none(), py::arg("population") = py::none(), py::arg("children") = py::none(),
      py::arg("p_xover") = py::none(), py::arg("p_mut") = py::none(), py::arg("mutation_range") = py::none(),
      py::arg("threads") = 1, py::arg("out"), py::arg("resume") = false, py::arg("render") = true);
}

}  // namespace animat::python
