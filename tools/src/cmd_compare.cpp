// animat compare: one closed-loop scene on ODE and on the reference mechanics, side by side.
#include <cstdio>
#include <limits>
#include <memory>

#include "animat/scenes/compare.hpp"
#include "animat/scenes/interrupt.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/scene.hpp"
#include "command.hpp"
#include "scene_options.hpp"

namespace animat::tools {
namespace {

struct Options {
  SceneOptions scene;
  std::string out;
};

int run(const Options& o) {
  scenes::Scene scene = load_scene(o.scene);
  const std::filesystem::path dir = o.out;
  const scenes::DirectoryLock lock = scenes::lock_output_directory(dir);
  const scenes::BackendComparison c = scenes::compare_backends(scene);
  scenes::check_interrupt();
  scenes::write_file_atomically(dir / "compare.json", scenes::comparison_json(scene, c).dump(2) + "\n");

  auto speed = [](const scenes::ExperimentResult& r) {
    return r.locomotion ? r.locomotion->speed_m_s : std::numeric_limits<double>::quiet_NaN();
  };
  std::printf("compare %s over %g s (settle %g s)\n", o.scene.scene.c_str(), scene.simulation.duration_s,
              scene.analysis.settle_s);
  std::printf("  speed_m_s: ode %.5f, reference %.5f, relative difference %.3g\n", speed(c.ode), speed(c.reference),
              c.speed_rel_diff);
  std::printf("  head_path_max_dev_mm: %.4g\n", c.head_path_max_dev_mm);
  std::printf("  joint_angle_rms_diff_rad: %.4g\n", c.joint_angle_rms_diff_rad);
  if (c.ode.diverged) std::printf("  ODE DIVERGED: %s\n", c.ode.divergence_reason.c_str());
  if (c.reference.diverged) std::printf("  REFERENCE DIVERGED: %s\n", c.reference.divergence_reason.c_str());
  std::printf("  wrote %s/compare.json\n", o.out.c_str());
  return c.ode.diverged || c.reference.diverged ? 3 : 0;
}

const RegisterCommand registration{
    Command{"compare", "Run a closed-loop scene on ODE and on the reference mechanics and compare them",
            [](CLI::App& sub) -> std::function<int()> {
              auto o = std::make_shared<Options>();
              add_scene_options(sub, o->scene, "Closed-loop scene file (TOML), e.g. scenes/lamprey_swim.toml",
                                "Override a scene key (repeatable), as for simulate", {.backend = false});
              sub.add_option("--out", o->out, "Output directory for compare.json (created if missing)")
                  ->required()
                  ->type_name("DIR")
                  ->check(non_empty_path());
              sub.footer(
                  "Both backends run the same scene in lockstep; compare.json holds each backend's speed_m_s,\n"
                  "heading, frequency and lag, their relative speed difference speed_rel_diff, the largest\n"
                  "distance between the two head paths head_path_max_dev_mm (head-link centres, every sample),\n"
                  "and joint_angle_rms_diff_rad (RMS over trunk joints and samples after analysis.settle_s).\n"
                  "Exit status: 0 done, 1 bad input or write error, 2 usage, 3 a backend diverged.");
              return [o] { return run(*o); };
            }}};

}  // namespace
}  // namespace animat::tools
