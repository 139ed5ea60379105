// animat analyze: the readings of docs/reproduction.md "Speed and frequency" as tables: speed
// against frequency along a constant wave length from a sweep, and the CPG's MN burst shape of
// simulate runs.
#include <cstdio>
#include <iostream>

#include "animat/tools/study.hpp"
#include "command.hpp"

namespace animat::tools {
namespace {

struct AnalyzeArgs {
  std::string sweep;
  double wave_bl = 1.0;
  std::vector<std::string> runs;
};

int speed_at_wave(const AnalyzeArgs& a) {
  const std::vector<WavePoint> pts = speed_along_wave(a.sweep, a.wave_bl);
  std::printf("%6s %6s %6s %7s   (wave %g body lengths)\n", "global", "extra", "f_Hz", "speed", a.wave_bl);
  for (const WavePoint& p : pts)
    std::printf("%6.2f %6.3f %6.3f %7.4f\n", p.global, p.extra, p.frequency_hz, p.speed_m_s);
  std::printf("longest run of drive levels over which the speed rises with the frequency: %d (1: never)\n",
              longest_rising_run(pts));
  return 0;
}

int mn_shapes(const AnalyzeArgs& a) {
  std::printf("%10s %6s %6s %6s %6s %6s %6s %8s %7s %7s\n", "drive", "f_Hz", "peak", "duty", "mean", "fund", "sum",
              "peak_phi", "tail_mm", "speed");
  for (const auto& dir : a.runs) {
    const MnShape s = mn_shape(dir);
    std::printf("%10s %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f %8.3f ", s.drive.c_str(), s.frequency_hz, s.peak, s.duty,
                s.mean, s.fund, s.sum, s.peak_phi_rad);
    if (s.tail_amplitude_m)
      std::printf("%7.2f ", 1000.0 * *s.tail_amplitude_m);
    else
      std::printf("%7s ", "-");
    if (s.speed_m_s)
      std::printf("%7.4f\n", *s.speed_m_s);
    else
      std::printf("%7s\n", "-");
  }
  return 0;
}

const RegisterCommand kAnalyze{{
    "analyze",
    "Tables from sweep and simulate outputs: speed against frequency at a constant wave length, the CPG's MN burst "
    "shape",
    [](CLI::App& sub) -> std::function<int()> {
      auto a = std::make_shared<AnalyzeArgs>();
      auto* sweep =
          sub.add_option("--speed-at-wave", a->sweep,
                         "sweep.csv of animat sweep --vary drive.global=... --vary drive.extra=... (closed loop): "
                         "for every drive.global, frequency and speed interpolated in drive.extra to the wave length "
                         "--wave, and the longest run of levels over which the speed rises with the frequency");
      sub.add_option("--wave", a->wave_bl, "with --speed-at-wave: wave length, body lengths (default 1)")
          ->check(CLI::PositiveNumber);
      auto* runs =
          sub.add_option("--mn-shape", a->runs,
                         "run directories of animat simulate (closed loop; trace.csv and metrics.json): per run, "
                         "means over the trunk joints' MN segments (10 j + 9) after analysis.settle_s of the peak MN "
                         "output, duty (fraction of time > 0), mean, fund (fundamental of M_L - M_R), sum (mean of "
                         "M_L + M_R), and the largest |joint angle| (rad), tail amplitude (mm) and speed (m/s). The "
                         "prescribed wave of animat response --amplitude A has peak A, duty 0.5, mean A/pi, fund A, "
                         "sum 2A/pi");
      sweep->excludes(runs);
      return [a]() {
        if (!a->sweep.empty()) return speed_at_wave(*a);
        if (!a->runs.empty()) return mn_shapes(*a);
        throw UserError("give one input: --speed-at-wave SWEEP_CSV [--wave W] or --mn-shape RUN_DIR ...");
      };
    },
}};

}  // namespace
}  // namespace animat::tools
