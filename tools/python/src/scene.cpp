// animat.Scene: a resolved, validated scene (scenes/scene.hpp), loaded with overrides; the key
// schema (scenes/schema.hpp).
#include "bindings.hpp"

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "animat/scenes/io/shipped_scenes.hpp"
#include "animat/scenes/schema.hpp"

namespace animat::python {
namespace {

py::dict key_dict(const scenes::KeyDoc& k) {
  py::dict d;
  d["key"] = k.key;
  d["type"] = k.type;
  d["unit"] = k.unit;
  d["value"] = k.value;
  d["range"] = k.range;
  d["tag"] = k.tag;
  d["meaning"] = k.meaning;
  return d;
}

py::list key_list(const scenes::Scene& scene) {
  py::list out;
  for (const auto& k : scenes::scene_keys(scene)) out.append(key_dict(k));
  return out;
}

scenes::Scene with_overrides(const scenes::Scene& scene, const py::object& set, const std::string& origin) {
  scenes::Scene s = scene;
  for (const auto& o : override_list(set)) scenes::apply_override(s, o, origin);
  return s;
}

}  // namespace

void bind_scene(py::module_& m) {
  py::class_<scenes::Scene>(m, "Scene",
                            "A scene: every key resolved from the built-in defaults, a TOML file and overrides, "
                            "validated (docs/manual.md, \"Scene keys\"). Immutable: with_() returns a changed copy.")
      .def(py::init([] { return scenes::default_scene(); }),
           "The built-in defaults: Ekeberg's 100-segment chain, no body.")
      .def_static(
          "load",
          [](const std::filesystem::path& path, const py::object& set) {
            const auto overrides = override_list(set);
            return scenes::load_scene(path, overrides);
          },
          py::arg("path"), py::arg("set") = py::none(),
          "Reads and validates a scene file, then applies `set` ({\"drive.global\": 0.5} or [\"drive.global=0.5\"]) "
          "as `animat simulate --set` does. Raises SceneError.")
      .def_static(
          "parse",
          [](const std::string& text, const std::string& name, const py::object& set) {
            return scenes::parse_scene(text, name, override_list(set));
          },
          py::arg("text"), py::arg("name") = "<text>", py::arg("set") = py::none(),
          "The same from TOML text; `name` stands for the file in messages and for resolving `base`.")
      .def("with_", &with_overrides, py::arg("set"), py::arg("origin") = "--set",
           "A copy with overrides applied ({key: value} or [\"key=value\"]) and validated. Raises SceneError.")
      .def("keys", &key_list, "Every key of this scene with its type, unit, value, range, source tag and meaning.")
      .def(
          "__getitem__",
          [](const scenes::Scene& s, const std::string& key) {
            for (const auto& k : scenes::scene_keys(s))
              if (k.key == key) return k.value;
            throw py::key_error(key + ": no such scene key (animat.keys() lists them)");
          },
          "The value of one key as the scene file would spell it, e.g. scene[\"drive.global\"] == \"0.4\".")
      .def_property_readonly("path", [](const scenes::Scene& s) { return s.path.string(); })
      .def_property_readonly("description", [](const scenes::Scene& s) { return s.description; })
      .def_property_readonly("closed_loop", &scenes::Scene::closed_loop)
      .def_property_readonly("body", [](const scenes::Scene& s) { return std::string(scenes::to_string(s.body_kind)); })
      .def_property_readonly("controller",
                             [](const scenes::Scene& s) { return std::string(scenes::to_string(s.controller)); })
      .def_property_readonly("backend",
                             [](const scenes::Scene& s) { return std::string(engine::to_string(s.backend)); })
      .def_property_readonly("segments", [](const scenes::Scene& s) { return s.cpg.segments; })
      .def_property_readonly("duration_s", [](const scenes::Scene& s) { return s.simulation.duration_s; })
      .def_property_readonly("dt_s", [](const scenes::Scene& s) { return s.simulation.dt_s; })
      .def_property_readonly(
          "origin", [](const scenes::Scene& s) { return s.origin; },
          "Where each key not at its built-in default was last set: a file or an override's origin.")
      .def("__copy__", [](const scenes::Scene& s) { return s; })
      .def("__deepcopy__", [](const scenes::Scene& s, const py::object&) { return s; })
      .def("__repr__", [](const scenes::Scene& s) {
        return "<animat.Scene " + (s.path.empty() ? std::string("(built-in)") : s.path.string()) + ": " +
               std::to_string(s.cpg.segments) + " segments, body " + scenes::to_string(s.body_kind) + ">";
      });
  m.def(
      "scenes_dir", [] { return scenes::shipped_scenes_dir().string(); },
      "The directory of the shipped scene files (lamprey_swim.toml, salamander_walk.toml, ...).");
  m.def(
      "keys",
      [](const std::optional<scenes::Scene>& scene) { return key_list(scene ? *scene : scenes::default_scene()); },
      py::arg("scene") = py::none(),
      "Every scene key (of the built-in defaults, or of `scene`): a list of dicts with key, type, unit, value, "
      "range, tag and meaning, the table `animat simulate --list-keys` prints.");
}

}  // namespace animat::python
