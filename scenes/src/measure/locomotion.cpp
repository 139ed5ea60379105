#include "animat/scenes/locomotion.hpp"

#include <algorithm>
#include <cmath>

namespace animat::scenes {

double LocomotionTracker::body_heading(const engine::Mechanics& m) {
  // Link headings are continuous (never wrapped), so a mass-weighted mean relative to the head
  // stays continuous too: bends are far below π between links.
  const auto& body = m.body();
  const double ref = m.link_pose(0).theta_rad;
  double sum = 0.0, mass = 0.0;
  for (int i = 0; i < body.trunk_link_count; ++i) {
    sum += body.links[i].mass_kg * (m.link_pose(i).theta_rad - ref);
    mass += body.links[i].mass_kg;
  }
  return ref + sum / mass;
}

void LocomotionTracker::add_sample(double t_s, const engine::Mechanics& m) {
  const double heading = body_heading(m);
  const engine::Vec2 com = m.centre_of_mass();
  if (!started_) {
    started_ = true;
    heading0_ = heading;
  }
  heading_ = heading;
  if (t_s + 1e-12 < settle_s_) return;

  const auto& body = m.body();
  const auto tip = [&](int link, double sign) {
    const auto& p = m.link_pose(link);
    const double half = 0.5 * body.links[link].length_m * sign;
    return engine::Vec2{p.x_m + half * std::cos(p.theta_rad), p.y_m + half * std::sin(p.theta_rad)};
  };
  const engine::Vec2 head = tip(0, +1.0);
  const engine::Vec2 tail = tip(body.trunk_link_count - 1, -1.0);
  // Lateral = across the body heading, positive to the left.
  const double nx = -std::sin(heading), ny = std::cos(heading);
  const double head_lat = (head.x - com.x) * nx + (head.y - com.y) * ny;
  const double tail_lat = (tail.x - com.x) * nx + (tail.y - com.y) * ny;

  if (!settled_) {
    settled_ = true;
    t_settle_ = t_s;
    com_settle_ = com;
    head_min_ = head_max_ = head_lat;
    tail_min_ = tail_max_ = tail_lat;
  } else {
    path_ += std::hypot(com.x - com_last_.x, com.y - com_last_.y);
    head_min_ = std::min(head_min_, head_lat);
    head_max_ = std::max(head_max_, head_lat);
    tail_min_ = std::min(tail_min_, tail_lat);
    tail_max_ = std::max(tail_max_, tail_lat);
  }
  com_last_ = com;
  t_last_ = t_s;
}

std::optional<LocomotionMetrics> LocomotionTracker::finish() const {
  if (!settled_ || t_last_ <= t_settle_) return std::nullopt;
  LocomotionMetrics out;
  const double dt = t_last_ - t_settle_;
  const double dx = com_last_.x - com_settle_.x, dy = com_last_.y - com_settle_.y;
  const double along = dx * std::cos(heading_) + dy * std::sin(heading_);
  out.speed_m_s = std::copysign(std::hypot(dx, dy), along) / dt;
  out.path_speed_m_s = path_ / dt;
  out.heading_change_rad = heading_ - heading0_;
  out.head_amplitude_m = 0.5 * (head_max_ - head_min_);
  out.tail_amplitude_m = 0.5 * (tail_max_ - tail_min_);
  out.com_start_x_m = com_settle_.x;
  out.com_start_y_m = com_settle_.y;
  out.com_end_x_m = com_last_.x;
  out.com_end_y_m = com_last_.y;
  return out;
}

}  // namespace animat::scenes
