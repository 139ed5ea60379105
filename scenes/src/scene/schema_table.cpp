// The schema table: one KeySpec per leaf key, with its type, unit, range, source and meaning. The
// loader, `--set`, the validation messages and the generated key reference all read it.
#include "schema_table.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <optional>

namespace animat::scenes {

const char* to_string(BodyKind kind) {
  switch (kind) {
    case BodyKind::None:
      return "none";
    case BodyKind::Lamprey:
      return "lamprey";
    case BodyKind::Salamander:
      return "salamander";
  }
  return "?";
}

const char* to_string(ControllerKind kind) { return kind == ControllerKind::Salamander ? "salamander" : "lamprey"; }

namespace detail {

using neural::UnitType;

std::string fmt(double v) {
  if (std::isnan(v)) return "nan";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

namespace {

std::string range_text(const Range& r) {
  return std::string(r.lo_open ? "(" : "[") + fmt(r.lo) + ", " + fmt(r.hi) + (r.hi_open ? ")" : "]");
}

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Bool:
      return "a bool (true|false)";
    case Kind::Int:
      return "an integer";
    case Kind::Number:
      return "a number";
    case Kind::String:
      return "a string";
    case Kind::IntArray:
      return "an array of integers";
    case Kind::NumberArray:
      return "an array of numbers";
  }
  return "?";
}

}  // namespace

const char* kind_short(Kind k) {
  switch (k) {
    case Kind::Bool:
      return "bool";
    case Kind::Int:
      return "integer";
    case Kind::Number:
      return "number";
    case Kind::String:
      return "string";
    case Kind::IntArray:
      return "integer array";
    case Kind::NumberArray:
      return "number array";
  }
  return "?";
}

std::string allowed_text(const KeySpec& s) {
  switch (s.kind) {
    case Kind::Bool:
      return "true|false";
    case Kind::String: {
      if (s.choices.empty()) return "any text";
      std::string out;
      for (const auto& c : s.choices) out += (out.empty() ? "" : "|") + c;
      return out;
    }
    case Kind::IntArray:
    case Kind::NumberArray:
      return "each in " + range_text(s.range);
    default:
      return range_text(s.range);
  }
}

// What the key must be, for messages: "a number in [0, 10]", "one of EIN|CIN|LIN|MN".
std::string requirement(const KeySpec& s) {
  switch (s.kind) {
    case Kind::Bool:
      return "a bool (true|false)";
    case Kind::String:
      return s.choices.empty() ? "a string" : "one of " + allowed_text(s);
    case Kind::IntArray:
      return "an array of integers, " + allowed_text(s);
    case Kind::NumberArray:
      return "an array of numbers, " + allowed_text(s);
    default:
      return std::string(kind_name(s.kind)) + " in " + range_text(s.range);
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

namespace {

constexpr std::array<UnitType, 4> kTargetTypes{UnitType::EIN, UnitType::CIN, UnitType::LIN, UnitType::MN};
const std::vector<std::string> kTargetNames{"EIN", "CIN", "LIN", "MN"};
const std::array<const char*, neural::kUnitTypes> kTypeNames{"EIN", "CIN", "LIN", "MN", "EC"};

UnitType type_from_choice(const std::string& s) {
  for (size_t i = 0; i < kTargetNames.size(); ++i)
    if (kTargetNames[i] == s) return kTargetTypes[i];
  return UnitType::EIN;  // unreachable: choices are checked before set
}

}  // namespace

std::string type_name(UnitType t) { return kTypeNames[static_cast<size_t>(t)]; }

namespace {

double as_double(const Value& v) {
  return std::holds_alternative<double>(v) ? std::get<double>(v) : static_cast<double>(std::get<std::int64_t>(v));
}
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
  specs.push_back(type_choice(p + "from", "[R+S] paper §2", "presynaptic cell type",
                              [c](Scene& s) -> UnitType& { return c(s).from; }));
  specs.push_back(type_choice(p + "to", "[R+S] paper §2", "postsynaptic cell type",
                              [c](Scene& s) -> UnitType& { return c(s).to; }));
  specs.push_back(boolean(p + "contralateral", "[R+S] paper §2", "target on the opposite side",
                          [c](Scene& s) -> bool& { return c(s).contralateral; }));
  specs.push_back(number(p + "weight", "-", kWeightRange, "[R+S] paper §2", "synaptic weight, < 0 inhibitory",
                         [c](Scene& s) -> double& { return c(s).weight; }));
  specs.push_back(integer(p + "rostral_extent", "segments", kExtentRange, "[I] paper §2",
                          "segments the projection reaches towards the head (≤ neural.segments − 1)",
                          [c](Scene& s) -> int& { return c(s).rostral_extent; }));
  specs.push_back(integer(p + "caudal_extent", "segments", kExtentRange, "[I] paper §2",
                          "segments the projection reaches towards the tail (≤ neural.segments − 1)",
                          [c](Scene& s) -> int& { return c(s).caudal_extent; }));
}

void add_edge_connection_specs(std::vector<KeySpec>& specs, size_t i) {
  std::string p = "neural.edge_cells.connections[" + std::to_string(i) + "].";
  auto c = [i](Scene& s) -> neural::EdgeCellConnection& { return s.cpg.edge_cell_connections[i]; };
  specs.push_back(type_choice(p + "to", "[I] paper §3.3", "postsynaptic cell type",
                              [c](Scene& s) -> UnitType& { return c(s).to; }));
  specs.push_back(boolean(p + "contralateral", "[I] paper §3.3", "target on the opposite side",
                          [c](Scene& s) -> bool& { return c(s).contralateral; }));
  specs.push_back(number(p + "weight", "-", kWeightRange, "[I] paper §3.3", "synaptic weight, < 0 inhibitory",
                         [c](Scene& s) -> double& { return c(s).weight; }));
  specs.push_back(integer(p + "rostral_extent", "segments", kExtentRange, "[I] paper §3.3",
                          "segments reached towards the head of the site (≤ neural.segments − 1)",
                          [c](Scene& s) -> int& { return c(s).rostral_extent; }));
  specs.push_back(integer(p + "caudal_extent", "segments", kExtentRange, "[I] paper §3.3",
                          "segments reached towards the tail of the site (≤ neural.segments − 1)",
                          [c](Scene& s) -> int& { return c(s).caudal_extent; }));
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
  s.push_back(number("simulation.duration_s", "s", {0, 1e5, true, false}, "[I] our choice", "simulated time",
                     [](Scene& x) -> double& { return x.simulation.duration_s; }));
  s.push_back(number("simulation.dt_s", "s", {0, 0.01, true, false}, "[I] our choice",
                     "forward-Euler step (< every unit time constant)",
                     [](Scene& x) -> double& { return x.simulation.dt_s; }));
  s.push_back(number("simulation.sample_interval_s", "s", {0, 10, true, false}, "[I]",
                     "trace.csv row spacing; a whole multiple of simulation.dt_s",
                     [](Scene& x) -> double& { return x.simulation.sample_interval_s; }));
  s.push_back(number("initial.kick_left", "-", {0, 10}, "[I] our choice",
                     "ξ+ given to the left EIN and CIN of every segment at t = 0 (0: none)",
                     [](Scene& x) -> double& { return x.initial.kick_left; }));
}

// These names are fixed so scripts can rely on them.
void add_drive_specs(std::vector<KeySpec>& s) {
  s.push_back(number("drive.global", "-", {0, 10}, "[I] docs/reproduction.md",
                     "tonic brainstem drive to every segment, both sides",
                     [](Scene& x) -> double& { return x.drive.global; }));
  s.push_back(number("drive.extra", "-", {-10, 10}, "[I] paper §2",
                     "added to the drive of the first drive.extra_segments rostral segments",
                     [](Scene& x) -> double& { return x.drive.extra; }));
  s.push_back(integer("drive.extra_segments", "segments", {0, kMaxSegments}, "[I] paper §2",
                      "rostral segments receiving drive.extra (≤ neural.segments)",
                      [](Scene& x) -> int& { return x.drive.extra_segments; }));
  s.push_back(number("drive.asymmetry", "-", {-10, 10}, "[I] paper §2",
                     "added on the left side, subtracted on the right",
                     [](Scene& x) -> double& { return x.drive.asymmetry; }));
}

// Entries of the arrays of tables are listed per index of the scene's current lists.
void add_neural_specs(std::vector<KeySpec>& s, const Scene& scene) {
  s.push_back(integer("neural.segments", "segments", {1, kMaxSegments}, "[E] paper §2", "segments in the chain",
                      [](Scene& x) -> int& { return x.cpg.segments; }));
  for (UnitType t : neural::kAllUnitTypes) {
    std::string p = "neural.units." + type_name(t) + ".";
    std::string tag = t == UnitType::EC ? "[I] Ekeberg 1993" : "[R+S] Ekeberg 1993";
    auto u = [t](Scene& x) -> neural::UnitParams& { return x.cpg.units[t]; };
    s.push_back(number(p + "threshold", "-", {-100, 100}, tag, "threshold Θ",
                       [u](Scene& x) -> double& { return u(x).threshold; }));
    s.push_back(
        number(p + "gain", "-", {0, 100, true, false}, tag, "gain Γ", [u](Scene& x) -> double& { return u(x).gain; }));
    s.push_back(number(p + "tau_d_s", "s", {0, 10, true, false}, tag, "time constant τ_D of ξ+ and ξ−",
                       [u](Scene& x) -> double& { return u(x).tau_d_s; }));
    s.push_back(number(p + "adaptation", "-", {0, 100}, tag, "adaptation weight μ",
                       [u](Scene& x) -> double& { return u(x).adaptation; }));
    s.push_back(number(p + "tau_a_s", "s", {0, 100, true, false}, tag, "adaptation time constant τ_A",
                       [u](Scene& x) -> double& { return u(x).tau_a_s; }));
  }
  for (size_t i = 0; i < kTargetTypes.size(); ++i) {
    s.push_back(number("neural.drive_weight." + kTargetNames[i], "-", {0, 100}, "[R+S] paper §2",
                       "weight of the brainstem drive onto " + kTargetNames[i],
                       [i](Scene& x) -> double& { return x.cpg.drive_weight[i]; }));
  }
  for (size_t i = 0; i < scene.cpg.connections.size(); ++i) add_connection_specs(s, i);
  {
    KeySpec e{"neural.edge_cells.segments",
              Kind::IntArray,
              "segment",
              "[I] paper §3.3",
              "segment index of each edge-cell site (distinct, < neural.segments); [] = no edge cells",
              {0, kMaxSegments - 1},
              {},
              {},
              {}};
    e.set = [](Scene& sc, const Value& v) {
      const auto& a = std::get<std::vector<std::int64_t>>(v);
      sc.cpg.edge_cell_segments.assign(a.size(), 0);
      std::transform(a.begin(), a.end(), sc.cpg.edge_cell_segments.begin(),
                     [](std::int64_t x) { return static_cast<int>(x); });
    };
    e.get = [](const Scene& sc) {
      std::vector<std::int64_t> a(sc.cpg.edge_cell_segments.begin(), sc.cpg.edge_cell_segments.end());
      return Value{a};
    };
    s.push_back(std::move(e));
  }
  s.push_back(number("neural.edge_cells.gain_per_m", "1/m", {0, 1e5}, "[I] paper §3.3",
                     "edge-cell ξ+ input per metre of elongation of its side",
                     [](Scene& x) -> double& { return x.cpg.edge_cell_gain_per_m; }));
  for (size_t i = 0; i < scene.cpg.edge_cell_connections.size(); ++i) add_edge_connection_specs(s, i);
}

void add_analysis_specs(std::vector<KeySpec>& s) {
  s.push_back(number("analysis.settle_s", "s", {0, 1e5}, "[I] our choice",
                     "samples before this time are not analysed (a run not longer analyses its second half)",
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
  s.push_back(integer("analysis.first_lag_segment", "segment", {0, kMaxSegments - 2}, "[E] paper §2",
                      "first 0-based segment whose lag to the next is averaged (≤ last_lag_segment)",
                      [](Scene& x) -> int& { return x.analysis.first_lag_segment; }));
  s.push_back(integer("analysis.last_lag_segment", "segment", {0, kMaxSegments - 2}, "[E] paper §2",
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
// Geometry is bounded to what a body can physically be, not merely "> 0": a link of 1e-300 m or a
// density of 1e-300 kg/m^3 gives masses and inertias that underflow (subnormal or zero), and the
// rigid-body solver then fails inside its own normalisations. 0.1 mm .. 10 m spans every animal
// the model describes (links of 10-30 mm, limbs of a few mm) with orders of magnitude to spare.
constexpr Range kPositiveLength{1e-4, 10};  // m
constexpr Range kDensityRange{1, 1e5};      // kg/m^3: from gases' order to well above any metal
constexpr Range kGainRange{0, 1e9};

void add_body_specs(std::vector<KeySpec>& s) {
  s.push_back(choice(
      "body.kind", "[E] paper §4.1",
      "what the CPG drives: none (neural only), lamprey (10 trunk links), salamander (+4 limbs)",
      {"none", "lamprey", "salamander"},
      [](Scene& x, const std::string& v) {
        x.body_kind = v == "lamprey" ? BodyKind::Lamprey : v == "salamander" ? BodyKind::Salamander : BodyKind::None;
        // The engine's presets say what each body is; the other body.* keys stay as set.
        const engine::BodyParams preset =
            x.body_kind == BodyKind::Salamander ? engine::salamander_body_params() : engine::lamprey_body_params();
        x.body.limbs.enabled = preset.limbs.enabled;
      },
      [](const Scene& x) { return std::string(to_string(x.body_kind)); }));
  s.push_back(number("body.density_kg_m3", "kg/m³", kDensityRange, "[E] paper §4.1", "body density (water: 1000)",
                     [](Scene& x) -> double& { return x.body.density_kg_m3; }));
  s.push_back(number("body.water_density_kg_m3", "kg/m³", {0, 1e5, true, false}, "[E] paper Table 2",
                     "water density in λ = ½ ρ C A", [](Scene& x) -> double& { return x.body.water_density_kg_m3; }));
  s.push_back(integer("body.trunk.link_count", "links", {2, 100}, "[P] paper §4.1",
                      "trunk links (joints = links − 1); the per-link arrays must have this length",
                      [](Scene& x) -> int& { return x.body.trunk.link_count; }));
  s.push_back(number("body.trunk.link_length_m", "m", kPositiveLength, "[P] paper §4.1", "length of every trunk link",
                     [](Scene& x) -> double& { return x.body.trunk.link_length_m; }));
  s.push_back(number("body.trunk.height_m", "m", kPositiveLength, "[P] paper §4.1",
                     "height of the elliptic cross-section",
                     [](Scene& x) -> double& { return x.body.trunk.height_m; }));
  s.push_back(numbers("body.trunk.widths_m", "m", kPositiveLength, "[P] paper Table 2",
                      "width of each trunk link, head first",
                      [](Scene& x) -> std::vector<double>& { return x.body.trunk.widths_m; }));
  s.push_back(numbers("body.trunk.c_perp", "-", {0, 100}, "[P] paper Table 2",
                      "perpendicular drag coefficient C⊥ of each trunk link",
                      [](Scene& x) -> std::vector<double>& { return x.body.trunk.c_perp; }));
  s.push_back(numbers("body.trunk.lambda_par", "N·s²/m²", {0, 100}, "[P] paper Table 2",
                      "parallel drag λ∥ of each trunk link",
                      [](Scene& x) -> std::vector<double>& { return x.body.trunk.lambda_par; }));
  s.push_back(number("body.limbs.length_m", "m", kPositiveLength, "[P] paper Table 2", "limb length (salamander)",
                     [](Scene& x) -> double& { return x.body.limbs.length_m; }));
  s.push_back(number("body.limbs.width_m", "m", kPositiveLength, "[P] paper Table 2", "limb width (circular section)",
                     [](Scene& x) -> double& { return x.body.limbs.width_m; }));
  s.push_back(number("body.limbs.c_perp", "-", {0, 100}, "[I] paper Table 2", "limb perpendicular drag coefficient",
                     [](Scene& x) -> double& { return x.body.limbs.c_perp; }));
  s.push_back(number("body.limbs.lambda_par", "N·s²/m²", {0, 100}, "[P] paper Table 2", "limb parallel drag λ∥",
                     [](Scene& x) -> double& { return x.body.limbs.lambda_par; }));
  s.push_back(integer("body.limbs.fore_joint", "joint", {0, 98}, "[E] paper §4.1",
                      "0-based trunk joint of the forelimbs",
                      [](Scene& x) -> int& { return x.body.limbs.fore_joint; }));
  s.push_back(integer("body.limbs.hind_joint", "joint", {0, 98}, "[E] paper §4.1",
                      "0-based trunk joint of the hindlimbs",
                      [](Scene& x) -> int& { return x.body.limbs.hind_joint; }));
}

void add_feet_specs(std::vector<KeySpec>& s) {
  s.push_back(boolean("feet.pin", "[E] paper App. A",
                      "pin a stance foot to the ground (false: feet never pinned, an ablation)",
                      [](Scene& x) -> bool& { return x.body.feet.pin; }));
  s.push_back(number("feet.stance_margin", "-", {0, 1}, "[I] paper App. A",
                     "a limb is in stance while flexor MN > extensor MN + this margin (paper: 0)",
                     [](Scene& x) -> double& { return x.body.feet.stance_margin; }));
}

// Key names fixed so scripts can rely on them: muscle.trunk.alpha|beta|gamma|delta, muscle.limb.*.
void add_muscle_specs(std::vector<KeySpec>& s) {
  for (const char* which : {"trunk", "limb"}) {
    const bool trunk = std::string(which) == "trunk";
    const std::string p = std::string("muscle.") + which + ".";
    const std::string tag = trunk ? "[R,P] paper App. A" : "[I] paper App. A";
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
  s.push_back(choice(
      "medium.kind", "[E] paper App. A", "water (drag on every link) or ground (trunk friction, pinned feet)",
      {"water", "ground"},
      [](Scene& x, const std::string& v) {
        x.medium.kind = v == "ground" ? engine::MediumKind::Ground : engine::MediumKind::Water;
      },
      [](const Scene& x) { return std::string(engine::to_string(x.medium.kind)); }));
  s.push_back(boolean("medium.counter_flow.enabled", "[E] paper §3.3",
                      "a band of water flowing towards −x (the speed barrier)",
                      [](Scene& x) -> bool& { return x.medium.water.counter_flow.enabled; }));
  s.push_back(number("medium.counter_flow.x_start_m", "m", {-1e3, 1e3}, "[I] paper §3.3",
                     "world x of the band's upstream edge",
                     [](Scene& x) -> double& { return x.medium.water.counter_flow.x_start_m; }));
  s.push_back(number("medium.counter_flow.width_m", "m", {0, 1e3, true, false}, "[E] paper §3.3",
                     "band width (half the body)",
                     [](Scene& x) -> double& { return x.medium.water.counter_flow.width_m; }));
  s.push_back(number("medium.counter_flow.speed_m_s", "m/s", {0, 100}, "[P] paper §3.3",
                     "flow speed inside the band, towards −x",
                     [](Scene& x) -> double& { return x.medium.water.counter_flow.speed_m_s; }));
  s.push_back(number("medium.ground.mu", "-", {0, 10}, "[I] paper App. A", "sliding friction coefficient of the trunk",
                     [](Scene& x) -> double& { return x.medium.ground.mu; }));
  s.push_back(number("medium.ground.g_m_s2", "m/s²", {0, 100, true, false}, "[I] paper App. A", "gravity",
                     [](Scene& x) -> double& { return x.medium.ground.g_m_s2; }));
  s.push_back(number("medium.ground.smoothing_speed_m_s", "m/s", {0, 10, true, false}, "[I] paper App. A",
                     "below this speed friction falls linearly to 0 (no chatter)",
                     [](Scene& x) -> double& { return x.medium.ground.smoothing_speed_m_s; }));
}

void add_mechanics_specs(std::vector<KeySpec>& s) {
  s.push_back(choice(
      "mechanics.backend", "-", "physics engine: ode, or the hand-written reference mechanics", {"ode", "reference"},
      [](Scene& x, const std::string& v) {
        x.backend = v == "reference" ? engine::Backend::Reference : engine::Backend::Ode;
      },
      [](const Scene& x) { return std::string(engine::to_string(x.backend)); }));
  s.push_back(choice(
      "mechanics.muscles", "-",
      "how the muscles' spring-damper is integrated: explicit (the torque from the state at the "
      "start of the step), or implicit (backward Euler in the constraint solve: stable for stiff "
      "or strongly damped muscles at any time step)",
      {"explicit", "implicit"},
      [](Scene& x, const std::string& v) {
        x.mechanics.muscles = v == "implicit" ? engine::MuscleScheme::Implicit : engine::MuscleScheme::Explicit;
      },
      [](const Scene& x) { return std::string(engine::to_string(x.mechanics.muscles)); }));
  s.push_back(number("mechanics.erp", "-", {0, 1, true, false}, "[I] paper App. A",
                     "fraction of joint error corrected per step (both backends)",
                     [](Scene& x) -> double& { return x.mechanics.erp; }));
  s.push_back(number("mechanics.max_speed_m_s", "m/s", {0, 1e6, true, false}, "[I]",
                     "a link faster than this ends the run as diverged",
                     [](Scene& x) -> double& { return x.mechanics.max_speed_m_s; }));
  s.push_back(integer("wiring.first_segment", "segment", {0, kMaxSegments - 1}, "[I] paper §3.2",
                      "0-based segment whose MNs drive trunk joint 0",
                      [](Scene& x) -> int& { return x.wiring.first_segment; }));
  s.push_back(integer("wiring.segment_stride", "segments", {1, kMaxSegments}, "[E] paper §3.2",
                      "segments between the MN sources of consecutive joints (every tenth)",
                      [](Scene& x) -> int& { return x.wiring.segment_stride; }));
  s.push_back(boolean("wiring.edge_cells_at_joints", "[I] paper §3.3",
                      "one edge-cell pair at each trunk joint's segment, stretched by that joint's bending "
                      "(replaces neural.edge_cells.segments)",
                      [](Scene& x) -> bool& { return x.wiring.edge_cells_at_joints; }));
}

const std::vector<std::string>& walking_end_names(bool sources) {
  static const std::vector<std::string> from{"brainstem",     "anterior.EIN",  "anterior.CIN", "anterior.LIN",
                                             "posterior.EIN", "posterior.CIN", "posterior.LIN"};
  static const std::vector<std::string> to{"anterior.EIN",  "anterior.CIN",  "anterior.LIN",   "posterior.EIN",
                                           "posterior.CIN", "posterior.LIN", "fore.flexor",    "fore.extensor",
                                           "hind.flexor",   "hind.extensor", "anterior.trunk", "posterior.trunk"};
  return sources ? from : to;
}

KeySpec walking_end(std::string key, bool source, std::string meaning,
                    std::function<neural::WalkingEnd&(Scene&)> field) {
  KeySpec s{
      std::move(key), Kind::String, "-", "[E] paper §4.2", std::move(meaning), {}, walking_end_names(source), {}, {}};
  s.set = [field](Scene& sc, const Value& v) {
    field(sc) = *neural::walking_end_from_string(std::get<std::string>(v));
  };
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
  KeySpec side{p + "side",
               Kind::String,
               "-",
               "[E] paper §4.2",
               "target on the same side or the opposite side (symmetric pair)",
               {},
               {"ipsilateral", "contralateral"},
               {},
               {}};
  side.set = [c](Scene& s, const Value& v) { c(s).contralateral = std::get<std::string>(v) == "contralateral"; };
  side.get = [c](const Scene& s) {
    return Value{std::string(c(const_cast<Scene&>(s)).contralateral ? "contralateral" : "ipsilateral")};
  };
  specs.push_back(std::move(side));
  specs.push_back(number(p + "weight", "-", kWeightRange, "[P] paper §4.2",
                         "synaptic weight: <= 0 from an inhibitory cell, >= 0 from an excitatory one or the brainstem",
                         [c](Scene& s) -> double& { return c(s).weight; }));
}

void add_walking_specs(std::vector<KeySpec>& s, const Scene& scene) {
  s.push_back(choice(
      "controller.kind", "[E] paper §4.2",
      "lamprey: the swimming CPG alone; salamander: swimming + walking CPG (body.kind = salamander)",
      {"lamprey", "salamander"},
      [](Scene& x, const std::string& v) {
        x.controller = v == "salamander" ? ControllerKind::Salamander : ControllerKind::Lamprey;
      },
      [](const Scene& x) { return std::string(to_string(x.controller)); }));
  s.push_back(integer("walking.anterior_joints", "joints", {1, 98}, "[I]",
                      "trunk joints 0 .. this − 1 are the anterior oscillator's region, the rest the posterior's",
                      [](Scene& x) -> int& { return x.walking.anterior_joints; }));
  s.push_back(number("walking.kick_left", "-", {0, 10}, "[E] paper §4.2",
                     "ξ+ given at t = 0 to the left EIN, CIN, LIN of the anterior oscillator (0: none)",
                     [](Scene& x) -> double& { return x.walking.kick_left; }));
  for (size_t i = 0; i < scene.walking.connections.size(); ++i) add_walking_connection_specs(s, i);
  s.push_back(number("drive.walking", "-", {0, 10}, "[E] paper §4.2",
                     "brainstem drive of the walking pathway (salamander controller)",
                     [](Scene& x) -> double& { return x.salamander_drive.walking; }));
  s.push_back(number("drive.walking_asymmetry", "-", {-10, 10}, "[I] paper §4.2",
                     "added to drive.walking on the left side, subtracted on the right (as drive.asymmetry for the "
                     "swimming pathway): turning while walking",
                     [](Scene& x) -> double& { return x.salamander_drive.walking_asymmetry; }));
  s.push_back(number("drive.limb_flexor", "-", {0, 10}, "[E] paper §4.2",
                     "ξ+ input to every limb flexor MN: holds the limbs along the trunk for swimming",
                     [](Scene& x) -> double& { return x.salamander_drive.limb_flexor; }));
  s.push_back(boolean("drive.walking_silent", "[I] paper §4.2",
                      "the walking oscillators held silent (the walking CPG not excited): each walking interneuron's "
                      "ξ+ held at its threshold minus all its excitatory weights; at drive.walking = 0 they are not "
                      "silent (EIN threshold −0.2)",
                      [](Scene& x) -> bool& { return x.salamander_drive.walking_silent; }));
  s.push_back(number("drive.switch_time_s", "s", {0, 1e5}, "[I]",
                     "from this time the drive.after_switch levels apply (0: no switch; < simulation.duration_s)",
                     [](Scene& x) -> double& { return x.salamander_drive.switch_time_s; }));
  s.push_back(number("drive.after_switch.global", "-", {0, 10}, "[I]", "drive.global after the switch",
                     [](Scene& x) -> double& { return x.salamander_drive.after_global; }));
  s.push_back(number("drive.after_switch.walking", "-", {0, 10}, "[I]", "drive.walking after the switch",
                     [](Scene& x) -> double& { return x.salamander_drive.after_walking; }));
  s.push_back(number("drive.after_switch.limb_flexor", "-", {0, 10}, "[I]", "drive.limb_flexor after the switch",
                     [](Scene& x) -> double& { return x.salamander_drive.after_limb_flexor; }));
  s.push_back(boolean("drive.after_switch.walking_silent", "[I]", "drive.walking_silent after the switch",
                      [](Scene& x) -> bool& { return x.salamander_drive.after_walking_silent; }));
}

// The engine's and neural's parameter structs name a bad field relative to the struct
// (ParameterError::field); this is the one table from those names to scene keys. "[i]" stands for
// an index, carried over when the key has one too and dropped when the key is the whole array.
struct FieldKey {
  const char* owner;
  const char* field;
  const char* key;
};
constexpr FieldKey kFieldKeys[] = {
    {"body", "density_kg_m3", "body.density_kg_m3"},
    {"body", "water_density_kg_m3", "body.water_density_kg_m3"},
    {"body", "trunk.link_count", "body.trunk.link_count"},
    {"body", "trunk.link_length_m", "body.trunk.link_length_m"},
    {"body", "trunk.height_m", "body.trunk.height_m"},
    {"body", "trunk.widths_m", "body.trunk.widths_m"},
    {"body", "trunk.widths_m[i]", "body.trunk.widths_m"},
    {"body", "trunk.c_perp", "body.trunk.c_perp"},
    {"body", "trunk.c_perp[i]", "body.trunk.c_perp"},
    {"body", "trunk.lambda_par", "body.trunk.lambda_par"},
    {"body", "trunk.lambda_par[i]", "body.trunk.lambda_par"},
    {"body", "limbs.length_m", "body.limbs.length_m"},
    {"body", "limbs.width_m", "body.limbs.width_m"},
    {"body", "limbs.c_perp", "body.limbs.c_perp"},
    {"body", "limbs.lambda_par", "body.limbs.lambda_par"},
    {"body", "limbs.fore_joint", "body.limbs.fore_joint"},
    {"body", "limbs.hind_joint", "body.limbs.hind_joint"},
    {"body", "trunk_muscle.alpha_nm", "muscle.trunk.alpha"},
    {"body", "trunk_muscle.beta_nm_per_rad", "muscle.trunk.beta"},
    {"body", "trunk_muscle.gamma", "muscle.trunk.gamma"},
    {"body", "trunk_muscle.delta_nms_per_rad", "muscle.trunk.delta"},
    {"body", "limb_muscle.alpha_nm", "muscle.limb.alpha"},
    {"body", "limb_muscle.beta_nm_per_rad", "muscle.limb.beta"},
    {"body", "limb_muscle.gamma", "muscle.limb.gamma"},
    {"body", "limb_muscle.delta_nms_per_rad", "muscle.limb.delta"},
    {"body", "feet.stance_margin", "feet.stance_margin"},
    {"medium", "water.counter_flow.x_start_m", "medium.counter_flow.x_start_m"},
    {"medium", "water.counter_flow.width_m", "medium.counter_flow.width_m"},
    {"medium", "water.counter_flow.speed_m_s", "medium.counter_flow.speed_m_s"},
    {"medium", "ground.mu", "medium.ground.mu"},
    {"medium", "ground.g_m_s2", "medium.ground.g_m_s2"},
    {"medium", "ground.smoothing_speed_m_s", "medium.ground.smoothing_speed_m_s"},
    {"cpg", "segments", "neural.segments"},
    {"cpg", "connections[i].from", "neural.connections[i].from"},
    {"cpg", "connections[i].to", "neural.connections[i].to"},
    {"cpg", "connections[i].weight", "neural.connections[i].weight"},
    {"cpg", "connections[i].rostral_extent", "neural.connections[i].rostral_extent"},
    {"cpg", "connections[i].caudal_extent", "neural.connections[i].caudal_extent"},
    {"cpg", "drive_weight.EIN", "neural.drive_weight.EIN"},
    {"cpg", "drive_weight.CIN", "neural.drive_weight.CIN"},
    {"cpg", "drive_weight.LIN", "neural.drive_weight.LIN"},
    {"cpg", "drive_weight.MN", "neural.drive_weight.MN"},
    {"cpg", "edge_cell_segments[i]", "neural.edge_cells.segments"},
    {"cpg", "edge_cell_gain_per_m", "neural.edge_cells.gain_per_m"},
    {"cpg", "edge_cell_connections[i].to", "neural.edge_cells.connections[i].to"},
    {"cpg", "edge_cell_connections[i].weight", "neural.edge_cells.connections[i].weight"},
    {"cpg", "edge_cell_connections[i].rostral_extent", "neural.edge_cells.connections[i].rostral_extent"},
    {"cpg", "edge_cell_connections[i].caudal_extent", "neural.edge_cells.connections[i].caudal_extent"},
    {"drive", "global", "drive.global"},
    {"drive", "extra", "drive.extra"},
    {"drive", "extra_segments", "drive.extra_segments"},
    {"drive", "asymmetry", "drive.asymmetry"},
    {"walking", "connections[i].from", "walking.connections[i].from"},
    {"walking", "connections[i].to", "walking.connections[i].to"},
    {"walking", "connections[i].side", "walking.connections[i].side"},
    {"walking", "connections[i].weight", "walking.connections[i].weight"},
    {"analysis", "settle_s", "analysis.settle_s"},
    {"analysis", "threshold_fraction", "analysis.threshold_fraction"},
    {"analysis", "min_amplitude", "analysis.min_amplitude"},
    {"analysis", "max_period_cv", "analysis.max_period_cv"},
    {"analysis", "min_bursts", "analysis.min_bursts"},
    {"analysis", "first_lag_segment", "analysis.first_lag_segment"},
    {"analysis", "last_lag_segment", "analysis.last_lag_segment"},
};

std::string with_index(const std::string& key, const std::string& index) {
  auto i = key.find("[i]");
  return i == std::string::npos ? key : key.substr(0, i + 1) + index + key.substr(i + 2);
}

}  // namespace
}  // namespace detail

std::optional<std::string> key_for_field(const std::string& owner, const std::string& field) {
  // "connections[12].weight" → pattern "connections[i].weight", index "12".
  std::string pattern = field, index;
  if (auto open = field.find('['); open != std::string::npos) {
    auto close = field.find(']', open);
    if (close == std::string::npos) return std::nullopt;
    index = field.substr(open + 1, close - open - 1);
    pattern = field.substr(0, open + 1) + "i" + field.substr(close);
  }
  for (const auto& f : detail::kFieldKeys) {
    if (owner != f.owner || pattern != f.field) continue;
    return detail::with_index(f.key, index);
  }
  return std::nullopt;
}

std::vector<std::string> field_table_keys() {
  std::vector<std::string> out;
  for (const auto& f : detail::kFieldKeys) {
    out.push_back(detail::with_index(f.key, "0"));
  }
  return out;
}

namespace detail {

const std::vector<TableArray>& table_arrays() {
  static const std::vector<TableArray> arrays{
      {"neural.connections",
       {"from", "to", "weight"},
       [](Scene& s, size_t n) { s.cpg.connections.assign(n, neural::SegmentConnection{}); },
       [](const Scene& s) { return s.cpg.connections.size(); }},
      {"neural.edge_cells.connections",
       {"to", "weight"},
       [](Scene& s, size_t n) { s.cpg.edge_cell_connections.assign(n, neural::EdgeCellConnection{}); },
       [](const Scene& s) { return s.cpg.edge_cell_connections.size(); }},
      {"walking.connections",
       {"from", "to", "weight"},
       [](Scene& s, size_t n) { s.walking.connections.assign(n, neural::WalkingConnection{}); },
       [](const Scene& s) { return s.walking.connections.size(); }},
  };
  return arrays;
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

[[noreturn]] void fail(const std::string& where, const std::string& key, const std::string& what) {
  throw SceneError(where + ": " + key + ": " + what, key, where);
}
[[noreturn]] void fail_value(const std::string& where, const std::string& key, const std::string& value,
                             const std::string& what) {
  throw SceneError(where + ": " + key + " = " + value + ": " + what, key, where);
}

const std::vector<KeySpec>& fixed_specs() {
  static const std::vector<KeySpec> specs = [] {
    Scene empty;
    for (const auto& a : table_arrays()) a.resize(empty, 0);
    return make_specs(empty);
  }();
  return specs;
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
        if (!spec.range.contains(static_cast<double>(x)))
          fail_value(where, spec.key, shown, "must be " + requirement(spec));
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
    case Kind::Bool:
      break;
  }
}

}  // namespace detail
}  // namespace animat::scenes
