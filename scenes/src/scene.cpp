#include "animat/scenes/scene.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <optional>
#include <set>
#include <sstream>
#include <variant>

#include <toml++/toml.h>

#include "animat/scenes/schema.hpp"

namespace animat::scenes {
namespace {

using neural::UnitType;

// ---------------------------------------------------------------------------------------------
// Schema: one KeySpec per leaf key. The loader, `--set`, validation messages and the generated
// documentation all read this table.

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

std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string range_text(const Range& r) {
  return std::string(r.lo_open ? "(" : "[") + fmt(r.lo) + ", " + fmt(r.hi) + (r.hi_open ? ")" : "]");
}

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

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Bool: return "a bool (true|false)";
    case Kind::Int: return "an integer";
    case Kind::Number: return "a number";
    case Kind::String: return "a string";
    case Kind::IntArray: return "an array of integers";
    case Kind::NumberArray: return "an array of numbers";
  }
  return "?";
}

const char* kind_short(Kind k) {
  switch (k) {
    case Kind::Bool: return "bool";
    case Kind::Int: return "integer";
    case Kind::Number: return "number";
    case Kind::String: return "string";
    case Kind::IntArray: return "integer array";
    case Kind::NumberArray: return "number array";
  }
  return "?";
}

std::string allowed_text(const KeySpec& s) {
  switch (s.kind) {
    case Kind::Bool: return "true|false";
    case Kind::String: {
      if (s.choices.empty()) return "any text";
      std::string out;
      for (const auto& c : s.choices) out += (out.empty() ? "" : "|") + c;
      return out;
    }
    case Kind::IntArray:
    case Kind::NumberArray: return "each in " + range_text(s.range);
    default: return range_text(s.range);
  }
}

// What the key must be, for messages: "a number in [0, 10]", "one of EIN|CIN|LIN|MN".
std::string requirement(const KeySpec& s) {
  switch (s.kind) {
    case Kind::Bool: return "a bool (true|false)";
    case Kind::String: return s.choices.empty() ? "a string" : "one of " + allowed_text(s);
    case Kind::IntArray: return "an array of integers, " + allowed_text(s);
    case Kind::NumberArray: return "an array of numbers, " + allowed_text(s);
    default: return std::string(kind_name(s.kind)) + " in " + range_text(s.range);
  }
}

std::string value_text(const Value& v) {
  struct V {
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return fmt(d); }
    std::string operator()(const std::string& s) const { return "\"" + s + "\""; }
    std::string operator()(const std::vector<std::int64_t>& a) const {
      std::string out = "[";
      for (size_t i = 0; i < a.size(); ++i) out += (i ? ", " : "") + std::to_string(a[i]);
      return out + "]";
    }
    std::string operator()(const std::vector<double>& a) const {
      std::string out = "[";
      for (size_t i = 0; i < a.size(); ++i) out += (i ? ", " : "") + fmt(a[i]);
      return out + "]";
    }
  };
  return std::visit(V{}, v);
}

constexpr std::array<UnitType, 4> kTargetTypes{UnitType::EIN, UnitType::CIN, UnitType::LIN, UnitType::MN};
const std::vector<std::string> kTargetNames{"EIN", "CIN", "LIN", "MN"};
const std::array<const char*, neural::kUnitTypes> kTypeNames{"EIN", "CIN", "LIN", "MN", "EC"};

UnitType type_from_choice(const std::string& s) {
  for (size_t i = 0; i < kTargetNames.size(); ++i)
    if (kTargetNames[i] == s) return kTargetTypes[i];
  return UnitType::EIN;  // unreachable: choices are checked before set
}
std::string type_name(UnitType t) { return kTypeNames[static_cast<size_t>(t)]; }

double as_double(const Value& v) { return std::holds_alternative<double>(v) ? std::get<double>(v) : static_cast<double>(std::get<std::int64_t>(v)); }
int as_int(const Value& v) { return static_cast<int>(std::get<std::int64_t>(v)); }

// Builders for the common kinds of spec; `field` maps the scene to the stored member. One
// accessor serves both directions, so `get` calls it on a const_cast scene: it only reads.
KeySpec number(std::string key, std::string unit, Range r, std::string tag, std::string meaning,
               std::function<double&(Scene&)> field) {
  KeySpec s{std::move(key), Kind::Number, std::move(unit), std::move(tag), std::move(meaning), r, {}, {}, {}};
  s.set = [field](Scene& sc, const Value& v) { field(sc) = as_double(v); };
  s.get = [field](const Scene& sc) { return Value{field(const_cast<Scene&>(sc))}; };
  return s;
}
KeySpec integer(std::string key, std::string unit, Range r, std::string tag, std::string meaning,
                std::function<int&(Scene&)> field) {
  KeySpec s{std::move(key), Kind::Int, std::move(unit), std::move(tag), std::move(meaning), r, {}, {}, {}};
  s.set = [field](Scene& sc, const Value& v) { field(sc) = as_int(v); };
  s.get = [field](const Scene& sc) { return Value{static_cast<std::int64_t>(field(const_cast<Scene&>(sc)))}; };
  return s;
}
KeySpec boolean(std::string key, std::string tag, std::string meaning, std::function<bool&(Scene&)> field) {
  KeySpec s{std::move(key), Kind::Bool, "-", std::move(tag), std::move(meaning), {}, {}, {}, {}};
  s.set = [field](Scene& sc, const Value& v) { field(sc) = std::get<bool>(v); };
  s.get = [field](const Scene& sc) { return Value{field(const_cast<Scene&>(sc))}; };
  return s;
}
KeySpec type_choice(std::string key, std::string tag, std::string meaning, std::function<UnitType&(Scene&)> field) {
  KeySpec s{std::move(key), Kind::String, "-", std::move(tag), std::move(meaning), {}, kTargetNames, {}, {}};
  s.set = [field](Scene& sc, const Value& v) { field(sc) = type_from_choice(std::get<std::string>(v)); };
  s.get = [field](const Scene& sc) { return Value{type_name(field(const_cast<Scene&>(sc)))}; };
  return s;
}

constexpr double kMaxSegments = 1000;
constexpr Range kExtentRange{0, kMaxSegments - 1};
constexpr Range kWeightRange{-100, 100};

void add_connection_specs(std::vector<KeySpec>& specs, size_t i) {
  std::string p = "neural.connections[" + std::to_string(i) + "].";
  auto c = [i](Scene& s) -> neural::SegmentConnection& { return s.cpg.connections[i]; };
  specs.push_back(type_choice(p + "from", "[R+S] 2.1", "presynaptic cell type",
                              [c](Scene& s) -> UnitType& { return c(s).from; }));
  specs.push_back(type_choice(p + "to", "[R+S] 2.1", "postsynaptic cell type",
                              [c](Scene& s) -> UnitType& { return c(s).to; }));
  specs.push_back(boolean(p + "contralateral", "[R+S] 2.1", "target on the opposite side",
                          [c](Scene& s) -> bool& { return c(s).contralateral; }));
  specs.push_back(number(p + "weight", "-", kWeightRange, "[R+S] 2.1", "synaptic weight, < 0 inhibitory",
                         [c](Scene& s) -> double& { return c(s).weight; }));
  specs.push_back(integer(p + "rostral_extent", "segments", kExtentRange, "[I] 2.2",
                          "segments the projection reaches towards the head (≤ neural.segments − 1)",
                          [c](Scene& s) -> int& { return c(s).rostral_extent; }));
  specs.push_back(integer(p + "caudal_extent", "segments", kExtentRange, "[I] 2.2",
                          "segments the projection reaches towards the tail (≤ neural.segments − 1)",
                          [c](Scene& s) -> int& { return c(s).caudal_extent; }));
}

void add_edge_connection_specs(std::vector<KeySpec>& specs, size_t i) {
  std::string p = "neural.edge_cells.connections[" + std::to_string(i) + "].";
  auto c = [i](Scene& s) -> neural::EdgeCellConnection& { return s.cpg.edge_cell_connections[i]; };
  specs.push_back(type_choice(p + "to", "[I] 2.5", "postsynaptic cell type",
                              [c](Scene& s) -> UnitType& { return c(s).to; }));
  specs.push_back(boolean(p + "contralateral", "[I] 2.5", "target on the opposite side",
                          [c](Scene& s) -> bool& { return c(s).contralateral; }));
  specs.push_back(number(p + "weight", "-", kWeightRange, "[I] 2.5", "synaptic weight, < 0 inhibitory",
                         [c](Scene& s) -> double& { return c(s).weight; }));
  specs.push_back(integer(p + "rostral_extent", "segments", kExtentRange, "[I] 2.5",
                          "segments reached towards the head of the site (≤ neural.segments − 1)",
                          [c](Scene& s) -> int& { return c(s).rostral_extent; }));
  specs.push_back(integer(p + "caudal_extent", "segments", kExtentRange, "[I] 2.5",
                          "segments reached towards the tail of the site (≤ neural.segments − 1)",
                          [c](Scene& s) -> int& { return c(s).caudal_extent; }));
}

// The arrays of tables: a scene that lists one replaces the built-in list entirely.
struct TableArray {
  std::string key;
  std::vector<std::string> required;  // fields every entry must give
  std::function<void(Scene&, size_t)> resize;
};
const std::vector<TableArray>& table_arrays() {
  static const std::vector<TableArray> arrays{
      {"neural.connections", {"from", "to", "weight"},
       [](Scene& s, size_t n) { s.cpg.connections.assign(n, neural::SegmentConnection{}); }},
      {"neural.edge_cells.connections", {"to", "weight"},
       [](Scene& s, size_t n) { s.cpg.edge_cell_connections.assign(n, neural::EdgeCellConnection{}); }},
      {"walking.connections", {"from", "to", "weight"},
       [](Scene& s, size_t n) { s.walking.connections.assign(n, neural::WalkingConnection{}); }},
  };
  return arrays;
}

// One function per scene section; the closed loop adds body, medium, muscle and feet sections
// beside these.
void add_top_level_specs(std::vector<KeySpec>& s) {
  KeySpec d{"description", Kind::String, "-", "-", "free text describing the scene", {}, {}, {}, {}};
  d.set = [](Scene& sc, const Value& v) { sc.description = std::get<std::string>(v); };
  d.get = [](const Scene& sc) { return Value{sc.description}; };
  s.push_back(std::move(d));
}

void add_simulation_specs(std::vector<KeySpec>& s) {
  s.push_back(number("simulation.duration_s", "s", {0, 1e5, true, false}, "[I] 5", "simulated time",
                     [](Scene& x) -> double& { return x.simulation.duration_s; }));
  s.push_back(number("simulation.dt_s", "s", {0, 0.01, true, false}, "[I] 5",
                     "forward-Euler step (< every unit time constant)",
                     [](Scene& x) -> double& { return x.simulation.dt_s; }));
  s.push_back(number("simulation.sample_interval_s", "s", {0, 10, true, false}, "[I]",
                     "trace.csv row spacing; a whole multiple of simulation.dt_s",
                     [](Scene& x) -> double& { return x.simulation.sample_interval_s; }));
  s.push_back(number("initial.kick_left", "-", {0, 10}, "[I] 5",
                     "ξ+ given to the left EIN and CIN of every segment at t = 0 (0: none)",
                     [](Scene& x) -> double& { return x.initial.kick_left; }));
}

// These names are fixed by issue 2 so scripts can rely on them.
void add_drive_specs(std::vector<KeySpec>& s) {
  s.push_back(number("drive.global", "-", {0, 10}, "[I] 10", "tonic brainstem drive to every segment, both sides",
                     [](Scene& x) -> double& { return x.drive.global; }));
  s.push_back(number("drive.extra", "-", {-10, 10}, "[I] 2.4",
                     "added to the drive of the first drive.extra_segments rostral segments",
                     [](Scene& x) -> double& { return x.drive.extra; }));
  s.push_back(integer("drive.extra_segments", "segments", {0, kMaxSegments}, "[I] 2.4",
                      "rostral segments receiving drive.extra (≤ neural.segments)",
                      [](Scene& x) -> int& { return x.drive.extra_segments; }));
  s.push_back(number("drive.asymmetry", "-", {-10, 10}, "[I] 2.3", "added on the left side, subtracted on the right",
                     [](Scene& x) -> double& { return x.drive.asymmetry; }));
}

// Entries of the arrays of tables are listed per index of the scene's current lists.
void add_neural_specs(std::vector<KeySpec>& s, const Scene& scene) {
  s.push_back(integer("neural.segments", "segments", {1, kMaxSegments}, "[E] 2.2", "segments in the chain",
                      [](Scene& x) -> int& { return x.cpg.segments; }));
  for (UnitType t : neural::kAllUnitTypes) {
    std::string p = "neural.units." + type_name(t) + ".";
    std::string tag = t == UnitType::EC ? "[I] 1.2/2.5" : "[R+S] 1.2";
    auto u = [t](Scene& x) -> neural::UnitParams& { return x.cpg.units[t]; };
    s.push_back(number(p + "threshold", "-", {-100, 100}, tag, "threshold Θ",
                       [u](Scene& x) -> double& { return u(x).threshold; }));
    s.push_back(number(p + "gain", "-", {0, 100, true, false}, tag, "gain Γ",
                       [u](Scene& x) -> double& { return u(x).gain; }));
    s.push_back(number(p + "tau_d_s", "s", {0, 10, true, false}, tag, "time constant τ_D of ξ+ and ξ−",
                       [u](Scene& x) -> double& { return u(x).tau_d_s; }));
    s.push_back(number(p + "adaptation", "-", {0, 100}, tag, "adaptation weight μ",
                       [u](Scene& x) -> double& { return u(x).adaptation; }));
    s.push_back(number(p + "tau_a_s", "s", {0, 100, true, false}, tag, "adaptation time constant τ_A",
                       [u](Scene& x) -> double& { return u(x).tau_a_s; }));
  }
  for (size_t i = 0; i < kTargetTypes.size(); ++i) {
    s.push_back(number("neural.drive_weight." + kTargetNames[i], "-", {0, 100}, "[R+S] 2.1",
                       "weight of the brainstem drive onto " + kTargetNames[i],
                       [i](Scene& x) -> double& { return x.cpg.drive_weight[i]; }));
  }
  for (size_t i = 0; i < scene.cpg.connections.size(); ++i) add_connection_specs(s, i);
  {
    KeySpec e{"neural.edge_cells.segments", Kind::IntArray, "segment", "[I] 2.5",
              "segment index of each edge-cell site (distinct, < neural.segments); [] = no edge cells",
              {0, kMaxSegments - 1}, {}, {}, {}};
    e.set = [](Scene& sc, const Value& v) {
      const auto& a = std::get<std::vector<std::int64_t>>(v);
      sc.cpg.edge_cell_segments.assign(a.size(), 0);
      std::transform(a.begin(), a.end(), sc.cpg.edge_cell_segments.begin(), [](std::int64_t x) { return static_cast<int>(x); });
    };
    e.get = [](const Scene& sc) {
      std::vector<std::int64_t> a(sc.cpg.edge_cell_segments.begin(), sc.cpg.edge_cell_segments.end());
      return Value{a};
    };
    s.push_back(std::move(e));
  }
  s.push_back(number("neural.edge_cells.gain_per_m", "1/m", {0, 1e5}, "[I] 2.5",
                     "edge-cell ξ+ input per metre of elongation of its side",
                     [](Scene& x) -> double& { return x.cpg.edge_cell_gain_per_m; }));
  for (size_t i = 0; i < scene.cpg.edge_cell_connections.size(); ++i) add_edge_connection_specs(s, i);
}

void add_analysis_specs(std::vector<KeySpec>& s) {
  s.push_back(number("analysis.settle_s", "s", {0, 1e5}, "[I] 5", "samples before this time are not analysed (< duration)",
                     [](Scene& x) -> double& { return x.analysis.settle_s; }));
  s.push_back(number("analysis.threshold_fraction", "-", {0, 1, true, true}, "[I]",
                     "burst threshold as a fraction of each MN's range",
                     [](Scene& x) -> double& { return x.analysis.threshold_fraction; }));
  s.push_back(number("analysis.min_amplitude", "-", {0, 1}, "[I]", "an MN whose range is below this does not oscillate",
                     [](Scene& x) -> double& { return x.analysis.min_amplitude; }));
  s.push_back(number("analysis.max_period_cv", "-", {0, 10, true, false}, "[I]",
                     "periods more irregular than this (std/mean) count as irregular",
                     [](Scene& x) -> double& { return x.analysis.max_period_cv; }));
  s.push_back(integer("analysis.min_bursts", "-", {2, 1e6}, "[I]", "bursts needed to call it an oscillation",
                      [](Scene& x) -> int& { return x.analysis.min_bursts; }));
  s.push_back(integer("analysis.first_lag_segment", "segment", {0, kMaxSegments - 2}, "[E] 2.3",
                      "first 0-based segment whose lag to the next is averaged (≤ last_lag_segment)",
                      [](Scene& x) -> int& { return x.analysis.first_lag_segment; }));
  s.push_back(integer("analysis.last_lag_segment", "segment", {0, kMaxSegments - 2}, "[E] 2.3",
                      "last averaged 0-based segment (≤ neural.segments − 2; unused with 1 segment)",
                      [](Scene& x) -> int& { return x.analysis.last_lag_segment; }));
}

KeySpec choice(std::string key, std::string tag, std::string meaning, std::vector<std::string> choices,
                std::function<void(Scene&, const std::string&)> set, std::function<std::string(const Scene&)> get) {
  KeySpec s{std::move(key), Kind::String, "-", std::move(tag), std::move(meaning), {}, std::move(choices), {}, {}};
  s.set = [set](Scene& sc, const Value& v) { set(sc, std::get<std::string>(v)); };
  s.get = [get](const Scene& sc) { return Value{get(sc)}; };
  return s;
}
KeySpec numbers(std::string key, std::string unit, Range r, std::string tag, std::string meaning,
                std::function<std::vector<double>&(Scene&)> field) {
  KeySpec s{std::move(key), Kind::NumberArray, std::move(unit), std::move(tag), std::move(meaning), r, {}, {}, {}};
  s.set = [field](Scene& sc, const Value& v) { field(sc) = std::get<std::vector<double>>(v); };
  s.get = [field](const Scene& sc) { return Value{field(const_cast<Scene&>(sc))}; };
  return s;
}

// Physical parameters are bounded only where a value is meaningless (negative mass, zero length);
// an absurd but finite muscle gain is accepted so that its divergence is reported as a result.
constexpr Range kPositiveLength{0, 10, true, false};  // m
constexpr Range kGainRange{0, 1e9};

void add_body_specs(std::vector<KeySpec>& s) {
  s.push_back(choice(
      "body.kind", "[E] 4.1", "what the CPG drives: none (neural only), lamprey (10 trunk links), salamander (+4 limbs)",
      {"none", "lamprey", "salamander"},
      [](Scene& x, const std::string& v) {
        x.body_kind = v == "lamprey" ? BodyKind::Lamprey : v == "salamander" ? BodyKind::Salamander : BodyKind::None;
        x.body.limbs.enabled = x.body_kind == BodyKind::Salamander;
      },
      [](const Scene& x) { return std::string(to_string(x.body_kind)); }));
  s.push_back(number("body.density_kg_m3", "kg/m³", {0, 1e5, true, false}, "[E] 4.1", "body density (water: 1000)",
                     [](Scene& x) -> double& { return x.body.density_kg_m3; }));
  s.push_back(number("body.water_density_kg_m3", "kg/m³", {0, 1e5, true, false}, "[E] 4.2",
                     "water density in λ = ½ ρ C A", [](Scene& x) -> double& { return x.body.water_density_kg_m3; }));
  s.push_back(integer("body.trunk.link_count", "links", {2, 100}, "[P] 4.1",
                      "trunk links (joints = links − 1); the per-link arrays must have this length",
                      [](Scene& x) -> int& { return x.body.trunk.link_count; }));
  s.push_back(number("body.trunk.link_length_m", "m", kPositiveLength, "[P] 4.1", "length of every trunk link",
                     [](Scene& x) -> double& { return x.body.trunk.link_length_m; }));
  s.push_back(number("body.trunk.height_m", "m", kPositiveLength, "[P] 4.1", "height of the elliptic cross-section",
                     [](Scene& x) -> double& { return x.body.trunk.height_m; }));
  s.push_back(numbers("body.trunk.widths_m", "m", {0, 10, true, false}, "[P] 4.2", "width of each trunk link, head first",
                      [](Scene& x) -> std::vector<double>& { return x.body.trunk.widths_m; }));
  s.push_back(numbers("body.trunk.c_perp", "-", {0, 100}, "[P] 4.2", "perpendicular drag coefficient C⊥ of each trunk link",
                      [](Scene& x) -> std::vector<double>& { return x.body.trunk.c_perp; }));
  s.push_back(numbers("body.trunk.lambda_par", "N·s²/m²", {0, 100}, "[P] 4.2 / 9.5",
                      "parallel drag λ∥ of each trunk link", [](Scene& x) -> std::vector<double>& { return x.body.trunk.lambda_par; }));
  s.push_back(number("body.limbs.length_m", "m", kPositiveLength, "[P] 4.3", "limb length (salamander)",
                     [](Scene& x) -> double& { return x.body.limbs.length_m; }));
  s.push_back(number("body.limbs.width_m", "m", kPositiveLength, "[P] 4.3", "limb width (circular section)",
                     [](Scene& x) -> double& { return x.body.limbs.width_m; }));
  s.push_back(number("body.limbs.c_perp", "-", {0, 100}, "[I] 4.2", "limb perpendicular drag coefficient",
                     [](Scene& x) -> double& { return x.body.limbs.c_perp; }));
  s.push_back(number("body.limbs.lambda_par", "N·s²/m²", {0, 100}, "[P] 4.2", "limb parallel drag λ∥",
                     [](Scene& x) -> double& { return x.body.limbs.lambda_par; }));
  s.push_back(integer("body.limbs.fore_joint", "joint", {0, 98}, "[E] 4.1", "0-based trunk joint of the forelimbs",
                      [](Scene& x) -> int& { return x.body.limbs.fore_joint; }));
  s.push_back(integer("body.limbs.hind_joint", "joint", {0, 98}, "[E] 4.1", "0-based trunk joint of the hindlimbs",
                      [](Scene& x) -> int& { return x.body.limbs.hind_joint; }));
}

void add_feet_specs(std::vector<KeySpec>& s) {
  s.push_back(boolean("feet.pin", "[E] 4.4", "pin a stance foot to the ground (false: feet never pinned, an ablation)",
                      [](Scene& x) -> bool& { return x.body.feet.pin; }));
  s.push_back(number("feet.stance_margin", "-", {0, 1}, "[I] 4.4",
                     "a limb is in stance while flexor MN > extensor MN + this margin (paper: 0)",
                     [](Scene& x) -> double& { return x.body.feet.stance_margin; }));
}

// Key names fixed by issue 3: muscle.trunk.alpha|beta|gamma|delta, muscle.limb.*.
void add_muscle_specs(std::vector<KeySpec>& s) {
  for (const char* which : {"trunk", "limb"}) {
    const bool trunk = std::string(which) == "trunk";
    const std::string p = std::string("muscle.") + which + ".";
    const std::string tag = trunk ? "[R,P] 3.2" : "[I] 3.2 / 9.1";
    auto m = [trunk](Scene& x) -> engine::MuscleParams& { return trunk ? x.body.trunk_muscle : x.body.limb_muscle; };
    s.push_back(number(p + "alpha", "N·m", kGainRange, tag, "α: torque per unit of MN output difference",
                       [m](Scene& x) -> double& { return m(x).alpha_nm; }));
    s.push_back(number(p + "beta", "N·m/rad", kGainRange, tag, "β: stiffness per unit of (M_L + M_R + γ)",
                       [m](Scene& x) -> double& { return m(x).beta_nm_per_rad; }));
    s.push_back(number(p + "gamma", "-", kGainRange, tag, "γ: tonic stiffness offset",
                       [m](Scene& x) -> double& { return m(x).gamma; }));
    s.push_back(number(p + "delta", "N·m·s/rad", kGainRange, tag, "δ: damping",
                       [m](Scene& x) -> double& { return m(x).delta_nms_per_rad; }));
  }
}

void add_medium_specs(std::vector<KeySpec>& s) {
  s.push_back(choice("medium.kind", "[E] 4.4", "water (drag on every link) or ground (trunk friction, pinned feet)",
                     {"water", "ground"},
                     [](Scene& x, const std::string& v) {
                       x.medium.kind = v == "ground" ? engine::MediumKind::Ground : engine::MediumKind::Water;
                     },
                     [](const Scene& x) { return std::string(engine::to_string(x.medium.kind)); }));
  s.push_back(boolean("medium.counter_flow.enabled", "[E] 7.3", "a band of water flowing towards −x (the speed barrier)",
                      [](Scene& x) -> bool& { return x.medium.water.counter_flow.enabled; }));
  s.push_back(number("medium.counter_flow.x_start_m", "m", {-1e3, 1e3}, "[I] 7.3", "world x of the band's upstream edge",
                     [](Scene& x) -> double& { return x.medium.water.counter_flow.x_start_m; }));
  s.push_back(number("medium.counter_flow.width_m", "m", {0, 1e3, true, false}, "[E] 7.3", "band width (half the body)",
                     [](Scene& x) -> double& { return x.medium.water.counter_flow.width_m; }));
  s.push_back(number("medium.counter_flow.speed_m_s", "m/s", {0, 100}, "[P] 7.3", "flow speed inside the band, towards −x",
                     [](Scene& x) -> double& { return x.medium.water.counter_flow.speed_m_s; }));
  s.push_back(number("medium.ground.mu", "-", {0, 10}, "[I] 4.4 / 9.4", "sliding friction coefficient of the trunk",
                     [](Scene& x) -> double& { return x.medium.ground.mu; }));
  s.push_back(number("medium.ground.g_m_s2", "m/s²", {0, 100, true, false}, "[I] 4.4", "gravity",
                     [](Scene& x) -> double& { return x.medium.ground.g_m_s2; }));
  s.push_back(number("medium.ground.smoothing_speed_m_s", "m/s", {0, 10, true, false}, "[I] 4.4",
                     "below this speed friction falls linearly to 0 (no chatter)",
                     [](Scene& x) -> double& { return x.medium.ground.smoothing_speed_m_s; }));
}

void add_mechanics_specs(std::vector<KeySpec>& s) {
  s.push_back(choice("mechanics.backend", "-", "physics engine: ode, or the hand-written reference mechanics",
                     {"ode", "reference"},
                     [](Scene& x, const std::string& v) {
                       x.backend = v == "reference" ? engine::Backend::Reference : engine::Backend::Ode;
                     },
                     [](const Scene& x) { return std::string(engine::to_string(x.backend)); }));
  s.push_back(number("mechanics.erp", "-", {0, 1, true, false}, "[I] 4.5",
                     "fraction of joint error corrected per step (both backends)",
                     [](Scene& x) -> double& { return x.mechanics.erp; }));
  s.push_back(number("mechanics.max_speed_m_s", "m/s", {0, 1e6, true, false}, "[I]",
                     "a link faster than this ends the run as diverged",
                     [](Scene& x) -> double& { return x.mechanics.max_speed_m_s; }));
  s.push_back(integer("wiring.first_segment", "segment", {0, kMaxSegments - 1}, "[I] 2.6",
                      "0-based segment whose MNs drive trunk joint 0", [](Scene& x) -> int& { return x.wiring.first_segment; }));
  s.push_back(integer("wiring.segment_stride", "segments", {1, kMaxSegments}, "[E] 2.6",
                      "segments between the MN sources of consecutive joints (every tenth)",
                      [](Scene& x) -> int& { return x.wiring.segment_stride; }));
  s.push_back(boolean("wiring.edge_cells_at_joints", "[I] 2.5",
                      "one edge-cell pair at each trunk joint's segment, stretched by that joint's bending "
                      "(replaces neural.edge_cells.segments)",
                      [](Scene& x) -> bool& { return x.wiring.edge_cells_at_joints; }));
}

const std::vector<std::string>& walking_end_names(bool sources) {
  static const std::vector<std::string> from{"brainstem",      "anterior.EIN", "anterior.CIN", "anterior.LIN",
                                             "posterior.EIN", "posterior.CIN", "posterior.LIN"};
  static const std::vector<std::string> to{"anterior.EIN",  "anterior.CIN",  "anterior.LIN",    "posterior.EIN",
                                           "posterior.CIN", "posterior.LIN", "fore.flexor",     "fore.extensor",
                                           "hind.flexor",   "hind.extensor", "anterior.trunk", "posterior.trunk"};
  return sources ? from : to;
}

KeySpec walking_end(std::string key, bool source, std::string meaning,
                    std::function<neural::WalkingEnd&(Scene&)> field) {
  KeySpec s{std::move(key), Kind::String, "-", "[E] paper 4.2", std::move(meaning), {}, walking_end_names(source), {}, {}};
  s.set = [field](Scene& sc, const Value& v) { field(sc) = *neural::walking_end_from_string(std::get<std::string>(v)); };
  s.get = [field](const Scene& sc) { return Value{neural::to_string(field(const_cast<Scene&>(sc)))}; };
  return s;
}

void add_walking_connection_specs(std::vector<KeySpec>& specs, size_t i) {
  std::string p = "walking.connections[" + std::to_string(i) + "].";
  auto c = [i](Scene& s) -> neural::WalkingConnection& { return s.walking.connections[i]; };
  specs.push_back(walking_end(p + "from", true, "presynaptic: an oscillator's interneuron, or the brainstem",
                              [c](Scene& s) -> neural::WalkingEnd& { return c(s).from; }));
  specs.push_back(walking_end(p + "to", false,
                              "postsynaptic: the other oscillator's interneuron, or an MN group of the source's region",
                              [c](Scene& s) -> neural::WalkingEnd& { return c(s).to; }));
  KeySpec side{p + "side", Kind::String, "-", "[E] paper 4.2", "target on the same side or the opposite side (symmetric pair)",
               {}, {"ipsilateral", "contralateral"}, {}, {}};
  side.set = [c](Scene& s, const Value& v) { c(s).contralateral = std::get<std::string>(v) == "contralateral"; };
  side.get = [c](const Scene& s) {
    return Value{std::string(c(const_cast<Scene&>(s)).contralateral ? "contralateral" : "ipsilateral")};
  };
  specs.push_back(std::move(side));
  specs.push_back(number(p + "weight", "-", kWeightRange, "[P] paper 4.2",
                         "synaptic weight: <= 0 from an inhibitory cell, >= 0 from an excitatory one or the brainstem",
                         [c](Scene& s) -> double& { return c(s).weight; }));
}

void add_walking_specs(std::vector<KeySpec>& s, const Scene& scene) {
  s.push_back(choice("controller.kind", "[E] paper 4.2",
                     "lamprey: the swimming CPG alone; salamander: swimming + walking CPG (body.kind = salamander)",
                     {"lamprey", "salamander"},
                     [](Scene& x, const std::string& v) {
                       x.controller = v == "salamander" ? ControllerKind::Salamander : ControllerKind::Lamprey;
                     },
                     [](const Scene& x) { return std::string(to_string(x.controller)); }));
  s.push_back(integer("walking.anterior_joints", "joints", {1, 98}, "[I]",
                      "trunk joints 0 .. this − 1 are the anterior oscillator's region, the rest the posterior's",
                      [](Scene& x) -> int& { return x.walking.anterior_joints; }));
  s.push_back(number("walking.kick_left", "-", {0, 10}, "[E] paper 4.2",
                     "ξ+ given at t = 0 to the left EIN, CIN, LIN of the anterior oscillator (0: none)",
                     [](Scene& x) -> double& { return x.walking.kick_left; }));
  for (size_t i = 0; i < scene.walking.connections.size(); ++i) add_walking_connection_specs(s, i);
  s.push_back(number("drive.walking", "-", {0, 10}, "[E] paper 4.2",
                     "brainstem drive of the walking pathway (salamander controller)",
                     [](Scene& x) -> double& { return x.salamander_drive.walking; }));
  s.push_back(number("drive.limb_flexor", "-", {0, 10}, "[E] paper 4.2",
                     "ξ+ input to every limb flexor MN: holds the limbs along the trunk for swimming",
                     [](Scene& x) -> double& { return x.salamander_drive.limb_flexor; }));
  s.push_back(number("drive.switch_time_s", "s", {0, 1e5}, "[I]",
                     "from this time the drive.after_switch levels apply (0: no switch; < simulation.duration_s)",
                     [](Scene& x) -> double& { return x.salamander_drive.switch_time_s; }));
  s.push_back(number("drive.after_switch.global", "-", {0, 10}, "[I]", "drive.global after the switch",
                     [](Scene& x) -> double& { return x.salamander_drive.after_global; }));
  s.push_back(number("drive.after_switch.walking", "-", {0, 10}, "[I]", "drive.walking after the switch",
                     [](Scene& x) -> double& { return x.salamander_drive.after_walking; }));
  s.push_back(number("drive.after_switch.limb_flexor", "-", {0, 10}, "[I]", "drive.limb_flexor after the switch",
                     [](Scene& x) -> double& { return x.salamander_drive.after_limb_flexor; }));
}

std::vector<KeySpec> make_specs(const Scene& scene) {
  std::vector<KeySpec> s;
  add_top_level_specs(s);
  add_simulation_specs(s);
  add_drive_specs(s);
  add_neural_specs(s, scene);
  add_analysis_specs(s);
  add_body_specs(s);
  add_muscle_specs(s);
  add_feet_specs(s);
  add_medium_specs(s);
  add_mechanics_specs(s);
  add_walking_specs(s, scene);
  return s;
}

// ---------------------------------------------------------------------------------------------
// Errors

[[noreturn]] void fail(const std::string& where, const std::string& key, const std::string& what) {
  throw SceneError(where + ": " + key + ": " + what);
}
[[noreturn]] void fail_value(const std::string& where, const std::string& key, const std::string& value,
                             const std::string& what) {
  throw SceneError(where + ": " + key + " = " + value + ": " + what);
}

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

const KeySpec* find_spec(const std::vector<KeySpec>& specs, const std::string& key) {
  for (const auto& s : specs)
    if (s.key == key) return &s;
  return nullptr;
}

// Known child names directly under `prefix` ("" for the top level), for "unknown key" messages.
std::string known_children(const std::vector<KeySpec>& specs, const std::string& prefix) {
  std::vector<std::string> names;
  auto add = [&](const std::string& full) {
    if (full.compare(0, prefix.size(), prefix) != 0) return;
    std::string rest = full.substr(prefix.size());
    rest = rest.substr(0, rest.find_first_of(".["));
    if (std::find(names.begin(), names.end(), rest) == names.end()) names.push_back(rest);
  };
  for (const auto& s : specs) add(s.key);
  for (const auto& a : table_arrays()) add(a.key);
  if (prefix.empty()) add("base");
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

[[noreturn]] void fail_unknown(const std::vector<KeySpec>& specs, const std::string& where, const std::string& key) {
  auto dot = key.find_last_of('.');
  std::string prefix = dot == std::string::npos ? "" : key.substr(0, dot + 1);
  std::string known = known_children(specs, prefix);
  std::string section = prefix.empty() ? "the top level" : "[" + prefix.substr(0, prefix.size() - 1) + "]";
  fail(where, key, "unknown key" + (known.empty() ? std::string() : " (" + section + " has: " + known + ")"));
}

bool is_section(const std::vector<KeySpec>& specs, const std::string& key) {
  std::string p = key + ".";
  for (const auto& s : specs)
    if (s.key.compare(0, p.size(), p) == 0) return true;
  return false;
}

// Range and choice checks shared by file values and --set values.
void check_value(const KeySpec& spec, const Value& v, const std::string& where, const std::string& shown) {
  switch (spec.kind) {
    case Kind::Number:
    case Kind::Int:
      if (!spec.range.contains(as_double(v))) fail_value(where, spec.key, shown, "must be " + requirement(spec));
      break;
    case Kind::IntArray:
      for (auto x : std::get<std::vector<std::int64_t>>(v))
        if (!spec.range.contains(static_cast<double>(x))) fail_value(where, spec.key, shown, "must be " + requirement(spec));
      break;
    case Kind::NumberArray:
      for (auto x : std::get<std::vector<double>>(v))
        if (!spec.range.contains(x)) fail_value(where, spec.key, shown, "must be " + requirement(spec));
      break;
    case Kind::String:
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), std::get<std::string>(v)) == spec.choices.end())
        fail_value(where, spec.key, shown, "must be " + requirement(spec));
      break;
    case Kind::Bool: break;
  }
}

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
      try {
        toml::table t = toml::parse("v = " + text);
        return from_node(spec, *t.get("v"));
      } catch (const toml::parse_error&) {
        return std::nullopt;
      }
    }
  }
  return std::nullopt;
}

void origin_or_default(const Scene& s, const std::string& key, std::string& where, std::string& note) {
  auto it = s.origin.find(key);
  if (it != s.origin.end()) {
    where = it->second;
    note.clear();
  } else {
    where = s.path.empty() ? std::string("built-in scene") : s.path.string();
    note = " (built-in default)";
  }
}

[[noreturn]] void fail_cross(const Scene& s, const std::string& key, const std::string& value, const std::string& what) {
  std::string where, note;
  origin_or_default(s, key, where, note);
  throw SceneError(where + ": " + key + " = " + value + note + ": " + what);
}

// The engine validates what the schema's ranges cannot (array lengths against link_count, limb
// joints against the trunk); its message names the field by the scene's dotted key.
void validate_closed_loop(const Scene& s) {
  try {
    const engine::Body body = engine::build_body(s.body);
    engine::validate(s.medium);
    (void)scenes::joint_segments(s.wiring, body.trunk_joint_count, s.cpg.segments);
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    for (const char* prefix : {"body: ", "medium: "})
      if (msg.rfind(prefix, 0) == 0) msg = msg.substr(std::string(prefix).size());
    const std::string key = msg.substr(0, msg.find_first_of(" :=["));
    std::string where, note;
    origin_or_default(s, key, where, note);
    throw SceneError(where + ": " + msg);
  }
  if (s.wiring.edge_cells_at_joints && !s.cpg.edge_cell_segments.empty())
    fail_cross(s, "neural.edge_cells.segments", "[...]",
               "must be [] when wiring.edge_cells_at_joints = true (the sites are the joints' segments)");
}

// The walking keys: meaningful with the salamander controller only, and its connections must
// obey the architecture (neural::check_walking_connections).
void validate_walking(const Scene& s) {
  const auto& d = s.salamander_drive;
  if (s.controller == ControllerKind::Lamprey) {
    for (auto [v, key] : {std::pair{d.walking, "drive.walking"}, std::pair{d.limb_flexor, "drive.limb_flexor"},
                          std::pair{d.switch_time_s, "drive.switch_time_s"}}) {
      if (v != 0.0) fail_cross(s, key, fmt(v), "needs controller.kind = \"salamander\" (0 with the lamprey controller)");
    }
    return;
  }
  if (s.body_kind != BodyKind::Salamander)
    fail_cross(s, "controller.kind", "\"salamander\"", "needs body.kind = \"salamander\" (the walking CPG drives four limbs)");
  if (d.switch_time_s >= s.simulation.duration_s)
    fail_cross(s, "drive.switch_time_s", fmt(d.switch_time_s),
               "must be less than simulation.duration_s = " + fmt(s.simulation.duration_s) + " (0: no switch)");
  const int trunk_joints = s.body.trunk.link_count - 1;
  if (s.walking.anterior_joints >= trunk_joints)
    fail_cross(s, "walking.anterior_joints", std::to_string(s.walking.anterior_joints),
               "must be in [1, " + std::to_string(trunk_joints - 1) + "] (both regions need a trunk joint)");
  try {
    neural::check_walking_connections(s.walking.connections, neural::WalkingParams::from_swimming(s.cpg).segment);
  } catch (const std::invalid_argument& e) {
    std::string msg = e.what();
    const std::string key = msg.substr(0, msg.find(':'));
    std::string where, note;
    origin_or_default(s, key + ".weight", where, note);
    throw SceneError(where + ": " + msg);
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------

const char* to_string(ControllerKind kind) {
  return kind == ControllerKind::Salamander ? "salamander" : "lamprey";
}

const char* to_string(BodyKind kind) {
  switch (kind) {
    case BodyKind::None: return "none";
    case BodyKind::Lamprey: return "lamprey";
    case BodyKind::Salamander: return "salamander";
  }
  return "?";
}

Scene default_scene() { return Scene{}; }

void validate(const Scene& s) {
  const auto& sim = s.simulation;
  const int n = s.cpg.segments;
  if (sim.dt_s > sim.duration_s)
    fail_cross(s, "simulation.dt_s", fmt(sim.dt_s), "must not exceed simulation.duration_s = " + fmt(sim.duration_s));
  double k = sim.sample_interval_s / sim.dt_s;
  if (k < 1.0 - 1e-9)
    fail_cross(s, "simulation.sample_interval_s", fmt(sim.sample_interval_s),
               "must be at least simulation.dt_s = " + fmt(sim.dt_s));
  if (std::abs(k - std::round(k)) > 1e-9 * k)
    fail_cross(s, "simulation.sample_interval_s", fmt(sim.sample_interval_s),
               "must be a whole multiple of simulation.dt_s = " + fmt(sim.dt_s));
  // Forward Euler of a leaky integrator only follows the equation for dt well below its time
  // constant (it oscillates numerically above τ and diverges above 2τ).
  for (UnitType t : neural::kAllUnitTypes) {
    const auto& u = s.cpg.units[t];
    for (auto [tau, field] : {std::pair{u.tau_d_s, "tau_d_s"}, std::pair{u.tau_a_s, "tau_a_s"}}) {
      if (std::string(field) == "tau_a_s" && u.adaptation == 0.0) continue;
      if (sim.dt_s >= tau)
        fail_cross(s, "simulation.dt_s", fmt(sim.dt_s),
                   "must be less than every unit time constant (neural.units." + type_name(t) + "." + field +
                       " = " + fmt(tau) + ")");
    }
  }
  if (s.analysis.settle_s >= sim.duration_s)
    fail_cross(s, "analysis.settle_s", fmt(s.analysis.settle_s),
               "must be less than simulation.duration_s = " + fmt(sim.duration_s) + " (nothing would be analysed)");
  if (s.drive.extra_segments > n)
    fail_cross(s, "drive.extra_segments", std::to_string(s.drive.extra_segments),
               "must be in [0, " + std::to_string(n) + "] (neural.segments)");
  auto check_extent = [&](const std::string& key, int v) {
    if (v > n - 1)
      fail_cross(s, key, std::to_string(v),
                 "must be in [0, " + std::to_string(n - 1) + "] (neural.segments − 1: beyond the chain)");
  };
  for (size_t i = 0; i < s.cpg.connections.size(); ++i) {
    std::string p = "neural.connections[" + std::to_string(i) + "].";
    check_extent(p + "rostral_extent", s.cpg.connections[i].rostral_extent);
    check_extent(p + "caudal_extent", s.cpg.connections[i].caudal_extent);
  }
  for (size_t i = 0; i < s.cpg.edge_cell_connections.size(); ++i) {
    std::string p = "neural.edge_cells.connections[" + std::to_string(i) + "].";
    check_extent(p + "rostral_extent", s.cpg.edge_cell_connections[i].rostral_extent);
    check_extent(p + "caudal_extent", s.cpg.edge_cell_connections[i].caudal_extent);
  }
  std::set<int> sites;
  for (int seg : s.cpg.edge_cell_segments) {
    std::string shown = std::to_string(seg);
    if (seg > n - 1)
      fail_cross(s, "neural.edge_cells.segments", "[.., " + shown + ", ..]",
                 "each must be in [0, " + std::to_string(n - 1) + "] (neural.segments − 1)");
    if (!sites.insert(seg).second)
      fail_cross(s, "neural.edge_cells.segments", "[.., " + shown + ", ..]", "sites must be distinct");
  }
  if (s.closed_loop()) validate_closed_loop(s);
  validate_walking(s);
  if (n >= 2) {
    const auto& a = s.analysis;
    if (a.last_lag_segment > n - 2)
      fail_cross(s, "analysis.last_lag_segment", std::to_string(a.last_lag_segment),
                 "must be in [analysis.first_lag_segment, " + std::to_string(n - 2) + "] (neural.segments − 2)");
    if (a.first_lag_segment > a.last_lag_segment)
      fail_cross(s, "analysis.first_lag_segment", std::to_string(a.first_lag_segment),
                 "must be in [0, analysis.last_lag_segment = " + std::to_string(a.last_lag_segment) + "]");
  }
}

namespace {
// One assignment, checked on its own (key, type, range) but not against the other keys: a list of
// overrides is validated as a whole once they are all in, so their order does not matter.
void assign(Scene& scene, const std::string& assignment, const std::string& where) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError(where + " " + assignment + ": expected KEY=VALUE (e.g. drive.global=0.5)");
  std::string key = assignment.substr(0, eq);
  std::string text = assignment.substr(eq + 1);
  auto specs = make_specs(scene);
  const KeySpec* spec = find_spec(specs, key);
  if (!spec) {
    for (const auto& a : table_arrays()) {
      if (key.compare(0, a.key.size() + 1, a.key + "[") != 0) continue;
      size_t count = a.key == "neural.connections"    ? scene.cpg.connections.size()
                     : a.key == "walking.connections" ? scene.walking.connections.size()
                                                      : scene.cpg.edge_cell_connections.size();
      std::string have = count == 0 ? "none" : "indices 0-" + std::to_string(count - 1);
      fail(where, key,
           "unknown key (" + a.key + " has " + std::to_string(count) + " entries, " + have +
               "; fields: " + known_children(make_specs(scene), a.key + "[0].") + ")");
    }
    if (is_section(specs, key)) fail(where, key, "is a section, not a key (it has: " + known_children(specs, key + ".") + ")");
    fail_unknown(specs, where, key);
  }
  auto v = parse_set_value(*spec, text);
  if (!v) fail_value(where, key, text, "must be " + requirement(*spec));
  check_value(*spec, *v, where, text);
  spec->set(scene, *v);
  scene.origin[key] = where;
}
}  // namespace

void apply_override(Scene& scene, const std::string& assignment, const std::string& where) {
  assign(scene, assignment, where);
  validate(scene);
}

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

// ---------------------------------------------------------------------------------------------

std::vector<KeyDoc> scene_keys(const Scene& scene) {
  std::vector<KeyDoc> out;
  for (const auto& s : make_specs(scene)) {
    KeyDoc d;
    d.key = s.key;
    d.type = kind_short(s.kind);
    d.unit = s.unit;
    d.value = value_text(s.get(scene));
    d.range = allowed_text(s);
    d.tag = s.tag;
    d.meaning = s.meaning;
    out.push_back(std::move(d));
  }
  return out;
}

std::string format_keys(const std::vector<KeyDoc>& keys) {
  size_t wk = 3, wt = 4, wu = 4, wv = 7, wr = 5, wg = 3;
  for (const auto& k : keys) {
    wk = std::max(wk, k.key.size());
    wt = std::max(wt, k.type.size());
    wu = std::max(wu, k.unit.size());
    wv = std::max(wv, k.value.size());
    wr = std::max(wr, k.range.size());
    wg = std::max(wg, k.tag.size());
  }
  auto pad = [](const std::string& s, size_t w) { return s + std::string(w > s.size() ? w - s.size() : 0, ' '); };
  std::string out = pad("key", wk) + "  " + pad("type", wt) + "  " + pad("unit", wu) + "  " + pad("default", wv) + "  " +
                    pad("range", wr) + "  " + pad("tag", wg) + "  meaning\n";
  for (const auto& k : keys)
    out += pad(k.key, wk) + "  " + pad(k.type, wt) + "  " + pad(k.unit, wu) + "  " + pad(k.value, wv) + "  " +
           pad(k.range, wr) + "  " + pad(k.tag, wg) + "  " + k.meaning + "\n";
  return out;
}

std::string format_keys_markdown(const std::vector<KeyDoc>& keys) {
  auto cell = [](std::string v) {
    for (size_t p = v.find('|'); p != std::string::npos; p = v.find('|', p + 2)) v.replace(p, 1, "\\|");
    return v;
  };
  std::string out = "| key | type | unit | default | allowed | model.md | meaning |\n|---|---|---|---|---|---|---|\n";
  std::vector<std::string> seen;
  // array key ("neural.connections") → its entries' field names and rows of values
  std::vector<std::pair<std::string, std::vector<std::string>>> fields;
  std::map<std::string, std::map<std::string, std::map<std::string, std::string>>> rows;
  for (const auto& k : keys) {
    auto open = k.key.find('[');
    if (open == std::string::npos) {
      out += "| `" + k.key + "` | " + k.type + " | " + k.unit + " | " + cell(k.value) + " | " + cell(k.range) + " | " +
             k.tag + " | " + k.meaning + " |\n";
      continue;
    }
    auto close = k.key.find(']', open);
    std::string array = k.key.substr(0, open), index = k.key.substr(open + 1, close - open - 1);
    std::string field = k.key.substr(close + 2);
    std::string pattern = array + "[i]." + field;
    if (std::find(seen.begin(), seen.end(), pattern) == seen.end()) {
      seen.push_back(pattern);
      out += "| `" + pattern + "` | " + k.type + " | " + k.unit + " | (table below) | " + cell(k.range) + " | " + k.tag +
             " | " + k.meaning + " |\n";
      auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& f) { return f.first == array; });
      if (it == fields.end()) {
        fields.push_back({array, {}});
        it = fields.end() - 1;
      }
      if (std::find(it->second.begin(), it->second.end(), field) == it->second.end()) it->second.push_back(field);
    }
    rows[array][index][field] = k.value;
  }
  for (const auto& [array, names] : fields) {
    out += "\nDefault `" + array + "` entries:\n\n| i |";
    for (const auto& n : names) out += " " + n + " |";
    out += "\n|---|";
    for (size_t i = 0; i < names.size(); ++i) out += "---|";
    out += "\n";
    std::vector<std::pair<int, const std::map<std::string, std::string>*>> ordered;
    for (const auto& [index, values] : rows[array]) ordered.emplace_back(std::stoi(index), &values);
    std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    for (const auto& [index, values] : ordered) {
      out += "| " + std::to_string(index) + " |";
      for (const auto& n : names) ((out += ' ') += cell(values->at(n))) += " |";  // appends: GCC 12 -Wrestrict false positive
      out += "\n";
    }
  }
  return out;
}

}  // namespace animat::scenes
