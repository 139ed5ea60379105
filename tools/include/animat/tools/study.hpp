#pragma once
// The readings of docs/reproduction.md "Speed and frequency" that work on the outputs of
// `animat sweep` and `animat simulate`: speed against frequency along a constant wave length,
// interpolated from a drive.global × drive.extra sweep, and the shape of the CPG's MN bursts at
// the body's joints.
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace animat::tools {

// A missing or malformed sweep table, run directory or option; the message names the file.
struct StudyError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One drive.global level read at the given wave length.
struct WavePoint {
  double global = 0.0;        // drive.global
  double extra = 0.0;         // drive.extra where the wave is the asked length (interpolated)
  double frequency_hz = 0.0;  // Hz, interpolated
  double speed_m_s = 0.0;     // m/s, interpolated
};

// From sweep.csv (columns drive.global, drive.extra, frequency_hz, wavelength_body_lengths,
// speed_m_s, diverged): for every drive.global, in increasing order, the frequency and the speed
// interpolated linearly in drive.extra to where wavelength_body_lengths equals wave_bl (> 0),
// between the first two neighbouring extras that bracket it. Points that diverged or have no
// wave or speed are skipped; a level with no bracket is left out.
std::vector<WavePoint> speed_along_wave(const std::filesystem::path& sweep_csv, double wave_bl);

// The longest run of consecutive points over which the speed rises with the frequency (1: never;
// 0 for no points).
int longest_rising_run(const std::vector<WavePoint>& points);

// The CPG's MN bursts at the trunk joints of one closed-loop run (RUN_DIR/trace.csv and
// RUN_DIR/metrics.json), over t ≥ analysis.settle_s, for the MN segment 10 j + 9 (0-based) of each
// trunk joint j (the wiring of docs/model-mechanics.md); means over the joints.
struct MnShape {
  std::string drive;  // "global+extra"
  double frequency_hz = 0.0;
  double peak = 0.0;          // largest MN output (mean of left and right)
  double duty = 0.0;          // fraction of the time an MN output is above 0 (> 1e-9)
  double mean = 0.0;          // mean MN output
  double fund = 0.0;          // amplitude of the fundamental of M_L − M_R at frequency_hz, whole cycles
  double sum = 0.0;           // mean of M_L + M_R (it enters the stiffness β(M_L + M_R + γ))
  double peak_phi_rad = 0.0;  // largest |joint angle| over all trunk joints
  std::optional<double> tail_amplitude_m, speed_m_s;
};
MnShape mn_shape(const std::filesystem::path& run_dir);

}  // namespace animat::tools
