// Stage (a) constrained by biology: Ekeberg's connections with their signs, only their weights'
// magnitudes and the drive weights evolved (paper section 3.1). docs/evolution.md section 2.1.
#include <cmath>

#include "common.hpp"

namespace animat::scenes::evolution {
namespace {

std::vector<GeneSpec> oscillator_bio_genes(const Scene& base) {
  std::vector<GeneSpec> g;
  for (size_t i = 0; i < base.cpg.connections.size(); ++i)
    g.push_back(gene("w." + conn_name(base.cpg.connections[i]),
                     "|neural.connections[" + std::to_string(i) + "].weight| (Ekeberg's sign)", 0.0, kMaxWeight,
                     "1"));
  for (UnitType t : kTargets)
    g.push_back(gene("drive." + unit_name(t), "neural.drive_weight." + unit_name(t), 0.0, kMaxDriveWeight, "1"));
  return g;
}

class OscillatorBioModel final : public StageModel {
 public:
  using StageModel::StageModel;

  Scene decode(std::span<const double> genome) const override {
    check_size(genome);
    Scene s = base();
    auto v = [&](size_t i) { return genes()[i].value(genome[i]); };
    size_t k = 0;
    for (auto& c : s.cpg.connections) c.weight = std::copysign(v(k++), c.weight);
    for (size_t t = 0; t < kTargets.size(); ++t) s.cpg.drive_weight[t] = v(k++);
    return s;
  }

  // The scene's connections in the base's order (one with fewer gets 0 for the rest).
  ga::Genome encode(const Scene& scene) const override {
    ga::Genome g(genes().size(), 0.0);
    const size_t n = base().cpg.connections.size();
    for (size_t i = 0; i < n && i < scene.cpg.connections.size(); ++i)
      g[i] = gene_of(genes()[i], std::abs(scene.cpg.connections[i].weight));
    for (size_t t = 0; t < kTargets.size(); ++t) g[n + t] = gene_of(genes()[n + t], scene.cpg.drive_weight[t]);
    return g;
  }

  Scene reference_scene(std::span<const double> genome) const override {
    return oscillator_reference_scene(decode(genome));
  }

  ga::EvaluationResult evaluate(std::span<const double> genome) const override {
    Scene s;
    if (auto failed = unbuildable(*this, genome, s)) return *failed;
    return evaluate_oscillator(s, false);
  }
};

class OscillatorBioStage final : public EvolutionStage {
 public:
  std::string name() const override { return "oscillator_bio"; }
  std::string scene_file() const override { return "ekeberg_segment.toml"; }
  StageSceneKind scene_kind() const override { return StageSceneKind::Segment; }
  ga::GaParameters ga_defaults() const override {
    ga::GaParameters p;
    p.population = 100;
    p.children = 100;
    p.generations = 100;
    return p;
  }
  std::unique_ptr<StageModel> build(const StageSpec& spec, const Scene* from) const override {
    Scene base = lamprey_base(spec, from, oscillator_run_lengths());
    check_one_segment(base, spec);
    auto genes = oscillator_bio_genes(base);
    validate(base);
    return std::make_unique<OscillatorBioModel>(spec, std::move(base), std::move(genes));
  }
};

}  // namespace

std::unique_ptr<EvolutionStage> make_oscillator_bio_stage() { return std::make_unique<OscillatorBioStage>(); }

}  // namespace animat::scenes::evolution
