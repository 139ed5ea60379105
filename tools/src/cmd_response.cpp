// animat response: the frequency response of the body alone (scenes/response.hpp). This file
// parses the options, checks them against the scene and prints the table; the runs and
// response.csv are the library's.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "animat/engine/mechanics.hpp"
#include "animat/ga/number_text.hpp"
#include "animat/scenes/output.hpp"
#include "animat/scenes/response.hpp"
#include "animat/scenes/scene.hpp"
#include "animat/scenes/text.hpp"
#include "command.hpp"
#include "scene_options.hpp"

namespace animat::tools {
namespace {

using ga::exact_text;

// A typo such as 1:10:1e-9 should fail, not run for hours.
constexpr std::size_t kMaxFrequencies = 1000;

struct Options {
  SceneOptions scene;
  std::string frequencies = "1:10:0.5";
  double amplitude = 0.5;
  double lag = 0.1;
  int threads = 1;
  std::string out;
};

// "START:STOP:STEP" (STOP included when on the grid) or "F1,F2,...", every value in (0, f_max].
std::vector<double> parse_frequencies(const std::string& spec, double f_max) {
  const auto bad = [&](const std::string& why) { return UserError("--frequencies " + spec + ": " + why); };
  std::vector<double> f;
  try {
    for (const auto& p : scenes::text::parse_grid(spec, kMaxFrequencies)) f.push_back(p.value);
  } catch (const scenes::text::GridError& e) {
    throw bad(std::string(e.what()) + " (in Hz)");
  }
  for (double x : f)
    if (!(x > 0) || x > f_max)
      throw bad(exact_text(x) + " Hz is outside (0, " + exact_text(f_max) +
                "] (at most a quarter of 1 / simulation.dt_s)");
  return f;
}

void print_table(const std::vector<scenes::ResponsePoint>& points, int nj) {
  std::printf("%6s %8s %6s %7s |", "f_Hz", "speed", "slip", "tail_mm");
  for (int j = 0; j < nj; ++j) std::printf(" %5s", ("a" + std::to_string(j)).c_str());
  std::printf(" | %6s %6s %6s\n", "ph0", ("ph" + std::to_string(nj / 2)).c_str(),
              ("ph" + std::to_string(nj - 1)).c_str());
  for (const auto& p : points) {
    if (p.diverged) {
      std::printf("%6.2f DIVERGED: %s\n", p.frequency_hz, p.reason.c_str());
      continue;
    }
    std::printf("%6.2f %8.4f %6.3f %7.2f |", p.frequency_hz, p.speed_m_s, p.slip, 1000.0 * p.tail_amplitude_m);
    for (const auto& j : p.joints) std::printf(" %5.3f", j.amplitude_rad);
    std::printf(" | %6.1f %6.1f %6.1f\n", p.joints.front().phase_deg,
                p.joints[static_cast<std::size_t>(nj / 2)].phase_deg, p.joints.back().phase_deg);
  }
}

int run(const Options& o) {
  const scenes::Scene scene = load_scene(o.scene);
  if (!scene.closed_loop())
    throw UserError(o.scene.scene + ": body.kind = none: the response needs a body (lamprey or salamander)");
  if (!(o.amplitude >= 0.0 && o.amplitude <= 1.0))
    throw UserError("--amplitude " + exact_text(o.amplitude) + ": must be in [0, 1] (MN outputs are in [0, 1])");
  if (!(o.lag >= -1.0 && o.lag <= 1.0) || o.lag == 0.0)
    throw UserError("--lag " + exact_text(o.lag) + ": must be in [-1, 1] cycles per joint and not 0");
  const auto freqs = parse_frequencies(o.frequencies, 0.25 / scene.simulation.dt_s);
  const double window = scene.simulation.duration_s - scene.analysis.settle_s;
  for (double f : freqs)
    if (window * f < 1.0 - 1e-9)
      throw UserError("--frequencies: " + exact_text(f) +
                      " Hz has no whole cycle between analysis.settle_s = " + exact_text(scene.analysis.settle_s) +
                      " s and simulation.duration_s = " + exact_text(scene.simulation.duration_s) + " s");
  const engine::Body body = engine::build_body(scene.body);
  const int nj = body.trunk_joint_count;
  if (nj < 1) throw UserError(o.scene.scene + ": the body has no trunk joint");

  const std::filesystem::path dir = o.out;
  const scenes::DirectoryLock lock = scenes::lock_output_directory(dir);
  const double wavelength_bl = 1.0 / (std::abs(o.lag) * body.trunk_link_count);
  std::printf(
      "response %s: %zu frequenc%s, MN amplitude %g, lag %g cycles/joint (wave %.3g body lengths%s), "
      "%s backend, settle %g s, %d thread%s\n",
      o.scene.scene.c_str(), freqs.size(), freqs.size() == 1 ? "y" : "ies", o.amplitude, o.lag, wavelength_bl,
      o.lag < 0 ? ", tail to head" : "", engine::to_string(scene.backend), scene.analysis.settle_s, o.threads,
      o.threads == 1 ? "" : "s");
  std::fflush(stdout);
  const scenes::ResponseDrive drive{o.amplitude, o.lag};
  const auto points = scenes::measure_responses(scene, body, drive, freqs, static_cast<std::size_t>(o.threads));
  scenes::write_file_atomically(dir / "response.csv", scenes::response_csv(points, drive, nj));
  print_table(points, nj);
  std::printf(
      "(speed m/s head first; slip = speed / (f * wavelength); aJ = joint J's amplitude, rad; phJ = its\n"
      " phase against its MN wave, deg, < 0 lags)\nwrote %s/response.csv\n",
      o.out.c_str());
  return 0;
}

const RegisterCommand registration{Command{
    "response",
    "Frequency response of the body: drive it open loop with a prescribed MN travelling wave over a list "
    "of frequencies and write response.csv",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<Options>();
      add_scene_options(sub, o->scene,
                        "Scene file (TOML) giving the body, medium, muscles, backend, dt, duration and settle "
                        "time, e.g. scenes/lamprey_swim.toml; its network and drive are not used",
                        "Override a scene key, e.g. --set muscle.trunk.beta=6e-4 or --set simulation.dt_s=2e-4");
      sub.add_option("--frequencies", o->frequencies,
                     "Drive frequencies in Hz: START:STOP:STEP (STOP included) or F1,F2,... (default 1:10:0.5)")
          ->type_name("HZ");
      sub.add_option(
             "--amplitude", o->amplitude,
             "MN output amplitude A in [0, 1]: left MN = A max(0, sin), right MN = A max(0, -sin) (default 0.5)")
          ->type_name("A");
      sub.add_option("--lag", o->lag,
                     "Phase lag between neighbouring joints, cycles; 0.1 = one wave per 10-link body, head to tail "
                     "(default 0.1)")
          ->type_name("CYCLES");
      add_integer_option(sub, "--threads", o->threads, "Worker threads, one frequency each at a time (default 1)")
          ->check(CLI::Range(1, 256))
          ->type_name("N");
      sub.add_option("--out", o->out, "Output directory, created if missing")
          ->required()
          ->type_name("DIR")
          ->check(non_empty_path());
      sub.footer(
          "Each frequency is its own run from a straight body at rest, stepped at simulation.dt_s on the scene's\n"
          "backend: joint j's left MN is A max(0, sin 2pi(f t - j lag)), its right MN the other half cycle\n"
          "(engine TravellingWave; limbs, if any, trot). The scene's CPG and drive play no part. After\n"
          "analysis.settle_s the run lasts the largest whole number of cycles that fits in simulation.duration_s.\n"
          "Over those cycles: each joint's amplitude and phase (the fundamental Fourier component of the joint\n"
          "angle against its MN wave M_L - M_R = A sin 2pi(f t - j lag); phase in (-180, 180] degrees, < 0: the\n"
          "joint lags, so a lag beyond 180 shows as a positive phase), and, as in\n"
          "metrics.json, the head-first speed of the centre of mass, the head and tail lateral amplitudes and the\n"
          "heading change. wave speed = f * link length / lag; slip = speed / wave speed.\n"
          "response.csv has one row per frequency: frequency_hz, amplitude, lag_cycles_per_joint, cycles,\n"
          "diverged, speed_m_s, wave_speed_m_s, slip, tail_amplitude_m, head_amplitude_m, heading_change_rad,\n"
          "jointJJ_amplitude_rad (JJ = 00 ...), jointJJ_phase_deg (empty when diverged; each number the shortest text "
          "that reads back exactly).\n"
          "Results do not depend on --threads.\n"
          "Exit status: 0 on success (also when runs diverged: the table says so), 1 on bad input or a write\n"
          "error (an earlier response.csv in DIR is left intact), 2 on usage errors.");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace animat::tools
