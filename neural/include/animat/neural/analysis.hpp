#pragma once
// Burst and phase analysis of MN outputs, streamed sample by sample: memory grows with the number
// of bursts, never with the number of samples.
#include <string>
#include <vector>

namespace animat::neural {

struct AnalysisParams {
  double settle_s = 2.0;        // ignore samples before this time (model.md 5)
  // A burst starts when a channel rises through threshold_fraction of its range (max − min
  // over the analysed window) and ends when it falls back below it.
  double threshold_fraction = 0.5;
  double min_amplitude = 0.05;  // a channel whose range is below this does not oscillate
  double max_period_cv = 0.1;   // periods more irregular than this (std/mean) are "irregular"
  int min_bursts = 3;
  int first_lag_segment = 10;   // 0-based: segments 11..90 in the paper's 1-based counting
  int last_lag_segment = 89;
};

struct OscillationMetrics {
  bool oscillating = false;
  std::string reason;                 // why not, when oscillating is false
  double frequency_hz = 0.0;
  double lr_phase = 0.0;              // fraction of a cycle between left and right bursts, 0.5 = antiphase
  double phase_lag_per_segment = 0.0; // mean over the lag segments, fraction of a cycle, > 0 head-to-tail
  std::vector<double> lag_by_segment; // lag of segment i+1 behind segment i, fraction of a cycle
};

class BurstAnalyzer {
 public:
  // channels are [segment][side]: channel 2*s is the left MN of segment s, 2*s+1 the right.
  BurstAnalyzer(int segments, AnalysisParams params = {});
  // Samples must come in time order; values has 2*segments entries.
  void add_sample(double t_s, const double* values);
  OscillationMetrics finish() const;

 private:
  struct Channel;
  int segments_;
  AnalysisParams params_;
  std::vector<Channel> channels_;
};

}  // namespace animat::neural
