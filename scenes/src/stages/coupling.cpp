// Stage (b), the intersegmental coupling (paper section 3.2): the rostral and caudal extent of
// every connection of the input segment, evolved on the 100-segment swimming chain over a grid of
// global and extra rostral drive. docs/evolution.md section 2.2.
#include <algorithm>
#include <cmath>

#include "animat/scenes/fitness.hpp"
#include "common.hpp"

namespace animat::scenes::evolution {
namespace {

std::vector<GeneSpec> coupling_genes(const Scene& base) {
  std::vector<GeneSpec> g;
  for (size_t i = 0; i < base.cpg.connections.size(); ++i)
    for (const std::string dir : {"rostral", "caudal"}) {
      std::string name = dir;
      name += '.';
      name += conn_name(base.cpg.connections[i]);
      g.push_back(gene(std::move(name), "neural.connections[" + std::to_string(i) + "]." + dir + "_extent (rounded)",
                       0.0, static_cast<double>(kMaxExtent), "segment"));
    }
  return g;
}

// Head-to-tail lags measured over segments first_lag_segment..last_lag_segment (the analysis'
// own window, which leaves out the chain's ends where the lag falls, paper section 2).
double wave_fraction(const Scene& s, const Summary& q) {
  const auto& lag = q.lag_by_segment;
  const int first = std::max(0, s.analysis.first_lag_segment);
  const int last = std::min(static_cast<int>(lag.size()) - 1, s.analysis.last_lag_segment);
  if (last < first) return 0.0;
  int good = 0;
  for (int i = first; i <= last; ++i)
    good += (std::isfinite(lag[static_cast<size_t>(i)]) && lag[static_cast<size_t>(i)] > 0.0) ? 1 : 0;
  return static_cast<double>(good) / static_cast<double>(last - first + 1);
}

class CouplingModel final : public CouplingRunsModel {
 public:
  using CouplingRunsModel::CouplingRunsModel;

  Scene decode(std::span<const double> genome) const override {
    check_size(genome);
    Scene s = base();
    auto v = [&](size_t i) { return genes()[i].value(genome[i]); };
    size_t k = 0;
    for (auto& c : s.cpg.connections) {
      c.rostral_extent = extent_of(v(k++));
      c.caudal_extent = extent_of(v(k++));
    }
    return s;
  }

  // The extents of the scene's connection matching each of the base's (0 for one it lacks).
  ga::Genome encode(const Scene& scene) const override {
    ga::Genome g(genes().size(), 0.0);
    size_t k = 0;
    for (const auto& b : base().cpg.connections) {
      for (const auto& c : scene.cpg.connections)
        if (c.from == b.from && c.to == b.to && c.contralateral == b.contralateral) {
          g[k] = gene_of(genes()[k], c.rostral_extent);
          g[k + 1] = gene_of(genes()[k + 1], c.caudal_extent);
          break;
        }
      k += 2;
    }
    return g;
  }
};

class CouplingStage final : public LampreyStage {
 public:
  CouplingStage() : LampreyStage("coupling", "lamprey_swim.toml", StageSceneKind::Swimming, 30, 30) {}
  std::unique_ptr<StageModel> build(const StageSpec& spec, const Scene* from) const override {
    Scene base = lamprey_base(spec, from, coupling_run_lengths());
    check_swimming_body(base, spec);
    auto genes = coupling_genes(base);
    validate(base);
    return std::make_unique<CouplingModel>(spec, std::move(base), std::move(genes));
  }
};

}  // namespace

RunLengths coupling_run_lengths() { return {7.0, 2.5, 1.0}; }

Scene CouplingRunsModel::reference_scene(std::span<const double> genome) const {
  Scene s = decode(genome);
  s.drive.global = fitness::kCouplingGrid[0].global;
  s.drive.extra = fitness::kCouplingGrid[0].extra;
  return s;
}

void check_swimming_body(const Scene& base, const StageSpec& spec) {
  if (!base.closed_loop())
    throw SceneError(spec.scene_name + ": body.kind = none: stage " + spec.stage +
                     " needs a swimming body (body.kind = \"lamprey\")");
}

// The three grid points, stopped at the first without a swimming wave.
ga::EvaluationResult CouplingRunsModel::run(const Scene& s0) const {
  Metrics m;
  m.reserve(32);  // also keeps GCC 12 from a false -Warray-bounds on the first emplace_back
  std::array<fitness::CouplingPoint, fitness::kCouplingGrid.size()> p{};
  size_t runs = 0, early = 0;
  for (size_t k = 0; k < p.size(); ++k) {
    Scene s = s0;
    s.drive.global = fitness::kCouplingGrid[k].global;
    s.drive.extra = fitness::kCouplingGrid[k].extra;
    Run r = run_scene(s);
    ++runs;
    early += r.stopped_early ? 1 : 0;
    if (r.summary.diverged)
      return diverged(r, m, "drive " + drive_label(s.drive.global) + " + " + drive_label(s.drive.extra));
    const Summary& q = r.summary;
    p[k] = {q.oscillating, q.frequency_hz, q.phase_lag_per_segment, q.oscillating ? wave_fraction(s, q) : 0.0,
            q.speed_m_s.value_or(0.0)};
    // No wave or no swimming at one grid point: the fitness is 0 whatever the others do.
    if (!q.oscillating || p[k].speed_m_s < fitness::kStoppedSpeedMS) break;
  }
  const auto sc = fitness::score_coupling(p);
  m.emplace_back("fit_wave", sc.fit_wave);
  m.emplace_back("fit_speed", sc.fit_speed);
  m.emplace_back("fit_adjust", sc.fit_adjust);
  m.emplace_back("fit_freq", sc.fit_freq);
  m.emplace_back("fit_lag", sc.fit_lag);
  for (size_t k = 0; k < p.size(); ++k) {
    std::string pre = "g";  // built in steps: GCC 12 warns of a false overlap (-Wrestrict) on "g" + ...
    pre += std::to_string(k);
    pre += '.';
    m.emplace_back(pre + "f_hz", p[k].frequency_hz);
    m.emplace_back(pre + "lag", p[k].phase_lag_per_segment);
    m.emplace_back(pre + "wave", p[k].wave_fraction);
    m.emplace_back(pre + "speed_m_s", p[k].speed_m_s);
  }
  m.emplace_back("v_max_m_s", sc.v_max_m_s);
  m.emplace_back("runs", static_cast<double>(runs));
  m.emplace_back("stopped_early", static_cast<double>(early));
  return {sc.fitness, std::move(m), false, ""};
}

std::unique_ptr<EvolutionStage> make_coupling_stage() { return std::make_unique<CouplingStage>(); }

}  // namespace animat::scenes::evolution
