// Stage (b) constrained by biology: one rostral and one caudal extent per interneuron type, as in
// Ekeberg's chain, evolved on the swimming chain (paper section 3.2). docs/evolution.md section 2.2.
#include "common.hpp"

namespace animat::scenes::evolution {
namespace {

std::vector<GeneSpec> coupling_bio_genes() {
  std::vector<GeneSpec> g;
  for (UnitType from : kInterneurons)
    for (const char* dir : {"rostral", "caudal"})
      g.push_back(gene(std::string(dir) + "." + unit_name(from),
                       std::string(dir) + "_extent of every connection from " + unit_name(from) + " (rounded)", 0.0,
                       static_cast<double>(kMaxExtent), "segment"));
  return g;
}

class CouplingBioModel final : public CouplingRunsModel {
 public:
  using CouplingRunsModel::CouplingRunsModel;

  Scene decode(std::span<const double> genome) const override {
    check_size(genome);
    Scene s = base();
    auto v = [&](size_t i) { return genes()[i].value(genome[i]); };
    for (size_t fi = 0; fi < kInterneurons.size(); ++fi) {
      const int r = extent_of(v(2 * fi)), c = extent_of(v(2 * fi + 1));
      for (auto& conn : s.cpg.connections)
        if (conn.from == kInterneurons[fi]) {
          conn.rostral_extent = r;
          conn.caudal_extent = c;
        }
    }
    return s;
  }

  // Each type's extents are its first connection's (0 for a type without any).
  ga::Genome encode(const Scene& scene) const override {
    ga::Genome g(genes().size(), 0.0);
    for (size_t fi = 0; fi < kInterneurons.size(); ++fi)
      for (const auto& c : scene.cpg.connections)
        if (c.from == kInterneurons[fi]) {
          g[2 * fi] = gene_of(genes()[2 * fi], c.rostral_extent);
          g[2 * fi + 1] = gene_of(genes()[2 * fi + 1], c.caudal_extent);
          break;
        }
    return g;
  }
};

class CouplingBioStage final : public LampreyStage {
 public:
  CouplingBioStage() : LampreyStage("coupling_bio", "lamprey_swim.toml", StageSceneKind::Swimming, 30, 30) {}
  std::unique_ptr<StageModel> build(const StageSpec& spec, const Scene* from) const override {
    Scene base = lamprey_base(spec, from, coupling_run_lengths());
    check_swimming_body(base, spec);
    validate(base);
    return std::make_unique<CouplingBioModel>(spec, std::move(base), coupling_bio_genes());
  }
};

}  // namespace

std::unique_ptr<EvolutionStage> make_coupling_bio_stage() { return std::make_unique<CouplingBioStage>(); }

}  // namespace animat::scenes::evolution
