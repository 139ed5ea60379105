// The TOML side of a scene: reading the file, following `base`, merging, and setting each key
// through the schema table. Cross-key checks are in scene_validate.cpp, --set in scene_overrides.cpp.
#include <map>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <toml++/toml.h>

#include "animat/scenes/io/read_file.hpp"
#include "animat/scenes/io/shipped_scenes.hpp"
#include "schema_table.hpp"

namespace animat::scenes {
namespace detail {
namespace {

std::string source_of(const toml::node& n, const std::string& fallback) {
  const auto& p = n.source().path;
  return p && !p->empty() ? *p : fallback;
}

std::string node_text(const toml::node& n) {
  std::ostringstream os;
  if (auto s = n.as_string()) {
    os << '"' << s->get() << '"';
  } else if (auto f = n.as_floating_point()) {
    os << fmt(f->get());  // toml++ prints all 17 digits: -0.0005 would show as -0.00050000000000000001
  } else if (n.is_table()) {
    os << "{...}";
  } else {
    n.visit([&os](const auto& v) { os << v; });
  }
  std::string t = os.str();
  return t.size() > 60 ? t.substr(0, 57) + "..." : t;
}

}  // namespace

std::optional<Value> from_node(const KeySpec& spec, const toml::node& n) {
  switch (spec.kind) {
    case Kind::Bool:
      if (auto b = n.as_boolean()) return Value{b->get()};
      return std::nullopt;
    case Kind::Int:
      if (auto i = n.as_integer()) return Value{i->get()};
      return std::nullopt;
    case Kind::Number:
      if (auto i = n.as_integer()) return Value{static_cast<double>(i->get())};
      if (auto f = n.as_floating_point()) return Value{f->get()};
      return std::nullopt;
    case Kind::String:
      if (auto s = n.as_string()) return Value{s->get()};
      return std::nullopt;
    case Kind::IntArray: {
      auto a = n.as_array();
      if (!a) return std::nullopt;
      std::vector<std::int64_t> out;
      for (const auto& e : *a) {
        auto i = e.as_integer();
        if (!i) return std::nullopt;
        out.push_back(i->get());
      }
      return Value{out};
    }
    case Kind::NumberArray: {
      auto a = n.as_array();
      if (!a) return std::nullopt;
      std::vector<double> out;
      for (const auto& e : *a) {
        if (auto i = e.as_integer()) {
          out.push_back(static_cast<double>(i->get()));
        } else if (auto f = e.as_floating_point()) {
          out.push_back(f->get());
        } else {
          return std::nullopt;
        }
      }
      return Value{out};
    }
  }
  return std::nullopt;
}

namespace {

void set_from_node(Scene& scene, const KeySpec& spec, const toml::node& n, const std::string& where) {
  auto v = from_node(spec, n);
  std::string shown = node_text(n);
  if (!v) fail_value(where, spec.key, shown, "must be " + requirement(spec));
  check_value(spec, *v, where, shown);
  spec.set(scene, *v);
  scene.origin[spec.key] = where;
}

// ---------------------------------------------------------------------------------------------
// Loading

constexpr int kMaxBaseDepth = 8;

// toml++ parses nested tables, arrays and dotted keys recursively; a few thousand levels overflow
// the stack. No scene needs more than a handful, so deeper text is refused before it is parsed.
constexpr std::size_t kMaxTomlDepth = 64;
// The model's connection lists have tens of entries, and no more than 16 of one sign may reach
// one cell type (validate()), so no valid list has more than a few hundred. The cap names the key
// and keeps the load of a generated scene short.
constexpr std::size_t kMaxTableArrayEntries = 1000;

// The key of the header starting at text[i] ("[KEY]" or "[[KEY]]"), blanks removed; "" if the
// header is malformed (the parser then says so).
std::string header_key(std::string_view text, std::size_t i, bool array) {
  const std::size_t open = i + (array ? 2 : 1);
  const std::size_t end = text.find(array ? "]]" : "]", open);
  const std::size_t eol = text.find('\n', i);
  if (end == std::string_view::npos || end > eol) return "";
  std::string key;
  for (char c : text.substr(open, end - open))
    if (c != ' ' && c != '\t') key += c;
  return key;
}

// A cheap over-estimate of the nesting toml++ will recurse into: the open brackets and braces
// plus the components of the key being read (a header's or a dotted key's, before its '=').
// Strings and comments are skipped; the parser itself reports any other syntax error.
void check_nesting(std::string_view text, const std::string& name) {
  // Entries of each array of tables, as [[KEY]] headers or inline tables in an array value, are
  // counted here too: past kMaxTableArrayEntries the scene is refused, naming the key, before the
  // parser builds them all.
  std::map<std::string, std::size_t, std::less<>> entries;
  std::string table, key_text, value_key;
  auto count_entry = [&](const std::string& k, int at) {
    if (++entries[k] > kMaxTableArrayEntries)
      throw SceneError(name + ":" + std::to_string(at) + ": " + k + ": more than " +
                           std::to_string(kMaxTableArrayEntries) +
                           " entries are not allowed (the model's lists have tens)",
                       k, name, at);
  };
  int line = 1;
  std::size_t dots = 0;
  std::string open;  // 'h' a table header, '[' an array, '{' an inline table
  bool key = true;   // reading a key (dots separate its components), not a value
  char quote = 0;
  bool multiline = false;  // inside a """ or ''' string, which may hold newlines and brackets
  bool comment = false;
  auto triple = [&](std::size_t i, char q) { return i + 2 < text.size() && text[i + 1] == q && text[i + 2] == q; };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      comment = false;
      if (quote && !multiline) quote = 0;  // one-line strings end with their line
      if (open.empty() || open.back() == 'h') {
        open.clear();
        key = true;
        dots = 0;
        key_text.clear();
      }
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (quote == '"' && c == '\\') {
        if (i + 1 < text.size() && text[i + 1] != '\n') ++i;  // an escaped character (a line-ending \ continues)
      } else if (c == quote && (!multiline || triple(i, c))) {
        if (multiline) i += 2;
        quote = 0;
        multiline = false;
      }
      continue;
    }
    switch (c) {
      case '#':
        comment = true;
        break;
      case '"':
      case '\'':
        quote = c;
        multiline = triple(i, c);
        if (multiline) i += 2;
        break;
      case '[':
        if (key && open.empty()) {
          const bool array = i + 1 < text.size() && text[i + 1] == '[';
          table = header_key(text, i, array);
          if (array) count_entry(table, line);
        }
        open += key && open.empty() ? 'h' : '[';
        break;
      case '{':
        if (!open.empty() && open.back() == '[') count_entry(value_key, line);
        open += '{';
        key = true;
        dots = 0;
        key_text.clear();
        break;
      case ']':
      case '}':
        if (!open.empty()) open.pop_back();
        break;
      case ',':
        if (!open.empty() && open.back() == '{') {
          key = true;
          dots = 0;
          key_text.clear();
        }
        break;
      case '=':
        if (open.empty()) value_key = (table.empty() ? "" : table + ".") + key_text;
        key = false;
        dots = 0;
        break;
      case '.':
        if (key) ++dots;
        key_text += c;
        break;
      default:
        if (key && c != ' ' && c != '\t' && c != '\r') key_text += c;
        break;
    }
    if (open.size() + dots > kMaxTomlDepth)
      throw SceneError(name + ":" + std::to_string(line) + ": tables, arrays or dotted keys nest deeper than " +
                           std::to_string(kMaxTomlDepth) + " levels; a scene needs a handful",
                       "", name, line);
  }
}

toml::table parse_toml(std::string_view text, const std::string& name) {
  check_nesting(text, name);
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << name << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": TOML syntax error: " << e.description();
    throw SceneError(os.str(), "", name, static_cast<int>(e.source().begin.line));
  }
}

// Later tables win key by key; arrays and values replace.
void merge_into(toml::table& base, const toml::table& over) {
  for (const auto& [k, v] : over) {
    if (auto t = v.as_table()) {
      if (auto b = base.get_as<toml::table>(k.str())) {
        merge_into(*b, *t);
        continue;
      }
    }
    base.insert_or_assign(k, v);
  }
}

toml::table load_table(std::string_view text, const std::string& name, int depth) {
  toml::table t = parse_toml(text, name);
  if (auto b = t.get("base")) {
    auto s = b->as_string();
    if (!s) fail_value(name, "base", node_text(*b), "must be a string naming another scene file");
    if (depth >= kMaxBaseDepth)
      fail_value(name, "base", node_text(*b),
                 "bases nest deeper than " + std::to_string(kMaxBaseDepth) + " (a cycle?)");
    if (s->get().empty()) fail_value(name, "base", node_text(*b), "must name a scene file (it is empty)");
    // A relative base is looked for beside the scene that names it, then among the shipped scenes.
    std::filesystem::path bp = s->get();
    if (bp.is_relative()) {
      const auto near = std::filesystem::path(name).parent_path() / bp;
      std::error_code ec;
      if (std::filesystem::symlink_status(near, ec).type() != std::filesystem::file_type::not_found) {
        bp = near;
      } else {
        std::filesystem::path shipped;
        try {
          shipped = shipped_scenes_dir() / bp;
        } catch (const SceneError& e) {
          fail_value(name, "base", node_text(*b), "not beside this file (" + near.string() + "), and " + e.what());
        }
        if (std::filesystem::symlink_status(shipped, ec).type() == std::filesystem::file_type::not_found)
          fail_value(name, "base", node_text(*b),
                     "no such scene file (looked beside this file, " + near.string() +
                         ", and among the shipped scenes, " + shipped.string() + ")");
        bp = shipped;
      }
    }
    std::string bname = bp.string();
    std::string btext;
    try {
      btext = read_scene_file(bp);
    } catch (const SceneError& e) {
      fail_value(name, "base", node_text(*b), e.what());
    }
    toml::table merged = load_table(btext, bname, depth + 1);
    t.erase("base");
    merge_into(merged, t);
    return merged;
  }
  return t;
}

// An error about a key read from `n` gets n's line, when it names n's file and no line yet (the
// innermost node that knows it wins: an entry's field before its entry, the entry before its array).
void locate(SceneError& e, const toml::node& n) {
  const auto& src = n.source();
  if (e.line == 0 && src.path && e.file == *src.path) e.line = static_cast<int>(src.begin.line);
}

void apply_table(Scene& scene, const toml::table& t, const std::string& prefix, const std::string& name) {
  for (const auto& [k, node] : t) {
    try {
      std::string key = prefix + std::string(k.str());
      std::string where = source_of(node, name);
      const TableArray* array = nullptr;
      for (const auto& a : table_arrays())
        if (a.key == key) array = &a;
      if (array) {
        auto arr = node.as_array();
        if (!arr || !arr->is_array_of_tables())
          fail_value(where, key, node_text(node), "must be an array of tables ([[" + key + "]] entries)");
        if (arr->size() > kMaxTableArrayEntries)
          fail(where, key,
               std::to_string(arr->size()) + " entries; at most " + std::to_string(kMaxTableArrayEntries) +
                   " are allowed (the model's lists have tens)");
        array->resize(scene, arr->size());
        for (auto it = scene.origin.begin(); it != scene.origin.end();)
          it = it->first.compare(0, key.size() + 1, key + "[") == 0 ? scene.origin.erase(it) : std::next(it);
        auto specs = make_specs(scene);
        // One look-up table for the entries' fields: a linear search per field would make loading
        // quadratic in the number of entries.
        std::unordered_map<std::string_view, const KeySpec*> entry_specs;
        for (const auto& sp : specs)
          if (sp.key.compare(0, key.size() + 1, key + "[") == 0) entry_specs.emplace(sp.key, &sp);
        for (size_t i = 0; i < arr->size(); ++i) {
          const auto& entry = *(*arr)[i].as_table();
          try {
            std::string p = key + "[" + std::to_string(i) + "].";
            std::string ewhere = source_of(entry, where);
            for (const auto& [fk, fv] : entry) {
              try {
                std::string fkey = p + std::string(fk.str());
                const auto found = entry_specs.find(fkey);
                if (found == entry_specs.end()) fail_unknown(specs, source_of(fv, ewhere), fkey);
                const KeySpec* spec = found->second;
                set_from_node(scene, *spec, fv, source_of(fv, ewhere));
              } catch (SceneError& e) {
                locate(e, fv);
                throw;
              }
            }
            for (const auto& r : array->required)
              if (!entry.contains(r)) fail(ewhere, p + r, "missing (every " + key + " entry needs " + r + ")");
          } catch (SceneError& e) {
            locate(e, entry);
            throw;
          }
        }
        continue;
      }
      const auto& specs = fixed_specs();
      if (auto sub = node.as_table()) {
        if (!is_section(specs, key)) fail_unknown(specs, where, key);
        apply_table(scene, *sub, key + ".", name);
        continue;
      }
      const KeySpec* spec = find_spec(specs, key);
      if (!spec) {
        if (is_section(specs, key)) fail_value(where, key, node_text(node), "must be a table ([" + key + "])");
        fail_unknown(specs, where, key);
      }
      set_from_node(scene, *spec, node, where);
    } catch (SceneError& e) {
      locate(e, node);
      throw;
    }
  }
}

}  // namespace

std::optional<Value> array_from_toml_text(const KeySpec& spec, const std::string& text) {
  try {
    const std::string line = "v = " + text;
    check_nesting(line, "--set " + spec.key);  // the value is parsed like a file's: bounded the same way
    toml::table t = toml::parse(line);
    return from_node(spec, *t.get("v"));
  } catch (const toml::parse_error&) {
    return std::nullopt;
  }
}

}  // namespace detail

using namespace detail;

Scene default_scene() { return Scene{}; }

Scene parse_scene(std::string_view toml_text, const std::string& name, const std::vector<std::string>& overrides) {
  Scene scene = default_scene();
  scene.path = name;
  toml::table t = load_table(toml_text, name, 0);
  apply_table(scene, t, "", name);
  validate(scene);
  if (!overrides.empty()) apply_overrides(scene, overrides, "--set");
  return scene;
}

std::string read_scene_file(const std::filesystem::path& file) {
  try {
    return io::read_file(file, kMaxSceneFileBytes, "scene file");
  } catch (const io::ReadError& e) {
    throw SceneError(e.what(), "", file.string());
  }
}

std::string resolved_scene_toml(std::string_view toml_text, const std::string& name) {
  if (!parse_toml(toml_text, name).contains("base")) return std::string(toml_text);  // already whole
  const toml::table t = load_table(toml_text, name, 0);
  std::ostringstream os;
  os << toml::toml_formatter(t);  // doubles in 17 significant digits: they read back exactly
  return os.str() + "\n";
}

std::string resolved_scene_file(const std::filesystem::path& file) {
  const std::string name = file.string();
  return resolved_scene_toml(read_scene_file(file), name);
}

Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  return parse_scene(read_scene_file(file), file.string(), overrides);
}

}  // namespace animat::scenes
