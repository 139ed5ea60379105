#pragma once
// The scene schema's table and the helpers the loader, the overrides, the validation and the
// generated key reference share. Private to animat_scenes: one KeySpec per leaf key.
#include <cstdint>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "animat/scenes/scene.hpp"

namespace animat::scenes::detail {

enum class Kind { Bool, Int, Number, String, IntArray, NumberArray };
using Value = std::variant<bool, std::int64_t, double, std::string, std::vector<std::int64_t>, std::vector<double>>;

struct Range {
  double lo = 0.0, hi = 0.0;
  bool lo_open = false, hi_open = false;
  bool contains(double v) const {  // false for NaN
    bool above = lo_open ? v > lo : v >= lo;
    bool below = hi_open ? v < hi : v <= hi;
    return above && below;
  }
};

struct KeySpec {
  std::string key;
  Kind kind = Kind::Number;
  std::string unit;
  std::string tag;
  std::string meaning;
  Range range;                       // Number, Int and each array element
  std::vector<std::string> choices;  // String: allowed values (empty: any)
  std::function<void(Scene&, const Value&)> set;
  std::function<Value(const Scene&)> get;
};

// The arrays of tables: a scene that lists one replaces the built-in list entirely.
struct TableArray {
  std::string key;
  std::vector<std::string> required;  // fields every entry must give
  std::function<void(Scene&, size_t)> resize;
  std::function<size_t(const Scene&)> size;  // entries the scene has now
};

// Every key of `scene`; the entries of the arrays of tables are listed per index of its lists.
std::vector<KeySpec> make_specs(const Scene& scene);
// The specs of every key outside the arrays of tables: the same for every scene, built once, so
// that looking a key up does not cost a pass over a long array's entries.
const std::vector<KeySpec>& fixed_specs();
const std::vector<TableArray>& table_arrays();

std::string fmt(double v);  // %.10g, "nan"
const char* kind_short(Kind k);
std::string allowed_text(const KeySpec& s);
// What the key must be, for messages: "a number in [0, 10]", "one of EIN|CIN|LIN|MN".
std::string requirement(const KeySpec& s);
std::string value_text(const Value& v);
std::string type_name(neural::UnitType t);

const KeySpec* find_spec(const std::vector<KeySpec>& specs, const std::string& key);
// Known child names directly under `prefix` ("" for the top level), for "unknown key" messages.
std::string known_children(const std::vector<KeySpec>& specs, const std::string& prefix);
bool is_section(const std::vector<KeySpec>& specs, const std::string& key);
// Range and choice checks shared by file values and --set values.
void check_value(const KeySpec& spec, const Value& v, const std::string& where, const std::string& shown);

[[noreturn]] void fail(const std::string& where, const std::string& key, const std::string& what);
[[noreturn]] void fail_value(const std::string& where, const std::string& key, const std::string& value,
                             const std::string& what);
[[noreturn]] void fail_unknown(const std::vector<KeySpec>& specs, const std::string& where, const std::string& key);

// One --set assignment, checked on its own (key, type, range) but not against the other keys
// (scene_overrides.cpp); the TOML text of an array value is parsed by the loader's from_text.
void assign(Scene& scene, const std::string& assignment, const std::string& where);
std::optional<Value> array_from_toml_text(const KeySpec& spec, const std::string& text);

}  // namespace animat::scenes::detail
