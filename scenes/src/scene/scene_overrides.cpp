// `--set KEY=VALUE` overrides: each value parsed with its key's type and checked on its own; the
// scene is validated as a whole once all are in.
#include <charconv>
#include <cstdio>
#include <optional>

#include "schema_table.hpp"

namespace animat::scenes {
namespace detail {
namespace {

// Parses a --set value with the key's type. Numbers use from_chars so ".5" and "nan" parse as a
// C++ user would expect; arrays use TOML syntax.
std::optional<Value> parse_set_value(const KeySpec& spec, const std::string& text) {
  switch (spec.kind) {
    case Kind::Bool:
      if (text == "true") return Value{true};
      if (text == "false") return Value{false};
      return std::nullopt;
    case Kind::Int: {
      std::int64_t v = 0;
      auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
      if (ec != std::errc() || p != text.data() + text.size() || text.empty()) return std::nullopt;
      return Value{v};
    }
    case Kind::Number: {
      double v = 0;
      const char* b = text.data() + (text.size() > 1 && text[0] == '+' ? 1 : 0);
      auto [p, ec] = std::from_chars(b, text.data() + text.size(), v);
      if (ec != std::errc() || p != text.data() + text.size() || text.empty()) return std::nullopt;
      return Value{v};
    }
    case Kind::String:
      if (text.size() >= 2 && text.front() == '"' && text.back() == '"') return Value{text.substr(1, text.size() - 2)};
      return Value{text};
    case Kind::IntArray:
    case Kind::NumberArray: {
      return array_from_toml_text(spec, text);
    }
  }
  return std::nullopt;
}

}  // namespace

// One assignment, checked on its own (key, type, range) but not against the other keys: a list of
// overrides is validated as a whole once they are all in, so their order does not matter.
void assign(Scene& scene, const std::string& assignment, const std::string& where) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError(where + " " + assignment + ": expected KEY=VALUE (e.g. drive.global=0.5)", "", where);
  std::string key = assignment.substr(0, eq);
  std::string text = assignment.substr(eq + 1);
  // A newline would let an array value smuggle further TOML lines past the key check; no key's
  // value needs any control character, so all are refused.
  for (char c : assignment) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char code[8];
      std::snprintf(code, sizeof code, "0x%02x", u);
      fail(where, key.find_first_of("\n\r") == std::string::npos ? key : "(key with a control character)",
           std::string("the assignment contains the control character ") + code +
               " (a newline?); a --set value is one line of printable text");
    }
  }
  auto specs = make_specs(scene);
  const KeySpec* spec = find_spec(specs, key);
  if (!spec) {
    for (const auto& a : table_arrays()) {
      if (key.compare(0, a.key.size() + 1, a.key + "[") != 0) continue;
      const size_t count = a.size(scene);
      std::string have = count == 0 ? "none" : "indices 0-" + std::to_string(count - 1);
      fail(where, key,
           "unknown key (" + a.key + " has " + std::to_string(count) + " entries, " + have +
               "; fields: " + known_children(make_specs(scene), a.key + "[0].") + ")");
    }
    if (is_section(specs, key))
      fail(where, key, "is a section, not a key (it has: " + known_children(specs, key + ".") + ")");
    fail_unknown(specs, where, key);
  }
  auto v = parse_set_value(*spec, text);
  if (!v) fail_value(where, key, text, "must be " + requirement(*spec));
  check_value(*spec, *v, where, text);
  spec->set(scene, *v);
  scene.origin[key] = where;
}

}  // namespace detail

void apply_override(Scene& scene, const std::string& assignment, const std::string& where) {
  detail::assign(scene, assignment, where);
  validate(scene);
}

void apply_overrides(Scene& scene, const std::vector<std::string>& assignments, const std::string& where) {
  for (const auto& a : assignments) detail::assign(scene, a, where);
  validate(scene);
}

}  // namespace animat::scenes
