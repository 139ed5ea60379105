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
                     "|neural.connections[" + std::to_string(i) + "].weight| (Ekeberg's sign)", 0.0, kMaxWeight, "1"));
  add_drive_genes(g);
  return g;
}

class OscillatorBioModel final : public OscillatorRunsModel {
 public:
  OscillatorBioModel(StageSpec spec, Scene base, std::vector<GeneSpec> genes)
      : OscillatorRunsModel(std::move(spec), std::move(base), std::move(genes), false) {}

  Scene decode(std::span<const double> genome) const override {
    check_size(genome);
    Scene s = base();
    auto v = [&](size_t i) { return genes()[i].value(genome[i]); };
    size_t k = 0;
    for (auto& c : s.cpg.connections) c.weight = std::copysign(v(k++), c.weight);
    decode_drive(*this, genome, k, s);
    return s;
  }

  // The scene's connections in the base's order (one with fewer gets 0 for the rest).
  ga::Genome encode(const Scene& scene) const override {
    ga::Genome g(genes().size(), 0.0);
    const size_t n = base().cpg.connections.size();
    for (size_t i = 0; i < n && i < scene.cpg.connections.size(); ++i)
      g[i] = gene_of(genes()[i], std::abs(scene.cpg.connections[i].weight));
    encode_drive(*this, scene, n, g);
    return g;
  }
};

class OscillatorBioStage final : public LampreyStage {
 public:
  OscillatorBioStage() : LampreyStage("oscillator_bio", "ekeberg_segment.toml", StageSceneKind::Segment, 100, 100) {}
  std::vector<StageSetting> settings() const override { return oscillator_settings(false); }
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
