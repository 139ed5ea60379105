// The report's re-simulations: Ekeberg's controller through each stage's own evaluation (the
// baselines the paper compares its winners with), and a few short runs of the evolved
// controllers (speed against drive, turning, the salamander swimming with its limbs held). All
// are independent; they run on ga::parallel_for and each writes only its own slot.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <functional>
#include <mutex>

#include "animat/ga/parallel.hpp"
#include "animat/scenes/evolution_stage.hpp"
#include "animat/scenes/experiment.hpp"
#include "animat/scenes/io/shipped_scenes.hpp"
#include "animat/scenes/report.hpp"
#include "animat/scenes/summary.hpp"

namespace animat::scenes::report {
namespace fs = std::filesystem;

namespace {

Summary run_summary(const Scene& scene) {
  Experiment e(scene);
  const ExperimentResult r = e.run();
  return summarise(e.scene(), r);
}

std::optional<double> speed_of(const Summary& s) {
  if (s.diverged || !s.speed_m_s || !std::isfinite(*s.speed_m_s)) return std::nullopt;
  return s.speed_m_s;
}

// The spec of a node's first finished run with the input controller replaced by Ekeberg's (its
// overrides and backend kept: the same protocol as the winners), or the stage's own spec.
StageSpec ekeberg_spec(const NodeResults& node, const std::string& stage) {
  for (const auto& r : node.runs)
    if (r.best) {
      StageSpec s = r.best->spec;
      s.from_genome_json.clear();
      return s;
    }
  return stage_spec(stage);
}

Measurements::Metrics evaluate(const StageSpec& spec, const ga::Genome& genome) {
  const auto problem = make_stage_problem(spec);
  const ga::EvaluationResult r = problem->evaluate(genome);
  if (r.failed) throw SceneError(spec.stage + ": " + r.failure_reason);
  return r.metrics;
}

}  // namespace

const std::vector<double>& speed_drive_levels() {
  static const std::vector<double> levels{0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8};
  return levels;
}

Measurements measure_campaign(const CampaignResults& results, std::size_t threads) {
  Measurements m;
  std::vector<std::function<void()>> tasks;
  std::mutex problems_mutex;
  // A task that fails leaves its slot empty and says why.
  auto add = [&](std::string what, std::function<void()> f) {
    tasks.push_back([&problems_mutex, &m, what = std::move(what), f = std::move(f)] {
      try {
        f();
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(problems_mutex);
        m.problems.push_back(what + ": " + e.what());
      }
    });
  };

  // Ekeberg's segment and chain, scored by stages (a) and (b) as their winners were.
  const StageSpec seg = ekeberg_spec(results.node("oscillator"), "oscillator");
  add("Ekeberg's segment on stage oscillator", [&m, seg] { m.ekeberg_segment = evaluate(seg, ekeberg_genome(seg)); });
  const StageSpec chain = ekeberg_spec(results.node("coupling"), "coupling");
  add("Ekeberg's chain on stage coupling", [&m, chain] { m.ekeberg_chain = evaluate(chain, ekeberg_genome(chain)); });

  // Stage (c)'s input controller at the barrier with every edge-cell weight at 0 (gene 0.5 of
  // the symmetric range): the barrier run without feedback.
  const NodeResults& feedback = results.node("feedback");
  for (const auto& r : feedback.runs)
    if (r.best) {
      const StageSpec spec = r.best->spec;
      add("feedback input without feedback",
          [&m, spec] { m.no_feedback = evaluate(spec, ga::Genome(stage_genes(spec).size(), 0.5)); });
      break;
    }

  // Speed against drive.global at the reference scene's extra drive: Ekeberg's chain, then
  // every winner of the two coupling stages.
  std::vector<std::pair<std::string, Scene>> swimmers;
  {
    const auto model = build_stage_model(chain);
    swimmers.emplace_back("Ekeberg", model->reference_scene(ekeberg_genome(chain)));
  }
  for (const char* node : {"coupling", "coupling_bio"})
    for (const auto& r : results.node(node).runs)
      if (r.best)
        swimmers.emplace_back(std::string(node) + " seed " + std::to_string(r.seed), scene_for_genome(*r.best));
  const auto& levels = speed_drive_levels();
  m.speed_vs_drive.resize(swimmers.size());
  for (std::size_t i = 0; i < swimmers.size(); ++i) {
    m.speed_vs_drive[i].label = swimmers[i].first;
    m.speed_vs_drive[i].drive = levels;
    m.speed_vs_drive[i].speed_m_s.assign(levels.size(), std::nullopt);
    for (std::size_t k = 0; k < levels.size(); ++k) {
      Scene s = swimmers[i].second;
      s.drive.global = levels[k];
      add("speed of " + swimmers[i].first + " at drive " + std::to_string(levels[k]),
          [&m, i, k, s] { m.speed_vs_drive[i].speed_m_s[k] = speed_of(run_summary(s)); });
    }
  }

  // Turning: each coupling winner at asymmetry −a, 0, +a.
  const NodeResults& coupling = results.node("coupling");
  m.turning.assign(coupling.runs.size(), std::nullopt);
  auto headings = std::make_shared<std::vector<std::array<std::optional<double>, 3>>>(coupling.runs.size());
  for (std::size_t i = 0; i < coupling.runs.size(); ++i) {
    if (!coupling.runs[i].best) continue;
    const Scene base = scene_for_genome(*coupling.runs[i].best);
    for (int k = 0; k < 3; ++k) {
      Scene s = base;
      s.drive.asymmetry = (k - 1) * kTurningAsymmetry;
      add("turning of coupling seed " + std::to_string(coupling.runs[i].seed), [headings, i, k, s] {
        const Summary q = run_summary(s);
        if (!q.diverged) (*headings)[i][static_cast<std::size_t>(k)] = q.heading_change_rad;
      });
    }
  }

  // The walkers in water: salamander_swim.toml with the run's controller (walking CPG held
  // silent, limbs held), and the lamprey on the swimming controller the run rests on.
  m.held_swims.resize(results.walking.size());
  const NodeResults& walking = results.node("walking");
  for (std::size_t i = 0; i < results.walking.size(); ++i) {
    const Table1Row& row = results.walking[i];
    const fs::path best = results.dir / "walking" / ("run_" + std::to_string(row.seed)) / "best.json";
    const std::string* input = walking.node ? walking.node->input(row.seed) : nullptr;
    const fs::path dir = results.dir;
    add("walking seed " + std::to_string(row.seed) + " swimming with its limbs held", [&m, i, best] {
      Scene s = load_scene(shipped_scene_file("salamander_swim.toml"));
      apply_genome(s, GenomeFile::read(best));
      m.held_swims[i].salamander_m_s = speed_of(run_summary(s));
    });
    const bool ekeberg = row.origin == "Ekeberg" || !input || *input == "ekeberg";
    const std::string swimmer = ekeberg ? std::string() : *input;
    add("the lamprey on walking seed " + std::to_string(row.seed) + "'s swimmer", [&m, i, dir, swimmer] {
      Scene s = load_scene(shipped_scene_file("lamprey_swim.toml"));
      if (!swimmer.empty()) apply_genome(s, GenomeFile::read(dir / swimmer));
      m.held_swims[i].lamprey_m_s = speed_of(run_summary(s));
    });
  }

  ga::parallel_for(tasks.size(), std::max<std::size_t>(1, threads), [&](std::size_t k) { tasks[k](); });
  std::sort(m.problems.begin(), m.problems.end());  // the same text whatever the thread order

  for (std::size_t i = 0; i < headings->size(); ++i) {
    const auto& h = (*headings)[i];
    if (h[0] && h[1] && h[2]) m.turning[i] = std::make_pair(*h[2] - *h[1], *h[0] - *h[1]);
  }
  return m;
}

}  // namespace animat::scenes::report
