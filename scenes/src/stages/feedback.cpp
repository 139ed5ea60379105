// Stage (c), the edge-cell feedback (paper section 3.3): the weights of the edge cells'
// connections to every neuron type of the segment, evolved at the speed barrier, a band of
// counter-flow 20 % faster than the controller without feedback swims. docs/evolution.md
// section 2.3.
#include <numbers>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/fitness.hpp"
#include "common.hpp"

namespace animat::scenes::evolution {
namespace {

constexpr double kMaxEdgeWeight = 3.0;  // |edge-cell weight| [I]

// The stage evolves the edge cells' connections to every neuron type of the segment, ipsi- and
// contralateral (8 weights; paper section 3.3: excitatory and inhibitory edge-cell connections,
// their targets left to evolution). The scene's connections give the extents (its first one's)
// and the starting weights of the targets it lists; the others start at 0.
void all_edge_cell_connections(neural::CpgParams& cpg) {
  const auto& old = cpg.edge_cell_connections;
  const int rostral = old.empty() ? 5 : old.front().rostral_extent;
  const int caudal = old.empty() ? 5 : old.front().caudal_extent;
  std::vector<neural::EdgeCellConnection> all;
  for (UnitType to : kTargets)
    for (bool contra : {false, true}) {
      neural::EdgeCellConnection c{to, contra, 0.0, rostral, caudal};
      for (const auto& o : old)
        if (o.to == to && o.contralateral == contra) c.weight = o.weight;
      all.push_back(c);
    }
  cpg.edge_cell_connections = std::move(all);
}

std::vector<GeneSpec> feedback_genes(const Scene& base) {
  std::vector<GeneSpec> g;
  for (size_t i = 0; i < base.cpg.edge_cell_connections.size(); ++i) {
    const auto& e = base.cpg.edge_cell_connections[i];
    g.push_back(gene("ec>" + unit_name(e.to) + (e.contralateral ? ".contra" : ".ipsi"),
                     "neural.edge_cells.connections[" + std::to_string(i) + "].weight", -kMaxEdgeWeight, kMaxEdgeWeight,
                     "1"));
  }
  return g;
}

// The open water: the barrier switched off, 10 s, speed over the last 5 s (the still-water speed
// is steady after about 5 s, docs/reproduction.md §3).
Scene open_water(Scene s) {
  s.medium.water.counter_flow.enabled = false;
  s.simulation.duration_s = 10.0;
  s.analysis.settle_s = 5.0;
  return s;
}

// The barrier's flow: flow_factor times a speed between the input controller's without feedback
// (share 0, the paper's) and the genome's own with feedback (share 1).
struct FlowRule {
  double factor = fitness::kFlowFactor;
  double feedback_share = 0.0;
};

ga::EvaluationResult evaluate_feedback(const Scene& s0, double v_no_feedback, const FlowRule& flow_rule) {
  Metrics m;
  m.reserve(24);  // also keeps GCC 12 from a false -Warray-bounds on the first emplace_back
  Run open = run_scene(open_water(s0));
  if (open.summary.diverged) return diverged(open, m, "open water");
  const double v_fb = open.summary.speed_m_s.value_or(0.0);
  m.emplace_back("v_open_feedback_m_s", v_fb);
  m.emplace_back("v_open_no_feedback_m_s", v_no_feedback);
  if (!open.summary.oscillating || v_fb < fitness::kStoppedSpeedMS) {
    m.emplace_back("stopped_early", 1.0);
    return {0.0, std::move(m), false, ""};
  }
  Scene b = s0;
  b.medium.water.counter_flow.speed_m_s =
      flow_rule.factor * ((1.0 - flow_rule.feedback_share) * v_no_feedback + flow_rule.feedback_share * v_fb);
  Experiment e(b);
  ExperimentResult res = e.run();
  Summary q = summarise(e.scene(), res);
  if (q.diverged) return diverged(Run{q, false, res.simulated_s}, m, "barrier");
  const auto& loc = res.locomotion;
  const auto& flow = b.medium.water.counter_flow;
  const double x_goal = flow.x_start_m + flow.width_m;
  // Progress of the centre of mass at the end of the run: 0 one band width before the band's
  // near edge, 0.5 at it, 1 at its far edge (crossed). Measured from a fixed place, not from the
  // position at settle_s, which a fast swimmer has already passed the band by.
  double progress = 0.0;
  if (loc) progress = (loc->com_end_x_m - (flow.x_start_m - flow.width_m)) / (2.0 * flow.width_m);
  // A run that ended before settling has no heading: it counts as turned around.
  const double heading = q.heading_change_rad.value_or(std::numbers::pi);
  const auto sc = fitness::score_feedback(progress, heading, v_fb, v_no_feedback);
  m.emplace_back("flow_m_s", flow.speed_m_s);
  m.emplace_back("progress", progress);
  m.emplace_back("crossed", loc && loc->com_end_x_m > x_goal ? 1.0 : 0.0);
  m.emplace_back("com_end_x_m", loc ? loc->com_end_x_m : 0.0);
  m.emplace_back("heading_change_rad", heading);
  m.emplace_back("fit_progress", sc.fit_progress);
  m.emplace_back("fit_heading", sc.fit_heading);
  m.emplace_back("fit_speed", sc.fit_speed);
  m.emplace_back("stopped_early", 0.0);
  return {sc.fitness, std::move(m), false, ""};
}

class FeedbackModel final : public LampreyModel {
 public:
  FeedbackModel(StageSpec spec_in, Scene base_in, std::vector<GeneSpec> genes_in)
      : LampreyModel(std::move(spec_in), std::move(base_in), std::move(genes_in)) {
    flow_rule_.factor = stage_setting(spec(), "flow_factor");
    flow_rule_.feedback_share = stage_setting(spec(), "flow_feedback_share");
  }

  // The barrier's flow is set from the open-water speed of the base controller without feedback.
  void prepare() override {
    Scene s = base();
    s.cpg.edge_cell_connections.clear();
    Run r = run_scene(open_water(s));
    if (r.summary.diverged || !r.summary.oscillating || r.summary.speed_m_s.value_or(0.0) <= 0.0)
      throw SceneError(spec().scene_name +
                       ": the controller without feedback does not swim forward in open "
                       "water, so the barrier's flow cannot be set from its speed");
    v_no_feedback_ = *r.summary.speed_m_s;
  }

  Scene decode(std::span<const double> genome) const override {
    check_size(genome);
    Scene s = base();
    size_t k = 0;
    for (auto& e : s.cpg.edge_cell_connections) e.weight = genes()[k].value(genome[k]), ++k;
    return s;
  }

  // The weight of the scene's edge-cell connection to each target (0 for one it lacks).
  ga::Genome encode(const Scene& scene) const override {
    ga::Genome g(genes().size(), 0.0);
    for (size_t i = 0; i < g.size(); ++i) {
      const auto& b = base().cpg.edge_cell_connections[i];
      double w = 0.0;
      for (const auto& c : scene.cpg.edge_cell_connections)
        if (c.to == b.to && c.contralateral == b.contralateral) w = c.weight;
      g[i] = gene_of(genes()[i], w);
    }
    return g;
  }

 protected:
  ga::EvaluationResult run(const Scene& scene) const override {
    return evaluate_feedback(scene, v_no_feedback_, flow_rule_);
  }

 private:
  double v_no_feedback_ = 0.0;
  FlowRule flow_rule_;
};

class FeedbackStage final : public LampreyStage {
 public:
  FeedbackStage() : LampreyStage("feedback", "speed_barrier_feedback.toml", StageSceneKind::Swimming, 20, 20) {}
  std::vector<StageSetting> settings() const override {
    return {{"flow_factor", fitness::kFlowFactor, 0.5, 10.0, "1", "the barrier's flow over the speed it is set from",
             std::nullopt},
            {"flow_feedback_share", 0.0, 0.0, 1.0, "1",
             "the speed the flow is set from: 0 the input controller's without feedback, 1 the genome's own with "
             "feedback, linear between",
             std::nullopt}};
  }
  std::unique_ptr<StageModel> build(const StageSpec& spec, const Scene* from) const override {
    Scene base = lamprey_base(spec, from, std::nullopt);  // the barrier scene's own 20 s
    check_swimming_body(base, spec);
    if (base.cpg.edge_cell_connections.empty())
      throw SceneError(spec.scene_name +
                       ": neural.edge_cells.connections is empty: stage feedback evolves "
                       "their weights");
    if (!base.medium.water.counter_flow.enabled)
      throw SceneError(spec.scene_name +
                       ": medium.water.counter_flow.enabled = false: stage feedback runs the "
                       "speed barrier");
    all_edge_cell_connections(base.cpg);
    auto genes = feedback_genes(base);
    validate(base);
    return std::make_unique<FeedbackModel>(spec, std::move(base), std::move(genes));
  }
};

}  // namespace

std::unique_ptr<EvolutionStage> make_feedback_stage() { return std::make_unique<FeedbackStage>(); }

}  // namespace animat::scenes::evolution
