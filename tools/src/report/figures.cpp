// The report's figures. Plots and strips are animat_render's (the same code as `animat plot`,
// evolve's fitness.png and best_strip.png); this file chooses what to draw and runs the few
// simulations the strips and gait diagrams are drawn from.
#include "figures.hpp"

#include <cstdio>
#include <optional>

#include "../swim_strip.hpp"
#include "animat/ga/parallel.hpp"
#include "animat/ga/number_text.hpp"
#include "animat/scenes/io/shipped_scenes.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/walking_problem.hpp"
#include "animat/tools/plot.hpp"
#include "animat/tools/render.hpp"

namespace animat::report {
namespace fs = std::filesystem;
using namespace scenes::report;

namespace {

std::string level_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string seed_text(std::uint64_t seed) { return "seed " + std::to_string(seed); }

// What a strip or gait diagram is drawn from: a scene, run into a temporary trace.
struct Run {
  std::string name;  // the trace's stem
  scenes::Scene scene;
  std::optional<tools::TemporaryTrace> trace;
  std::string problem;
};

void draw(std::vector<Figure>& out, std::vector<std::string>& problems, const std::string& file,
          const std::string& caption, const std::function<void()>& f) {
  try {
    f();
    out.push_back({file, caption});
  } catch (const std::exception& e) {
    problems.push_back(file + ": " + e.what());
  }
}

}  // namespace

std::vector<Figure> draw_figures(const CampaignResults& results, const Measurements& m, std::size_t threads,
                                 std::vector<std::string>& problems) {
  std::vector<Figure> out;
  const fs::path& dir = results.dir;

  // Fitness against generation, every run of every node.
  for (const NodeResults& n : results.nodes) {
    std::vector<std::pair<std::string, fs::path>> logs;
    for (const auto& r : n.runs)
      if (fs::is_regular_file(r.dir / "log.jsonl")) logs.emplace_back(seed_text(r.seed), r.dir / "log.jsonl");
    if (logs.empty()) continue;
    const std::string file = "fig_fitness_" + n.name + ".png";
    tools::PlotOptions o;
    o.title = "Best fitness against generation: " + n.name + " (" + std::to_string(logs.size()) + " runs)";
    draw(out, problems, file, "Best fitness against generation, stage " + n.name + ", every run (log.jsonl)",
         [&] { tools::plot_fitness_runs(logs, dir / file, o); });
  }

  // Speed against drive: the evolved couplings beside Ekeberg's chain.
  if (!m.speed_vs_drive.empty()) {
    std::string csv = "drive,speed_m_s,series\n";
    for (const SpeedCurve& c : m.speed_vs_drive)
      for (std::size_t k = 0; k < c.drive.size(); ++k)
        if (c.speed_m_s[k])
          csv += ga::exact_text(c.drive[k]) + "," + ga::exact_text(*c.speed_m_s[k]) + "," + c.label + "\n";
    const std::string file = "fig_speed_vs_drive.png";
    draw(out, problems, file,
         "Speed against drive.global at the stage (b) scene's extra drive: Ekeberg's chain and every evolved coupling "
         "(data: speed_vs_drive.csv)",
         [&] {
           scenes::write_file_atomically(dir / "speed_vs_drive.csv", csv);
           tools::PlotOptions o;
           o.title = "Speed against drive: Ekeberg's chain and the evolved couplings";
           tools::plot_speed_vs_drive(dir / "speed_vs_drive.csv", dir / file, o);
         });
  }

  // The simulations behind the strips and gait diagrams, run together.
  std::vector<Run> runs;
  const NodeResults* swim_node = &results.node("coupling");
  if (!swim_node->fittest()) swim_node = &results.node("coupling_bio");
  const RunResult* swimmer = swim_node->fittest();
  std::string swimmer_name;
  if (swimmer) {
    swimmer_name = swim_node->name + " " + seed_text(swimmer->seed);
    try {
      runs.push_back({"fig_swimmer", scenes::scene_for_genome(*swimmer->best), std::nullopt, ""});
    } catch (const std::exception& e) {
      problems.push_back("fig_swimmer.png: " + std::string(e.what()));
    }
  }
  const scenes::Table1Row* walker = nullptr;
  for (const auto& r : results.walking)
    if (!walker || r.fitness > walker->fitness) walker = &r;
  for (const auto& r : results.walking) {
    try {
      const scenes::WalkingProblem p(r.spec);
      runs.push_back(
          {"fig_gait_run" + std::to_string(r.run), p.scene_for(r.genome, r.fastest_drive), std::nullopt, ""});
      if (&r == walker) {
        scenes::Scene swim = scenes::load_scene(scenes::shipped_scene_file("salamander_swim.toml"));
        scenes::apply_genome(
            swim, scenes::GenomeFile::read(dir / "walking" / ("run_" + std::to_string(r.seed)) / "best.json"));
        runs.push_back({"fig_walker_swim", swim, std::nullopt, ""});
      }
    } catch (const std::exception& e) {
      problems.push_back("walking run " + std::to_string(r.run) + ": " + e.what());
    }
  }
  ga::parallel_for(runs.size(), std::max<std::size_t>(1, threads), [&](std::size_t i) {
    try {
      runs[i].trace = tools::run_to_temporary_trace(runs[i].scene, dir / (runs[i].name + ".png"));
    } catch (const std::exception& e) {
      runs[i].problem = e.what();
    }
  });
  auto find = [&](const std::string& name) -> const Run* {
    for (const Run& r : runs)
      if (r.name == name) {
        if (!r.problem.empty()) problems.push_back(name + ".png: " + r.problem);
        return r.trace ? &r : nullptr;
      }
    return nullptr;
  };
  auto strip_options = [](const scenes::Scene& s) {
    tools::RenderOptions o;
    o.start_s = s.analysis.settle_s;
    return o;
  };
  if (const Run* r = find("fig_swimmer"))
    draw(out, problems, "fig_swimmer.png",
         "The best evolved swimmer (highest stage (b) fitness: " + swimmer_name +
             ") at its reference drive: the counterpart of the paper's Figure 2",
         [&] { tools::render_strip(r->trace->path(), dir / "fig_swimmer.png", strip_options(r->scene)); });
  if (walker) {
    const Run* walk = find("fig_gait_run" + std::to_string(walker->run));
    const Run* swim = find("fig_walker_swim");
    if (walk && swim)
      draw(out, problems, "fig_walker.png",
           "The best walker (Table 1 run " + std::to_string(walker->run) +
               ") walking at its fastest level, above the same controller swimming with its limbs held "
               "(scenes/salamander_swim.toml): the counterpart of the paper's Figure 4",
           [&] {
             tools::RenderOptions o = strip_options(walk->scene);
             tools::render_figure({walk->trace->path(), swim->trace->path()}, dir / "fig_walker.png", o);
           });
  }
  for (const auto& r : results.walking) {
    const std::string name = "fig_gait_run" + std::to_string(r.run);
    if (const Run* g = find(name))
      draw(out, problems, name + ".png",
           "Gait diagram of Table 1 run " + std::to_string(r.run) + " (" + r.origin + ", " + seed_text(r.seed) +
               ") at drive.walking " + level_text(r.fastest_drive) + ": stance phases of each limb",
           [&] { tools::plot_trace(g->trace->path(), tools::TracePlot::gait, dir / (name + ".png")); });
  }
  return out;
}

}  // namespace animat::report
