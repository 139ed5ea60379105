#pragma once
// Locomotion metrics of a closed-loop run, accumulated sample by sample (memory is constant):
// forward speed of the centre of mass, heading change, lateral amplitude of head and tail.
#include <optional>

#include "animat/engine/mechanics.hpp"

namespace animat::scenes {

struct LocomotionMetrics {
  // Mean speed of the centre of mass over [settle_s, end]: net displacement / time, m/s, signed
  // > 0 when the displacement points the way the head points (head first), < 0 when backwards.
  double speed_m_s = 0.0;
  // Path length of the centre of mass over the same window / time (sampled at the trace
  // interval), m/s. Equals |speed_m_s| for straight swimming; larger when the body turns.
  double path_speed_m_s = 0.0;
  // Body heading (mass-weighted circular mean of the trunk links' headings) at the end minus at
  // t = 0, rad; > 0 turned left (counter-clockwise seen from above).
  double heading_change_rad = 0.0;
  // Half the peak-to-peak lateral excursion of the head tip and the tail tip relative to the
  // centre of mass, across the body heading, over [settle_s, end], m.
  double head_amplitude_m = 0.0;
  double tail_amplitude_m = 0.0;
  double com_start_x_m = 0.0, com_start_y_m = 0.0;  // at settle_s
  double com_end_x_m = 0.0, com_end_y_m = 0.0;      // at the end
};

class LocomotionTracker {
 public:
  explicit LocomotionTracker(double settle_s) : settle_s_(settle_s) {}
  // Call at t = 0 and then at regular intervals, in time order.
  void add_sample(double t_s, const engine::Mechanics& mechanics);
  // Metrics so far; nullopt when no sample after settle_s was seen.
  std::optional<LocomotionMetrics> finish() const;

  // The trunk's heading as defined above; exposed for tests.
  static double body_heading(const engine::Mechanics& mechanics);
  // body_heading at the latest sample, rad (0 before the first).
  double heading_rad() const { return heading_; }

 private:
  double settle_s_;
  bool started_ = false;
  bool settled_ = false;
  double heading0_ = 0.0, heading_ = 0.0;
  double t_settle_ = 0.0, t_last_ = 0.0;
  engine::Vec2 com_settle_, com_last_;
  double path_ = 0.0;
  double head_min_ = 0.0, head_max_ = 0.0, tail_min_ = 0.0, tail_max_ = 0.0;
};

}  // namespace animat::scenes
