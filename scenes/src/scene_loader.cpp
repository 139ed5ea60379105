// The TOML side of a scene: reading the file, following `base`, merging, and setting each key
// through the schema table. Cross-key checks are in scene_validate.cpp, --set in scene_overrides.cpp.
#include <fstream>
#include <optional>
#include <sstream>

#include <toml++/toml.h>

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

toml::table parse_toml(std::string_view text, const std::string& name) {
  try {
    return toml::parse(text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << name << ":" << e.source().begin.line << ":" << e.source().begin.column << ": TOML syntax error: "
       << e.description();
    throw SceneError(os.str());
  }
}

std::string read_text(const std::filesystem::path& file, const std::string& shown) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw SceneError(shown + ": no such scene file");
  if (std::filesystem::is_directory(file, ec)) throw SceneError(shown + ": is a directory, not a scene file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SceneError(shown + ": cannot be read");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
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
      fail_value(name, "base", node_text(*b), "bases nest deeper than " + std::to_string(kMaxBaseDepth) + " (a cycle?)");
    std::filesystem::path bp = s->get();
    if (bp.is_relative()) {
      auto near = std::filesystem::path(name).parent_path() / bp;
      std::error_code ec;
      bp = std::filesystem::exists(near, ec) ? near : std::filesystem::path(ANIMAT_SCENES_DIR) / bp;
    }
    std::error_code ec;
    if (!std::filesystem::exists(bp, ec))
      fail_value(name, "base", node_text(*b), "no such scene file (looked beside this file and in " ANIMAT_SCENES_DIR ")");
    std::string bname = bp.string();
    toml::table merged = load_table(read_text(bp, bname), bname, depth + 1);
    t.erase("base");
    merge_into(merged, t);
    return merged;
  }
  return t;
}

void apply_table(Scene& scene, const toml::table& t, const std::string& prefix, const std::string& name) {
  for (const auto& [k, node] : t) {
    std::string key = prefix + std::string(k.str());
    std::string where = source_of(node, name);
    const TableArray* array = nullptr;
    for (const auto& a : table_arrays())
      if (a.key == key) array = &a;
    if (array) {
      auto arr = node.as_array();
      if (!arr || !arr->is_array_of_tables())
        fail_value(where, key, node_text(node), "must be an array of tables ([[" + key + "]] entries)");
      array->resize(scene, arr->size());
      for (auto it = scene.origin.begin(); it != scene.origin.end();)
        it = it->first.compare(0, key.size() + 1, key + "[") == 0 ? scene.origin.erase(it) : std::next(it);
      auto specs = make_specs(scene);
      for (size_t i = 0; i < arr->size(); ++i) {
        const auto& entry = *(*arr)[i].as_table();
        std::string p = key + "[" + std::to_string(i) + "].";
        std::string ewhere = source_of(entry, where);
        for (const auto& [fk, fv] : entry) {
          std::string fkey = p + std::string(fk.str());
          const KeySpec* spec = find_spec(specs, fkey);
          if (!spec) fail_unknown(specs, source_of(fv, ewhere), fkey);
          set_from_node(scene, *spec, fv, source_of(fv, ewhere));
        }
        for (const auto& r : array->required)
          if (!entry.contains(r)) fail(ewhere, p + r, "missing (every " + key + " entry needs " + r + ")");
      }
      continue;
    }
    auto specs = make_specs(scene);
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
  }
}

}  // namespace

std::optional<Value> array_from_toml_text(const KeySpec& spec, const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text);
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
  for (const auto& o : overrides) assign(scene, o, "--set");
  if (!overrides.empty()) validate(scene);
  return scene;
}

Scene load_scene(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  std::string name = file.string();
  return parse_scene(read_text(file, name), name, overrides);
}

}  // namespace animat::scenes
