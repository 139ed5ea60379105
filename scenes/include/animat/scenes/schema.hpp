#pragma once
// The scene schema as documentation: every key a scene file or `--set` accepts, generated from
// the same table the loader validates with, so `animat simulate --list-keys`, `--help` and the
// loader cannot disagree.
#include <optional>
#include <string>
#include <vector>

#include "animat/scenes/scene.hpp"

namespace animat::scenes {

struct KeyDoc {
  std::string key;    // dotted path, e.g. "drive.global", "neural.connections[3].weight"
  std::string type;   // "number", "integer", "bool", "string", "integer array"
  std::string unit;   // SI unit, or "-" for dimensionless
  std::string value;  // the value in the scene it was generated from (defaults: default_scene())
  std::string range;  // allowed values, e.g. "[0, 10]", "(0, 0.01]", "EIN|CIN|LIN|MN"
  std::string tag;    // confidence tag and source (docs/manual.md, "Scene keys"), e.g. "[I] paper §2"
  std::string meaning;
};

// Every key of `scene` (connection entries are listed per index, as --set addresses them).
std::vector<KeyDoc> scene_keys(const Scene& scene);

// The keys as an aligned text table, one per line.
std::string format_keys(const std::vector<KeyDoc>& keys);

// The keys as Markdown tables (docs/manual.md is generated from this): one table of keys, where
// the entries of each array of tables appear once with "[i]", then one table per array listing
// its entries' values.
std::string format_keys_markdown(const std::vector<KeyDoc>& keys);

// The scene key of a field the engine or neural layer reported as bad (ParameterError's owner
// and field, e.g. "medium", "water.counter_flow.width_m" → "medium.counter_flow.width_m"), or
// none if no scene key sets it.
std::optional<std::string> key_for_field(const std::string& owner, const std::string& field);

// Every key that table maps to (array entries at index 0): each must be a schema key.
std::vector<std::string> field_table_keys();

}  // namespace animat::scenes
