#pragma once
// Burst and phase analysis of MN outputs, streamed sample by sample: memory grows with the number
// of bursts, never with the number of samples. A sample touches only a compact detection state per
// channel (docs/performance.md "Memory traffic of an evaluation").
#include <string>
#include <vector>

namespace animat::neural {

struct AnalysisParams {
  double settle_s = 2.0;  // s: ignore samples before this time (numerics [I])
  // s: right after settling, each channel's range (max − min) is measured over this window; the
  // burst thresholds are fixed from it and bursts are detected from the end of the window on.
  // It must cover at least one cycle (0.6 s at the slowest 1.6 Hz).
  double calibration_s = 1.0;
  // A burst starts when a channel rises through min + threshold_fraction·range (the onset time is
  // interpolated between samples) and ends when it falls below
  // min + (threshold_fraction − hysteresis_fraction)·range.
  double threshold_fraction = 0.5;
  double hysteresis_fraction = 0.2;
  // A peak is a local maximum above the burst-end level that stands out by this fraction of the
  // range on both sides; more than one in any cycle means "more than one peak per period".
  double peak_prominence_fraction = 0.1;
  double min_amplitude = 0.05;  // a channel whose range is below this does not oscillate
  double max_period_cv = 0.1;   // periods more irregular than this (std/mean) are "irregular"
  int min_bursts = 3;
  int first_lag_segment = 10;  // 0-based: segments 11..90 in the paper's 1-based counting
  int last_lag_segment = 89;
};

struct OscillationMetrics {
  bool oscillating = false;
  std::string reason;  // why not, when oscillating is false
  double frequency_hz = 0.0;
  double lr_phase = 0.0;  // fraction of a cycle between left and right bursts, 0.5 = antiphase
  // Mean of lag_by_segment[first_lag_segment..last_lag_segment] (clipped to the chain), fraction of
  // a cycle, > 0 for a head-to-tail wave.
  double phase_lag_per_segment = 0.0;
  // Entry i: lag of segment i+1 behind segment i (segments − 1 entries), fraction of a cycle in
  // [−0.5, 0.5), left and right MNs averaged. NaN where either segment has too few bursts.
  std::vector<double> lag_by_segment;
  std::vector<int> bursts_by_channel;  // bursts detected per channel (2·segment + side)
};

// Throws ParameterError naming the field of AnalysisParams ("settle_s", ...) and what is allowed.
void validate(const AnalysisParams& params);

class BurstAnalyzer {
 public:
  // channels are [segment][side]: channel 2*s is the left MN of segment s, 2*s+1 the right.
  // Throws std::invalid_argument on segments < 1, ParameterError on invalid parameters.
  BurstAnalyzer(int segments, AnalysisParams params = {});
  ~BurstAnalyzer();
  BurstAnalyzer(BurstAnalyzer&&) noexcept;
  BurstAnalyzer& operator=(BurstAnalyzer&&) noexcept;
  // Samples must come in strictly increasing time order; values has 2*segments entries.
  void add_sample(double t_s, const double* values);
  OscillationMetrics finish() const;

 private:
  struct Channel;   // calibration range and the burst onsets and peaks found
  struct Detector;  // what every detection sample reads and writes
  int segments_;
  AnalysisParams params_;
  double last_t_ = 0.0;
  bool any_sample_ = false;
  bool detecting_ = false;  // every channel starts detecting at the same sample
  double prev_t_ = 0.0;     // the previous detection sample's time
  std::vector<Channel> channels_;
  std::vector<Detector> detectors_;
};

}  // namespace animat::neural
