// animat sweep: one scene over a grid of one or two keys, points in parallel, DIR/sweep.csv (and
// optionally DIR/speed.csv for `animat plot --speed-vs-drive`). The work is in scenes/sweep.hpp;
// this file parses the command line and reports.
#include <cstdio>
#include <iostream>
#include <memory>

#include "animat/scenes/interrupt.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/sweep.hpp"
#include "animat/scenes/text.hpp"
#include "command.hpp"
#include "progress.hpp"
#include "scene_options.hpp"

namespace animat::tools {
namespace {

struct Options {
  SceneOptions scene;
  std::vector<std::string> vary;
  std::string out;
  int threads = 1;
  bool speed_table = false;
  double max_points = scenes::kDefaultMaxSweepPoints;
};

void print_table(const std::vector<scenes::SweepAxis>& axes, const std::vector<scenes::SweepPoint>& points) {
  for (const auto& a : axes) std::printf("%-16s", a.key.c_str());
  std::printf("%8s %9s %8s %9s %10s %9s\n", "f_Hz", "lag_%", "wave_BL", "speed", "heading", "");
  for (const auto& p : points) {
    for (const auto& v : p.values) std::printf("%-16s", v.c_str());
    if (p.oscillating)
      std::printf("%8.3f %9.3f ", p.frequency_hz, 100.0 * p.phase_lag_per_segment);
    else
      std::printf("%8s %9s ", "-", "-");
    std::printf("%8s %9s %10s %9s\n", scenes::text::table_cell(p.wavelength_body_lengths, "%.3f").c_str(),
                scenes::text::table_cell(p.speed_m_s, "%.4f").c_str(),
                scenes::text::table_cell(p.heading_change_rad, "%.3f").c_str(),
                p.diverged ? "DIVERGED" : (p.oscillating ? "" : "no osc."));
  }
}

int run(const Options& o) {
  if (o.vary.empty() || o.vary.size() > 2)
    throw UserError("--vary KEY=START:STOP:STEP or KEY=V1,V2,... must be given once or twice (got " +
                    std::to_string(o.vary.size()) + ")");
  scenes::Scene base = load_scene(o.scene);
  std::vector<scenes::SweepAxis> axes;
  for (const auto& v : o.vary) axes.push_back(scenes::parse_sweep_axis(v, base));
  scenes::check_sweep_size(axes, o.max_points, "--max-points");
  // Every point is built and validated here, so bad combinations fail before any work.
  // Each point is a run, bounded like one (a varied simulation.dt_s can make any point long).
  const std::vector<scenes::Scene> grid = scenes::sweep_scenes(base, axes);
  for (const auto& point : grid) scenes::check_step_budget(point, o.scene.max_steps, "--max-steps");
  const std::size_t n = grid.size();

  const std::filesystem::path dir = o.out;
  const scenes::DirectoryLock lock = scenes::lock_output_directory(dir);
  std::printf("sweep %s: %zu point%s on %d thread%s\n", o.scene.scene.c_str(), n, n == 1 ? "" : "s", o.threads,
              o.threads == 1 ? "" : "s");
  std::fflush(stdout);
  Progress progress("sweep");
  const auto points = scenes::run_sweep(base, axes, o.threads, [&](std::size_t done, std::size_t total) {
    progress.update(static_cast<double>(done), static_cast<double>(total),
                    std::to_string(done) + " of " + std::to_string(total) + " points");
  });
  scenes::check_interrupt();
  // Both files complete before either replaces an earlier one.
  scenes::PendingFile csv(dir / "sweep.csv", scenes::sweep_csv(axes, points));
  std::unique_ptr<scenes::PendingFile> speed;
  if (o.speed_table)
    speed = std::make_unique<scenes::PendingFile>(dir / "speed.csv", scenes::speed_table_csv(axes, points));
  scenes::commit_together({&csv, speed.get()});
  print_table(axes, points);
  std::printf("wrote %s/sweep.csv%s\n", o.out.c_str(), o.speed_table ? (", " + o.out + "/speed.csv").c_str() : "");
  return 0;
}

const RegisterCommand registration{Command{
    "sweep", "Run one scene over a grid of values of one or two keys (in parallel) and write sweep.csv",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<Options>();
      add_scene_options(sub, o->scene, "Scene file (TOML), e.g. scenes/lamprey_swim.toml",
                        "Override a scene key for every point, e.g. --set simulation.duration_s=4");
      sub.add_option("--vary", o->vary,
                     "Key and values to sweep: KEY=START:STOP:STEP (STOP included) or KEY=V1,V2,...; once or twice "
                     "(the first is the outer loop and the plot's x axis)")
          ->type_name("KEY=VALUES")
          ->take_all();
      sub.add_option("--max-points", o->max_points,
                     "Refuse a grid of more points than this (the product over the --vary axes; default 10000)")
          ->type_name("N")
          ->check(CLI::PositiveNumber);
      add_integer_option(sub, "--threads", o->threads, "Worker threads, one point each at a time (default 1)")
          ->check(CLI::Range(1, 256))
          ->type_name("N");
      sub.add_flag("--speed-table", o->speed_table,
                   "Also write DIR/speed.csv (drive,speed_m_s,series) for animat plot --speed-vs-drive");
      sub.add_option("--out", o->out, "Output directory, created if missing")
          ->required()
          ->type_name("DIR")
          ->check(non_empty_path());
      sub.footer(
          "sweep.csv has one row per point: the varied keys, then oscillating, frequency_hz, lr_phase,\n"
          "phase_lag_per_segment, wavelength_body_lengths, speed_m_s, heading_change_rad, diverged\n"
          "(empty field: the quantity does not exist for that point). Results do not depend on --threads.\n"
          "Exit status: 0 on success (also when points diverged: the table says so), 1 on bad input or a\n"
          "write error (earlier outputs in DIR are left intact), 2 on usage errors.");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace animat::tools
