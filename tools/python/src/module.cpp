// `import animat`: the compiled part, animat._animat; animat/__init__.py adds the pure-Python
// conveniences (named trace arrays, the Gymnasium-style environments).
#include "bindings.hpp"

#include "animat/scenes/output.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::python {

py::object to_python(const nlohmann::ordered_json& j) {
  static const py::object* loads = new py::object(py::module_::import("json").attr("loads"));
  return (*loads)(j.dump());
}

namespace {

std::string value_text(const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::int_>(v)) return py::str(v).cast<std::string>();
  if (py::isinstance<py::float_>(v)) return ga::exact_text(v.cast<double>());
  if (py::isinstance<py::str>(v)) return v.cast<std::string>();
  if (py::isinstance<py::sequence>(v)) {
    std::string out = "[";
    for (const auto& item : v.cast<py::sequence>()) out += (out.size() > 1 ? ", " : "") + value_text(item);
    return out + "]";
  }
  // numpy scalars and the like: as their Python number.
  if (py::hasattr(v, "item")) return value_text(v.attr("item")());
  throw py::type_error("a scene value is a bool, a number, a string or a list of them, not " +
                       py::str(py::type::handle_of(v)).cast<std::string>());
}

}  // namespace

std::vector<std::string> override_list(const py::object& set) {
  std::vector<std::string> out;
  if (set.is_none()) return out;
  if (py::isinstance<py::dict>(set)) {
    for (const auto& [k, v] : set.cast<py::dict>()) out.push_back(k.cast<std::string>() + "=" + value_text(v));
    return out;
  }
  if (py::isinstance<py::str>(set)) return {set.cast<std::string>()};
  for (const auto& item : set.cast<py::sequence>()) out.push_back(item.cast<std::string>());
  return out;
}

scenes::Scene run_scene(const scenes::Scene& scene, const std::optional<double>& duration,
                        const std::optional<std::string>& backend, double max_steps) {
  scenes::Scene s = scene;
  if (backend) scenes::apply_override(s, "mechanics.backend=" + *backend, "backend");
  if (duration) scenes::apply_override(s, "simulation.duration_s=" + ga::exact_text(*duration), "duration");
  scenes::check_step_budget(s, max_steps, "max_steps");
  if (auto warning = scenes::fit_analysis_window(s))
    if (PyErr_WarnEx(PyExc_UserWarning, warning->c_str(), 2) < 0) throw py::error_already_set();  // warnings as errors
  return s;
}

void check_python_signals() {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
}

py::array_t<double> readonly_view(const double* data, std::vector<py::ssize_t> shape,
                                  std::vector<py::ssize_t> strides_bytes, const py::handle& owner) {
  py::array_t<double> a(std::move(shape), std::move(strides_bytes), data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

void bind_errors(py::module_& m) {
  // SceneError carries the parts of the loader's message: key, file and line (None where the
  // error does not know them).
  static py::handle scene_error = PyErr_NewExceptionWithDoc(
      "animat.SceneError",
      "Bad scene input: a syntax error, an unknown key, a wrong type, a value out of range, a missing file.\n"
      "Attributes: key (the dotted key at fault), file (the scene file, or where an override came from), "
      "line (1-based); each None when the error does not know it.",
      PyExc_ValueError, nullptr);
  m.attr("SceneError") = scene_error;
  static py::handle output_error = PyErr_NewExceptionWithDoc(
      "animat.OutputError", "A file could not be written; the message names it.", PyExc_OSError, nullptr);
  m.attr("OutputError") = output_error;
  static py::handle trace_error =
      PyErr_NewExceptionWithDoc("animat.TraceError", "Bad or missing trace input.", PyExc_ValueError, nullptr);
  m.attr("TraceError") = trace_error;
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const scenes::SceneError& e) {
      py::object err = py::reinterpret_borrow<py::object>(scene_error)(e.what());
      err.attr("key") = e.key.empty() ? py::object(py::none()) : py::object(py::str(e.key));
      err.attr("file") = e.file.empty() ? py::object(py::none()) : py::object(py::str(e.file));
      err.attr("line") = e.line > 0 ? py::object(py::int_(e.line)) : py::object(py::none());
      PyErr_SetObject(scene_error.ptr(), err.ptr());
    } catch (const scenes::OutputError& e) {
      PyErr_SetString(output_error.ptr(), e.what());
    } catch (const scenes::TraceError& e) {
      PyErr_SetString(trace_error.ptr(), e.what());
    }
  });
}

}  // namespace animat::python

PYBIND11_MODULE(_animat, m) {
  namespace ap = animat::python;
  m.doc() =
      "animat: Ekeberg's lamprey CPG and the salamander's, on a rigid-link body in water or on ground "
      "(docs/python.md)";
  ap::bind_errors(m);
  ap::bind_scene(m);
  ap::bind_run(m);
  ap::bind_experiment(m);
  ap::bind_stage(m);
  ap::bind_render(m);
  ap::bind_evolve(m);
}
