#pragma once
// The pieces of the animat Python module (docs/python.md), one file per part: scenes and keys
// (scene.cpp), runs, comparisons and sweeps (run.cpp), stepping (experiment.cpp), the stage
// problems (stage.cpp), strips and plots (render.cpp), the command's evolution runner (evolve.cpp). The work is all in
// the libraries; these files convert between Python and C++ and release the GIL while C++ runs.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "animat/ga/number_text.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/trace.hpp"

namespace animat::python {

namespace py = pybind11;

void bind_errors(py::module_& m);
void bind_scene(py::module_& m);
void bind_run(py::module_& m);
void bind_experiment(py::module_& m);
void bind_stage(py::module_& m);
void bind_render(py::module_& m);
void bind_evolve(py::module_& m);

// A JSON document as Python objects (dict, list, float, ...), through Python's json module: the
// document's numbers are printed in their shortest exact form, so every double arrives unchanged.
py::object to_python(const nlohmann::ordered_json& j);

// Overrides as the loader takes them ("dotted.key=value"), from a dict {key: value} (a bool, a
// number, a string or a list of them) or a list of "key=value" strings; None gives none.
std::vector<std::string> override_list(const py::object& set);

// The scene of a run as `animat simulate` makes it from its options (tools/src/scene_options.cpp):
// the scene, then `backend` (mechanics.backend), then `duration` (simulation.duration_s), each
// validated, the step budget checked, and the analysis window fitted to a short run (its warning
// goes to Python's warnings).
scenes::Scene run_scene(const scenes::Scene& scene, const std::optional<double>& duration,
                        const std::optional<std::string>& backend, double max_steps);

// Polls Python's signal handlers (Ctrl-C) from C++ that runs without the GIL; throws
// py::error_already_set when one raised.
void check_python_signals();

// A read-only 1-D or 2-D numpy view of memory owned by `owner` (kept alive by the array).
py::array_t<double> readonly_view(const double* data, std::vector<py::ssize_t> shape,
                                  std::vector<py::ssize_t> strides_bytes, const py::handle& owner);

}  // namespace animat::python
