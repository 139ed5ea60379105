#include "animat/neural/analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "animat/neural/parameter_error.hpp"

namespace animat::neural {

// Per-channel streaming state, split by how often it is touched: an evaluation of 100 segments
// feeds 200 channels every step, so the detection state of all of them is reread every step and
// kept small and contiguous (72 bytes a channel, 14 KB for 200); the calibration range and the
// onset and peak lists are touched during calibration or at a burst or a peak only. Memory grows
// with the number of bursts, not of samples.
struct BurstAnalyzer::Channel {
  double cal_min = std::numeric_limits<double>::infinity();
  double cal_max = -std::numeric_limits<double>::infinity();
  std::vector<double> onsets;
  std::vector<double> peaks;
};

struct BurstAnalyzer::Detector {
  double on = 0.0, off = 0.0, prominence = 0.0;
  double det_min = std::numeric_limits<double>::infinity();
  double det_max = -std::numeric_limits<double>::infinity();
  double prev_v = 0.0;
  // Prominence peak detector: alternately looks for a maximum and a minimum.
  double ext_v = 0.0, ext_t = 0.0;
  bool above = false;
  bool seeking_max = true;
  // The peak detector looks for a maximum (max) or a minimum from the extremum v, seen at t_s.
  void seek(bool max, double v, double t_s) {
    seeking_max = max;
    ext_v = v;
    ext_t = t_s;
  }
  // Every detection sample: the detection range so far and the previous value.
  void record(double v) {
    det_min = std::min(det_min, v);
    det_max = std::max(det_max, v);
    prev_v = v;
  }
};

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("analysis." + what);
}

double wrap_half(double x) {  // into [−0.5, 0.5)
  return x - std::floor(x + 0.5);
}

struct Circular {
  double s = 0.0, c = 0.0;
  int n = 0;
  void add(double phase) {
    s += std::sin(2.0 * std::numbers::pi * phase);
    c += std::cos(2.0 * std::numbers::pi * phase);
    ++n;
  }
  double mean() const { return n == 0 ? kNaN : std::atan2(s, c) / (2.0 * std::numbers::pi); }  // (−0.5, 0.5]
};

std::string channel_name(int ch) {
  return "MN/" + std::string(ch % 2 == 0 ? "left" : "right") + " of segment " + std::to_string(ch / 2);
}
}  // namespace

void validate(const AnalysisParams& params) {
  auto require = [](bool ok, const char* field, const char* problem) {
    if (!ok) throw ParameterError("analysis", field, problem);
  };
  require(std::isfinite(params.settle_s) && params.settle_s >= 0.0, "settle_s", "must be >= 0 s");
  require(std::isfinite(params.calibration_s) && params.calibration_s > 0.0, "calibration_s", "must be > 0 s");
  require(params.threshold_fraction > 0.0 && params.threshold_fraction < 1.0, "threshold_fraction",
          "must be in (0, 1)");
  require(params.hysteresis_fraction >= 0.0 && params.hysteresis_fraction < params.threshold_fraction,
          "hysteresis_fraction", "must be in [0, threshold_fraction)");
  require(params.peak_prominence_fraction > 0.0 && params.peak_prominence_fraction < 1.0, "peak_prominence_fraction",
          "must be in (0, 1)");
  require(params.min_amplitude >= 0.0, "min_amplitude", "must be >= 0");
  require(params.max_period_cv > 0.0, "max_period_cv", "must be > 0");
  require(params.min_bursts >= 2, "min_bursts", "must be >= 2");
  require(params.first_lag_segment >= 0 && params.first_lag_segment <= params.last_lag_segment, "first_lag_segment",
          "must be in [0, last_lag_segment]");
}

BurstAnalyzer::BurstAnalyzer(int segments, AnalysisParams params) : segments_(segments), params_(params) {
  require(segments >= 1, "segments must be >= 1");
  validate(params_);
  channels_.resize(static_cast<std::size_t>(2 * segments));
  detectors_.resize(static_cast<std::size_t>(2 * segments));
}

BurstAnalyzer::~BurstAnalyzer() = default;
BurstAnalyzer::BurstAnalyzer(BurstAnalyzer&&) noexcept = default;
BurstAnalyzer& BurstAnalyzer::operator=(BurstAnalyzer&&) noexcept = default;

void BurstAnalyzer::add_sample(double t_s, const double* values) {
  if (any_sample_ && !(t_s > last_t_)) throw std::invalid_argument("BurstAnalyzer: sample times must increase");
  any_sample_ = true;
  last_t_ = t_s;
  if (t_s < params_.settle_s) return;
  if (t_s < params_.settle_s + params_.calibration_s) {
    for (std::size_t k = 0; k < channels_.size(); ++k) {
      Channel& c = channels_[k];
      c.cal_min = std::min(c.cal_min, values[k]);
      c.cal_max = std::max(c.cal_max, values[k]);
    }
    return;
  }
  if (!detecting_) {
    // Thresholds are fixed once, from the calibration range; a channel that started in mid-burst
    // does not count that burst (its onset was not seen).
    detecting_ = true;
    for (std::size_t k = 0; k < channels_.size(); ++k) {
      const Channel& c = channels_[k];
      Detector& d = detectors_[k];
      const double v = values[k];
      const double lo = std::isfinite(c.cal_min) ? c.cal_min : v;
      const double range = std::isfinite(c.cal_max) ? c.cal_max - lo : 0.0;
      d.on = lo + params_.threshold_fraction * range;
      d.off = lo + (params_.threshold_fraction - params_.hysteresis_fraction) * range;
      d.prominence = params_.peak_prominence_fraction * range;
      d.above = v >= d.on;
      d.seek(true, v, t_s);
      d.record(v);
    }
    prev_t_ = t_s;
    return;
  }
  for (std::size_t k = 0; k < detectors_.size(); ++k) {
    Detector& d = detectors_[k];
    const double v = values[k];
    if (!d.above && v >= d.on) {
      const double frac = (d.on - d.prev_v) / (v - d.prev_v);
      channels_[k].onsets.push_back(prev_t_ + frac * (t_s - prev_t_));
      d.above = true;
    } else if (d.above && v < d.off) {
      d.above = false;
    }
    if (d.seeking_max) {
      if (v > d.ext_v) {
        d.seek(true, v, t_s);
      } else if (v < d.ext_v - d.prominence) {
        if (d.ext_v >= d.off) channels_[k].peaks.push_back(d.ext_t);
        d.seek(false, v, t_s);
      }
    } else if (v < d.ext_v) {
      d.seek(false, v, t_s);
    } else if (v > d.ext_v + d.prominence) {
      d.seek(true, v, t_s);
    }
    d.record(v);
  }
  prev_t_ = t_s;
}

OscillationMetrics BurstAnalyzer::finish() const {
  OscillationMetrics m;
  const int nch = 2 * segments_;
  std::string failure;
  auto fail = [&](const std::string& why) {
    if (failure.empty()) failure = why;
  };

  // Per-channel regularity.
  std::vector<double> mean_period(static_cast<std::size_t>(nch), kNaN);
  double freq_sum = 0.0;
  int freq_n = 0;
  for (int ch = 0; ch < nch; ++ch) {
    const Channel& c = channels_[ch];
    const Detector& d = detectors_[ch];
    const int bursts = static_cast<int>(c.onsets.size());
    m.bursts_by_channel.push_back(bursts);
    const double amplitude = d.det_max - d.det_min;
    if (!(amplitude >= params_.min_amplitude) || !(c.cal_max - c.cal_min >= params_.min_amplitude)) {
      fail("no bursts: " + channel_name(ch) + " has a range of " +
           std::to_string(std::isfinite(amplitude) ? amplitude : 0.0) + " (< min_amplitude " +
           std::to_string(params_.min_amplitude) + ")");
      continue;
    }
    if (bursts < params_.min_bursts) {
      fail("no bursts: " + channel_name(ch) + " has " + std::to_string(bursts) + " bursts (needs " +
           std::to_string(params_.min_bursts) + ")");
      if (bursts < 2) continue;
    }
    double sum = 0.0, sum2 = 0.0;
    const int np = bursts - 1;
    for (int k = 0; k < np; ++k) {
      const double p = c.onsets[k + 1] - c.onsets[k];
      sum += p;
      sum2 += p * p;
    }
    const double mean = sum / np;
    const double var = std::max(0.0, sum2 / np - mean * mean);
    const double cv = std::sqrt(var) / mean;
    mean_period[ch] = mean;
    freq_sum += 1.0 / mean;
    ++freq_n;
    if (cv > params_.max_period_cv) {
      fail("irregular periods: " + channel_name(ch) + " has a period CV of " + std::to_string(cv) + " (> " +
           std::to_string(params_.max_period_cv) + ")");
    }
    // Peaks per cycle: count peak times in each [onset_k, onset_k+1).
    std::size_t p = 0;
    for (int k = 0; k < np; ++k) {
      while (p < c.peaks.size() && c.peaks[p] < c.onsets[k]) ++p;
      int count = 0;
      while (p < c.peaks.size() && c.peaks[p] < c.onsets[k + 1]) {
        ++count;
        ++p;
      }
      if (count > 1) {
        fail("more than one peak per period: " + channel_name(ch) + " has " + std::to_string(count) +
             " peaks in its cycle starting at t = " + std::to_string(c.onsets[k]) + " s");
        break;
      }
    }
  }
  m.frequency_hz = freq_n > 0 ? freq_sum / freq_n : 0.0;

  // Phase of the onsets of channel b relative to those of channel a, in cycles of a: for each
  // cycle [a_k, a_k+1) of a, the onset of b nearest to a_k + centre·period.
  auto relative_phase = [&](int a, int b, double centre, Circular& acc) {
    const auto& oa = channels_[a].onsets;
    const auto& ob = channels_[b].onsets;
    if (oa.size() < 2 || ob.empty()) return;
    for (std::size_t k = 0; k + 1 < oa.size(); ++k) {
      const double period = oa[k + 1] - oa[k];
      const double target = oa[k] + centre * period;
      auto it = std::lower_bound(ob.begin(), ob.end(), target);
      double best = kNaN;
      if (it != ob.end()) best = *it;
      if (it != ob.begin() && (std::isnan(best) || target - *(it - 1) < best - target)) best = *(it - 1);
      const double d = (best - oa[k]) / period;
      if (std::abs(d - centre) <= 0.5) acc.add(d);
    }
  };

  Circular lr;
  for (int s = 0; s < segments_; ++s) relative_phase(2 * s, 2 * s + 1, 0.5, lr);
  const double lr_mean = lr.mean();
  m.lr_phase = std::isnan(lr_mean) ? kNaN : lr_mean - std::floor(lr_mean);  // [0, 1)

  double lag_sum = 0.0;
  int lag_n = 0;
  const int last = std::min(params_.last_lag_segment, segments_ - 2);
  for (int s = 0; s + 1 < segments_; ++s) {
    Circular acc;
    bool ok = true;
    for (int side = 0; side < 2; ++side) {
      const int a = 2 * s + side, b = 2 * (s + 1) + side;
      if (channels_[a].onsets.size() < 2 || channels_[b].onsets.size() < 2) ok = false;
      relative_phase(a, b, 0.0, acc);
    }
    const double lag = ok ? wrap_half(acc.mean()) : kNaN;
    m.lag_by_segment.push_back(lag);
    if (s >= params_.first_lag_segment && s <= last && !std::isnan(lag)) {
      lag_sum += lag;
      ++lag_n;
    }
  }
  m.phase_lag_per_segment = lag_n > 0 ? lag_sum / lag_n : (segments_ > 1 ? kNaN : 0.0);

  m.oscillating = failure.empty();
  m.reason = failure;
  return m;
}

}  // namespace animat::neural
