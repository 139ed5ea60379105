// animat simulate: runs one scene and writes DIR/trace.csv and DIR/metrics.json. The work is in
// scenes (Scene, Experiment, TraceWriter); this file only parses the command line and reports.
#include <cstdio>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "animat/scenes/experiment.hpp"
#include "animat/scenes/interrupt.hpp"
#include "animat/scenes/metrics.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/problem.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/schema.hpp"
#include "animat/scenes/summary.hpp"
#include "animat/tools/render.hpp"
#include "command.hpp"
#include "progress.hpp"
#include "scene_options.hpp"

namespace animat::tools {
namespace {

// The --help footer, generated from the schema so the defaults it lists are the loader's.
std::string help_footer() {
  const auto keys = scenes::scene_keys(scenes::default_scene());
  std::ostringstream os;
  os << "Built-in defaults (a scene lists only what it changes; --set KEY=VALUE overrides any key by its\n"
        "dotted path, parsed with the key's type, after the scene file is loaded):\n";
  std::vector<std::pair<std::string, std::string>> lines;
  size_t width = 0;
  for (const auto& k : keys) {
    bool headline = k.key.rfind("simulation.", 0) == 0 || k.key.rfind("drive.", 0) == 0 ||
                    k.key.rfind("initial.", 0) == 0 || k.key == "neural.segments" || k.key == "analysis.settle_s";
    if (!headline) continue;
    lines.emplace_back(k.key + " = " + k.value + (k.unit == "-" ? "" : " " + k.unit), k.range);
    width = std::max(width, lines.back().first.size());
  }
  for (const auto& [left, range] : lines)
    os << "  " << left << std::string(width + 2 - left.size(), ' ') << "in " << range << "\n";
  os << "--list-keys prints all " << keys.size()
     << " keys (unit, default, range, source tag); docs/manual.md describes them.\n"
        "Writes DIR/trace.csv (docs/trace-format.md; t_s and every segment's MN left/right output,\n"
        "one row per simulation.sample_interval_s) and DIR/metrics.json, each complete or not at all.\n"
        "A closed-loop scene (body.kind = lamprey|salamander) adds link poses, joint angles and stance\n"
        "flags to the trace and speed_m_s, wavelength_body_lengths, heading_change_rad, ... to metrics.json.\n"
        "Exit status: 0 on success (also when the network does not oscillate: metrics.json says why),\n"
        "1 on bad input or a write error (earlier outputs in DIR are left intact), 2 on usage errors,\n"
        "3 when the mechanics diverged (metrics.json has diverged = true and divergence_reason).";
  return os.str();
}

struct Options {
  SceneOptions scene;
  std::string out;
  bool render = false;
  bool list_keys = false;
  bool list_keys_markdown = false;
  std::string save_scene;
};

void print_summary(const scenes::Experiment& exp, const scenes::ExperimentResult& r, const std::string& out) {
  const auto& s = exp.scene();
  const scenes::Summary m = scenes::summarise(s, r);
  std::printf("scene %s: %d segment%s, %d units, %g s at dt = %g s\n", s.path.c_str(), s.cpg.segments,
              s.cpg.segments == 1 ? "" : "s", exp.controller().unit_count(), r.simulated_s, s.simulation.dt_s);
  std::printf("  drive: global %g, extra %g on %d rostral segments, asymmetry %g\n", s.drive.global, s.drive.extra,
              s.drive.extra_segments, s.drive.asymmetry);
  if (m.oscillating) {
    std::printf("  oscillating: yes\n");
  } else {
    std::printf("  oscillating: no (%s)\n", m.reason.c_str());
  }
  std::printf("  frequency_hz: %.4f\n", m.frequency_hz);
  std::printf("  lr_phase: %.4f (0.5 = antiphase)\n", m.lr_phase);
  if (s.cpg.segments > 1) {
    // A synchronous chain's lag is zero up to rounding; print it as 0, not "-0.00000".
    const double lag = std::abs(m.phase_lag_per_segment) < 5e-6 ? 0.0 : m.phase_lag_per_segment;
    std::printf("  phase_lag_per_segment: %.5f (%.3f %% of a cycle, mean over segments %d-%d, 1-based)\n", lag,
                100.0 * lag, s.analysis.first_lag_segment + 1, s.analysis.last_lag_segment + 1);
  }
  if (exp.closed_loop()) {
    std::printf("  body: %s in %s, %s backend\n", scenes::to_string(s.body_kind), engine::to_string(s.medium.kind),
                engine::to_string(s.backend));
    if (m.diverged) std::printf("  DIVERGED: %s\n", m.divergence_reason.c_str());
    if (m.speed_m_s) {
      std::printf("  speed_m_s: %.4f (centre of mass, after %g s)\n", *m.speed_m_s, s.analysis.settle_s);
      std::printf("  heading_change_rad: %.4f (> 0 turned left)\n", *m.heading_change_rad);
      std::printf("  head/tail lateral amplitude: %.1f / %.1f mm\n", 1e3 * *m.head_amplitude_m,
                  1e3 * *m.tail_amplitude_m);
    }
    if (m.wavelength_body_lengths) std::printf("  wavelength_body_lengths: %.3f\n", *m.wavelength_body_lengths);
  }
  std::printf("  wrote %s/trace.csv (%lld rows), %s/metrics.json\n", out.c_str(), r.samples, out.c_str());
}

// A long run that fills the disk fails only at its end, after hours; refuse it before it starts.
// The estimate is the rows times the columns times 16 bytes, a generous width for one printed
// number (at most 12 significant digits, sign, exponent and comma).
void check_free_space(const scenes::Experiment& exp, const std::filesystem::path& dir) {
  const auto& sim = exp.scene().simulation;
  const double rows = std::floor(sim.duration_s / sim.sample_interval_s) + 1.0;
  const double bytes = rows * static_cast<double>(exp.trace_columns().size()) * 16.0;
  std::error_code ec;
  const auto space = std::filesystem::space(dir, ec);
  if (ec) return;  // unknown: the write itself reports a full disk
  if (bytes > static_cast<double>(space.available)) {
    char msg[512];
    std::snprintf(msg, sizeof msg,
                  "%s: simulation.duration_s = %g s at simulation.sample_interval_s = %g s writes a trace of "
                  "about %.0f MB, more than the %.0f MB free in %s",
                  exp.scene().path.c_str(), sim.duration_s, sim.sample_interval_s, bytes / 1e6,
                  static_cast<double>(space.available) / 1e6, dir.c_str());
    throw UserError(msg);
  }
}

int run(const Options& o) {
  if (o.list_keys_markdown) {
    std::cout << scenes::format_keys_markdown(scenes::scene_keys(scenes::default_scene()));
    return 0;
  }
  if (o.list_keys) {
    std::cout << scenes::format_keys(scenes::scene_keys(scenes::default_scene()));
    return 0;
  }
  if (!o.save_scene.empty()) {
    if (o.scene.genome.empty() || !o.scene.scene.empty() || !o.scene.sets.empty() || !o.out.empty())
      throw UserError("--save-scene FILE takes --genome FILE alone (no --scene, --set or --out)");
    const scenes::GenomeFile genome = read_genome_file(o.scene.genome);
    scenes::write_file_atomically(o.save_scene, scenes::genome_scene_toml(genome, o.scene.genome));
    std::printf("wrote %s (the %s controller of %s as a scene)\n", o.save_scene.c_str(), genome.stage.c_str(),
                o.scene.genome.c_str());
    return 0;
  }
  if ((o.scene.scene.empty() && o.scene.genome.empty()) || o.out.empty()) {
    std::cerr
        << "animat simulate: --scene FILE (or --genome FILE) and --out DIR are required (see animat simulate --help)\n";
    return 2;
  }
  scenes::Scene scene = load_scene(o.scene);

  if (o.render && !scene.closed_loop())
    throw UserError(o.scene.scene + ": --render draws bodies, and this scene has none (body.kind = none)");
  const std::filesystem::path dir = o.out;
  // One run per directory at a time, held until both files are in place.
  const scenes::DirectoryLock lock = scenes::lock_output_directory(dir);
  scenes::Experiment exp(std::move(scene));
  check_free_space(exp, dir);
  // Both targets are checked (and their temporaries created) before any work, so a run whose
  // metrics.json could not be written fails before it starts, not after.
  scenes::TraceWriter trace(dir / "trace.csv", exp.trace_header(), exp.trace_columns());
  scenes::PendingFile metrics(dir / "metrics.json");
  Progress progress("simulate");
  const double dt = exp.scene().simulation.dt_s;
  const double duration = static_cast<double>(exp.total_steps()) * dt;
  exp.start(&trace);
  while (exp.advance(&trace)) {
    if (progress.enabled() && exp.step_index() % 256 == 0) {
      char detail[64];
      std::snprintf(detail, sizeof detail, "t = %.3g of %.3g s", exp.time_s(), duration);
      progress.update(static_cast<double>(exp.step_index()), static_cast<double>(exp.total_steps()), detail);
    }
  }
  const scenes::ExperimentResult result = exp.result();
  trace.close();
  metrics.write(scenes::metrics_json(exp, result).dump(2) + "\n");
  // A signal during the last step: stop here rather than replace the outputs of an earlier run.
  scenes::check_interrupt();
  // Both files are complete before either replaces its predecessor.
  scenes::commit_together({&trace.output(), &metrics});
  print_summary(exp, result, o.out);
  if (o.render) {
    tools::render_strip(dir / "trace.csv", dir / "strip.png");
    std::printf("  wrote %s/strip.png\n", o.out.c_str());
  }
  // A diverged run wrote its outputs (they say why) but did not finish: exit 3.
  return result.diverged ? 3 : 0;
}

const RegisterCommand registration{Command{
    "simulate", "Run a scene (neural only, or CPG + body in water/on ground) and write trace.csv and metrics.json",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<Options>();
      add_scene_options(sub, o->scene, "Scene file (TOML), e.g. scenes/ekeberg_chain.toml (required)",
                        "Override a scene key, e.g. --set drive.global=0.6 (repeatable; validated together)",
                        {.scene_required = false});
      sub.add_option("--out", o->out, "Output directory, created if missing (required)")
          ->type_name("DIR")
          ->check(non_empty_path());
      sub.add_flag("--render", o->render, "Also render the run's snapshot strip to DIR/strip.png (closed-loop scenes)");
      sub.add_option("--save-scene", o->save_scene,
                     "With --genome alone: write its evolved controller as a scene file (the stage's shipped scene "
                     "as base, the network as keys) instead of running it")
          ->type_name("FILE")
          ->check(non_empty_path());
      sub.add_flag("--list-keys", o->list_keys, "Print every scene key with its unit, default, range and source tag");
      sub.add_flag("--list-keys-markdown", o->list_keys_markdown,
                   "The same as Markdown tables (the key reference of docs/manual.md is this output)");
      sub.footer(help_footer());
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace animat::tools
