// Cross-key validation of a resolved scene: what one key's range cannot say (the sample interval
// against dt, extents against the chain length, the closed loop's arrays against its body).
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "animat/engine/parameter_error.hpp"
#include "animat/neural/network.hpp"
#include "animat/neural/neuron.hpp"
#include "animat/neural/parameter_error.hpp"
#include "animat/scenes/schema.hpp"
#include "schema_table.hpp"

namespace animat::scenes {
namespace {

using detail::fmt;
using detail::type_name;
using neural::UnitType;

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

[[noreturn]] void fail_cross(const Scene& s, const std::string& key, const std::string& value,
                             const std::string& what) {
  std::string where, note;
  origin_or_default(s, key, where, note);
  throw SceneError(where + ": " + key + " = " + value + note + ": " + what, key, where);
}

// The message of a parameter struct's own check, under the scene key of the field it names.
template <class Error>
[[noreturn]] void fail_field(const Scene& s, const Error& e) {
  const std::string key = key_for_field(e.owner, e.field).value_or(e.owner + "." + e.field);
  std::string where, note;
  origin_or_default(s, key, where, note);
  throw SceneError(where + ": " + key + " " + e.problem, key, where);
}

// The engine validates what the schema's ranges cannot (array lengths against link_count, limb
// joints against the trunk).
void validate_closed_loop(const Scene& s) {
  try {
    const engine::Body body = engine::build_body(s.body);
    engine::validate(s.medium);
    (void)scenes::joint_segments(s.wiring, body.trunk_joint_count, s.cpg.segments);
  } catch (const engine::ParameterError& e) {
    fail_field(s, e);
  } catch (const std::invalid_argument& e) {
    // wiring is scenes' own: its messages start with the scene key.
    const std::string msg = e.what();
    std::string where, note;
    const std::string key = msg.substr(0, msg.find_first_of(" :=["));
    origin_or_default(s, key, where, note);
    throw SceneError(where + ": " + msg, key, where);
  }
  if (s.wiring.edge_cells_at_joints && !s.cpg.edge_cell_segments.empty())
    fail_cross(s, "neural.edge_cells.segments", "[...]",
               "must be [] when wiring.edge_cells_at_joints = true (the sites are the joints' segments)");
}

// The walking keys mean something with the salamander controller only; its connections obey the
// architecture of the paper's section 4.2 (neural::check_walking_connections).
void validate_walking(const Scene& s) {
  const auto& d = s.salamander_drive;
  if (s.controller == ControllerKind::Lamprey) {
    for (auto [v, key] :
         {std::pair{d.walking, "drive.walking"}, std::pair{d.walking_asymmetry, "drive.walking_asymmetry"},
          std::pair{d.limb_flexor, "drive.limb_flexor"}, std::pair{d.switch_time_s, "drive.switch_time_s"}}) {
      if (v != 0.0)
        fail_cross(s, key, fmt(v), "needs controller.kind = \"salamander\" (0 with the lamprey controller)");
    }
    if (d.walking_silent)
      fail_cross(s, "drive.walking_silent", "true",
                 "needs controller.kind = \"salamander\" (false with the lamprey controller)");
    return;
  }
  if (s.body_kind != BodyKind::Salamander)
    fail_cross(s, "controller.kind", "\"salamander\"",
               "needs body.kind = \"salamander\" (the walking CPG drives four limbs)");
  if (d.switch_time_s >= s.simulation.duration_s)
    fail_cross(s, "drive.switch_time_s", fmt(d.switch_time_s),
               "must be less than simulation.duration_s = " + fmt(s.simulation.duration_s) + " (0: no switch)");
  const int trunk_joints = s.body.trunk.link_count - 1;
  if (s.walking.anterior_joints >= trunk_joints)
    fail_cross(s, "walking.anterior_joints", std::to_string(s.walking.anterior_joints),
               "must be in [1, " + std::to_string(trunk_joints - 1) + "] (both regions need a trunk joint)");
  try {
    neural::check_walking_connections(s.walking.connections, neural::WalkingParams::from_swimming(s.cpg).segment);
  } catch (const neural::ParameterError& e) {
    fail_field(s, e);
  }
}

}  // namespace

void validate(const Scene& s) {
  const auto& sim = s.simulation;
  const int n = s.cpg.segments;
  if (sim.dt_s > sim.duration_s)
    fail_cross(s, "simulation.dt_s", fmt(sim.dt_s), "must not exceed simulation.duration_s = " + fmt(sim.duration_s));
  // The step count is an integer only if it fits one: a tiny dt would otherwise wrap it (to 0 steps
  // and a silent empty run). Runs that fit but are long are bounded by the command (--max-steps).
  if (!(sim.duration_s / sim.dt_s <= kMaxRepresentableSteps))
    fail_cross(s, "simulation.dt_s", fmt(sim.dt_s),
               "gives simulation.duration_s / simulation.dt_s = " + fmt(sim.duration_s / sim.dt_s) +
                   " steps, more than any run can take (" + fmt(kMaxRepresentableSteps) + ")");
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
                   "must be less than every unit time constant (neural.units." + type_name(t) + "." + field + " = " +
                       fmt(tau) + ")");
    }
  }
  // A run shorter than analysis.settle_s is analysed over what there is (fit_analysis_window);
  // with fewer than two trace samples there is nothing to measure at all.
  if (sim.duration_s < 2.0 * sim.sample_interval_s)
    fail_cross(s, "simulation.duration_s", fmt(sim.duration_s),
               "must be at least two samples long (2 × simulation.sample_interval_s = " +
                   fmt(2.0 * sim.sample_interval_s) + "): nothing could be measured");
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
  // Each connection is one band onto its target on either side; the network takes a bounded
  // number of one sign per target (neural/network.hpp). The first connection past the bound is
  // refused here, by its key.
  {
    std::map<std::pair<UnitType, bool>, int> bands;
    auto count = [&](const std::string& key, UnitType to, double weight) {
      const int nth = ++bands[{to, weight < 0.0}];
      if (nth > neural::kMaxBandsPerTarget)
        fail_cross(
            s, key, std::string(neural::name(to)),
            "is connection " + std::to_string(nth) + (weight < 0.0 ? " of negative" : " of non-negative") +
                " weight onto " + std::string(neural::name(to)) + "; at most " +
                std::to_string(neural::kMaxBandsPerTarget) +
                " of one sign may reach one cell type (neural.connections and neural.edge_cells.connections together)");
    };
    for (size_t i = 0; i < s.cpg.connections.size(); ++i)
      count("neural.connections[" + std::to_string(i) + "].to", s.cpg.connections[i].to, s.cpg.connections[i].weight);
    if (!s.cpg.edge_cell_segments.empty())
      for (size_t i = 0; i < s.cpg.edge_cell_connections.size(); ++i)
        count("neural.edge_cells.connections[" + std::to_string(i) + "].to", s.cpg.edge_cell_connections[i].to,
              s.cpg.edge_cell_connections[i].weight);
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
  try {
    neural::validate(s.cpg);
    neural::validate(s.analysis);
  } catch (const neural::ParameterError& e) {
    fail_field(s, e);
  }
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

std::optional<std::string> fit_analysis_window(Scene& s) {
  const double duration = s.simulation.duration_s;
  if (s.analysis.settle_s < duration) return std::nullopt;
  const double was = s.analysis.settle_s;
  s.analysis.settle_s = duration / 2.0;
  return "analysis.settle_s = " + fmt(was) + " is not less than simulation.duration_s = " + fmt(duration) +
         ": analysing the second half of the run (analysis.settle_s = " + fmt(s.analysis.settle_s) + ")";
}

void check_step_budget(const Scene& s, double max_steps, const std::string& flag) {
  const double steps = std::ceil(s.simulation.duration_s / s.simulation.dt_s);
  if (steps > max_steps)
    fail_cross(s, "simulation.duration_s", fmt(s.simulation.duration_s),
               "at simulation.dt_s = " + fmt(s.simulation.dt_s) + " takes " + fmt(steps) + " steps, more than the " +
                   fmt(max_steps) + " allowed per run (" + flag + " N raises the bound)");
}

std::vector<int> joint_segments(const WiringParams& params, int trunk_joints, int segments) {
  if (params.segment_stride < 1) {
    throw std::invalid_argument("wiring.segment_stride = " + std::to_string(params.segment_stride) + ": must be ≥ 1");
  }
  const int last = params.first_segment + (trunk_joints - 1) * params.segment_stride;
  if (params.first_segment < 0 || last >= segments) {
    throw std::invalid_argument("wiring.first_segment = " + std::to_string(params.first_segment) +
                                ", wiring.segment_stride = " + std::to_string(params.segment_stride) + ": the " +
                                std::to_string(trunk_joints) + " trunk joints need segments " +
                                std::to_string(params.first_segment) + ".." + std::to_string(last) + " of a chain of " +
                                std::to_string(segments) + " (0.." + std::to_string(segments - 1) + ")");
  }
  std::vector<int> out(trunk_joints);
  for (int j = 0; j < trunk_joints; ++j) out[j] = params.first_segment + j * params.segment_stride;
  return out;
}

}  // namespace animat::scenes
