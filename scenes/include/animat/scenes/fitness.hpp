#pragma once
// The fitness of each lamprey stage as a pure function of what its runs measured, so that every
// factor can be checked on hand-made inputs. The stage problems (problem.hpp) run the scenes and
// call these. Formulas and where each number comes from: docs/evolution.md, section 2.
//
// Every fitness is a product of factors in [kFitnessFloor, 1] (the form of the paper's section
// 4.1 walking fitness, which the swimming stages share): a floor above 0 lets a genome good in
// one respect still rank above one good in none; a genome that cannot score at all gets 0.
#include <array>
#include <cstddef>
#include <span>

namespace animat::scenes::fitness {

inline constexpr double kFitnessFloor = 0.05;  // the paper's section 4.1 floor, "0.05" [P]

// kFitnessFloor + (1 − kFitnessFloor) · clip(x / full, 0, 1): linear from the floor at x ≤ 0 to
// 1 at x ≥ full (full > 0).
double ramp(double x, double full);

// --- Stage (a), the segmental oscillator (paper section 3.1) ---------------------------------

// The drive levels a segment is run at, ascending (brainstem drive, dimensionless); Ekeberg's
// segment oscillates at all four (1.65 Hz at 0.2 to 5.6 Hz at 1.0, docs/reproduction.md §1).
inline constexpr std::array<double, 4> kOscillatorDrives{0.2, 0.4, 0.7, 1.0};
inline constexpr double kOscillatorReferenceDrive = 0.4;  // the scene of `simulate --genome`
inline constexpr double kFullRangeHz = 10.0;              // frequency range (Hz) that scores 1
inline constexpr std::size_t kPossibleConnections = 24;   // 3 interneuron types × 4 targets × ipsi/contra

// The numbers of the stage (a) fitness a study varies (docs/evolution.md 2.2, the stage's
// settings); the defaults are the stage's.
struct OscillatorFitnessParams {
  double range_full_hz = kFullRangeHz;  // Hz: the rising range at which fit_range reaches 1
  double few_at_all = 0.5;              // fit_few with all kPossibleConnections (1 with none), linear between
  double per_type = 1.0;                // factor of fit_few per interneuron type used (1: types not counted)
  double max_frequency_hz = 0.0;        // Hz: a level oscillating faster counts as not oscillating (0: no bound)
};

struct OscillatorLevel {
  bool oscillating = false;  // regular bursts, one peak per period, on both sides (BurstAnalyzer)
  double frequency_hz = 0.0;
  double lr_phase = 0.0;  // cycles, 0.5 = antiphase
};

struct OscillatorScore {
  double fitness = 0.0;
  double fit_antiphase = 0.0;  // mean over oscillating levels of clip(1 − 4 |lr_phase − 0.5|, 0, 1)
  double fit_range = 0.0;      // ramp(range_hz, kFullRangeHz)
  // (1 − (1 − few_at_all) · connections / kPossibleConnections) · per_type^types; 1 when not counted
  double fit_few = 1.0;
  double range_hz = 0.0;  // widest f(b) − f(a) over consecutive oscillating levels a..b rising throughout
  int oscillating_levels = 0;
};

// Fewer than two oscillating levels: fitness 0 (no frequency can be varied). `count_connections`
// is false for the biologically constrained stage, whose connections are Ekeberg's. `types` is the
// number of interneuron types active in the oscillation (0-3; docs/evolution.md 2.2).
OscillatorScore score_oscillator(std::span<const OscillatorLevel> levels, std::size_t connections,
                                 bool count_connections, int types = 0, const OscillatorFitnessParams& p = {});

// --- Stage (b), the intersegmental coupling (paper section 3.2) ------------------------------

// The drive grid: the reference point, more global drive (frequency), more extra rostral drive
// (wavelength). Global 0.4 with extra 0.3 on the first five segments is where Ekeberg's chain
// swims in the shipped scenes; every point keeps the rostral drive ≤ 1.1, where Ekeberg's
// segment still gives its fast rhythm (docs/reproduction.md §1, §2).
struct DrivePoint {
  double global = 0.0;
  double extra = 0.0;
};
inline constexpr std::array<DrivePoint, 3> kCouplingGrid{{{0.4, 0.3}, {0.8, 0.3}, {0.4, 0.6}}};
inline constexpr double kFullSpeedMS = 0.6;         // m/s: the paper's evolved maximum (section 3.2, "0.6X m/s")
inline constexpr double kFullRelativeChange = 0.5;  // relative change of f, lag or speed that scores 1
inline constexpr double kStoppedSpeedMS = 0.001;    // m/s: below this a swimming body counts as stopped

struct CouplingPoint {
  bool oscillating = false;
  double frequency_hz = 0.0;
  double phase_lag_per_segment = 0.0;  // cycles per segment, > 0 head to tail
  double wave_fraction = 0.0;          // fraction of segment pairs with a measured head-to-tail lag
  double speed_m_s = 0.0;              // > 0 head first
};

struct CouplingScore {
  double fitness = 0.0;
  double fit_wave = 0.0;    // mean wave_fraction over the grid
  double fit_speed = 0.0;   // ramp(max speed, kFullSpeedMS)
  double fit_adjust = 0.0;  // ramp(the larger relative speed gain of point 1 or 2 over point 0)
  double fit_freq = 0.0;    // ramp((f1 − f0) / f0): global drive sets the frequency
  double fit_lag = 0.0;  // ramp(|lag2 − lag0| / |lag0|) · max(floor, 1 − |f2 − f0| / f0 / kFullRelativeChange)
  double v_max_m_s = 0.0;
};

// Any point not oscillating or not swimming forward: fitness 0 (no travelling wave to score).
CouplingScore score_coupling(const std::array<CouplingPoint, 3>& points);

// --- Stage (c), the edge-cell feedback at the speed barrier (paper section 3.3) ----------------

inline constexpr double kFlowFactor = 1.2;  // barrier flow = 1.2 × the controller's speed ("XX % higher") [P]

struct FeedbackScore {
  double fitness = 0.0;
  double fit_progress = 0.0;  // ramp(progress, 1): progress 0 one band width before the band, 1 past it
  double fit_heading = 0.0;   // max(floor, cos(heading change))
  double fit_speed = 0.0;     // max(floor, 1 − |v_feedback − v_no_feedback| / v_no_feedback), open water
};

FeedbackScore score_feedback(double progress, double heading_change_rad, double v_feedback_m_s,
                             double v_no_feedback_m_s);

}  // namespace animat::scenes::fitness
