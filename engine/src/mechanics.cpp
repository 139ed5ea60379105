#include "animat/engine/mechanics.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace animat::engine {
namespace {

// To (−π, π]. Joint angles are almost always in range already, so test before the division.
double wrap_angle(double a) {
  constexpr double pi = std::numbers::pi;
  if (a > pi || a <= -pi) {
    a = std::remainder(a, 2.0 * pi);  // [−π, π]
    if (a <= -pi) a += 2.0 * pi;
  }
  return a;
}

Vec2 rotate(double c, double s, Vec2 r) { return {c * r.x - s * r.y, s * r.x + c * r.y}; }

}  // namespace

const char* to_string(Backend b) { return b == Backend::Ode ? "ode" : "reference"; }
const char* to_string(MuscleScheme m) { return m == MuscleScheme::Explicit ? "explicit" : "implicit"; }

Actuation Actuation::zero(const Body& body) {
  Actuation a;
  a.torque_nm.assign(body.joints.size(), 0.0);
  a.stance.assign(body.limbs.size(), 0);
  return a;
}

Mechanics::Mechanics(const Body& body, const Medium& medium) : body_(body), medium_(medium) {
  validate(medium_);
  const auto n = body_.links.size();
  poses_.resize(n);
  velocities_.resize(n);
  pinned_.assign(body_.limbs.size(), 0);
  pin_points_.assign(body_.limbs.size(), Vec2{});
  forces_.muscle.assign(n, Wrench2{});
  forces_.water.assign(n, Wrench2{});
  forces_.ground.assign(n, Wrench2{});
  forces_.constraint.assign(n, Wrench2{});
  applied_.assign(n, Wrench2{});
  cos_theta_.assign(n, 1.0);
  sin_theta_.assign(n, 0.0);
}

double Mechanics::joint_angle(int joint) const {
  const Joint& j = body_.joints[joint];
  return wrap_angle(j.sign * (poses_[j.link_a].theta_rad - poses_[j.link_b].theta_rad) - j.rest_angle_rad);
}

double Mechanics::joint_rate(int joint) const {
  const Joint& j = body_.joints[joint];
  return j.sign * (velocities_[j.link_a].omega_rad_s - velocities_[j.link_b].omega_rad_s);
}

void Mechanics::joint_angles(std::vector<double>& out) const {
  out.resize(body_.joints.size());
  for (int j = 0; j < body_.joint_count(); ++j) out[j] = joint_angle(j);
}

void Mechanics::joint_rates(std::vector<double>& out) const {
  out.resize(body_.joints.size());
  for (int j = 0; j < body_.joint_count(); ++j) out[j] = joint_rate(j);
}

Vec2 Mechanics::foot_position(int limb) const {
  const int l = body_.limbs[limb].link;
  const Pose2& p = poses_[l];
  const double h = body_.links[l].length_m / 2.0;
  return {p.x_m + h * std::cos(p.theta_rad), p.y_m + h * std::sin(p.theta_rad)};
}

Vec2 Mechanics::centre_of_mass() const {
  Vec2 c;
  double m = 0.0;
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const double mi = body_.links[i].mass_kg;
    c.x += mi * poses_[i].x_m;
    c.y += mi * poses_[i].y_m;
    m += mi;
  }
  return {c.x / m, c.y / m};
}

Vec2 Mechanics::linear_momentum() const {
  Vec2 p;
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    p.x += body_.links[i].mass_kg * velocities_[i].vx_m_s;
    p.y += body_.links[i].mass_kg * velocities_[i].vy_m_s;
  }
  return p;
}

Vec2 Mechanics::centre_of_mass_velocity() const {
  const Vec2 p = linear_momentum();
  const double m = body_.total_mass_kg();
  return {p.x / m, p.y / m};
}

double Mechanics::angular_momentum_z(Vec2 about) const {
  double l = 0.0;
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const Link& k = body_.links[i];
    const double rx = poses_[i].x_m - about.x, ry = poses_[i].y_m - about.y;
    l += k.mass_kg * (rx * velocities_[i].vy_m_s - ry * velocities_[i].vx_m_s) +
         k.inertia_kg_m2 * velocities_[i].omega_rad_s;
  }
  return l;
}

double Mechanics::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const Link& k = body_.links[i];
    const Twist2& v = velocities_[i];
    e += 0.5 * k.mass_kg * (v.vx_m_s * v.vx_m_s + v.vy_m_s * v.vy_m_s) +
         0.5 * k.inertia_kg_m2 * v.omega_rad_s * v.omega_rad_s;
  }
  return e;
}

bool Mechanics::check_actuation(const Actuation& a, double dt_s) {
  if (status_.diverged) return false;
  if (!(std::isfinite(dt_s) && dt_s > 0.0)) {
    throw std::invalid_argument("mechanics: dt_s must be finite and > 0");
  }
  if (a.torque_nm.size() != body_.joints.size() || a.stance.size() != body_.limbs.size()) {
    throw std::invalid_argument("mechanics: actuation needs one torque per joint (" +
                                std::to_string(body_.joints.size()) + ") and one stance flag per limb (" +
                                std::to_string(body_.limbs.size()) + ")");
  }
  const bool spring = !a.stiffness_nm_per_rad.empty() || !a.damping_nms_per_rad.empty();
  if (spring &&
      (a.stiffness_nm_per_rad.size() != body_.joints.size() || a.damping_nms_per_rad.size() != body_.joints.size())) {
    throw std::invalid_argument(
        "mechanics: actuation's implicit spring-damper needs one stiffness and one damping "
        "per joint (" +
        std::to_string(body_.joints.size()) + ") or none");
  }
  for (std::size_t j = 0; j < a.torque_nm.size(); ++j) {
    const bool ok = std::isfinite(a.torque_nm[j]) &&
                    (!spring || (std::isfinite(a.stiffness_nm_per_rad[j]) && a.stiffness_nm_per_rad[j] >= 0.0 &&
                                 std::isfinite(a.damping_nms_per_rad[j]) && a.damping_nms_per_rad[j] >= 0.0));
    if (!ok) {
      std::ostringstream os;
      os << "joint " << j << " torque is not finite (" << a.torque_nm[j] << " N m";
      if (spring)
        os << ", stiffness " << a.stiffness_nm_per_rad[j] << " N m/rad, damping " << a.damping_nms_per_rad[j]
           << " N m s/rad";
      os << ") at t = " << time_s_ << " s";
      status_ = {true, os.str(), time_s_};
      return false;
    }
  }
  return true;
}

void Mechanics::add_implicit_muscle_torque(int joint, double t) {
  const Joint& jt = body_.joints[joint];
  forces_.muscle[jt.link_a].torque_nm += jt.sign * t;
  forces_.muscle[jt.link_b].torque_nm -= jt.sign * t;
}

bool Mechanics::check_state() {
  const double max_v2 = options_.max_speed_m_s * options_.max_speed_m_s;
  bool ok = true;
  for (std::size_t i = 0; i < poses_.size() && ok; ++i) {
    const Pose2& p = poses_[i];
    const Twist2& v = velocities_[i];
    const double v2 = v.vx_m_s * v.vx_m_s + v.vy_m_s * v.vy_m_s;
    // One branch-free test per link on the hot path; NaN fails every comparison.
    ok = std::isfinite(p.x_m + p.y_m + p.theta_rad) && v2 <= max_v2 &&
         std::abs(v.omega_rad_s) <= options_.max_angular_speed_rad_s;
  }
  if (ok) return true;
  std::ostringstream os;
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const Pose2& p = poses_[i];
    const Twist2& v = velocities_[i];
    if (!(std::isfinite(p.x_m) && std::isfinite(p.y_m) && std::isfinite(p.theta_rad) && std::isfinite(v.vx_m_s) &&
          std::isfinite(v.vy_m_s) && std::isfinite(v.omega_rad_s))) {
      os << "link " << i << " state is not finite (NaN or infinite) at t = " << time_s_ << " s";
      status_ = {true, os.str(), time_s_};
      return false;
    }
    const double speed = std::hypot(v.vx_m_s, v.vy_m_s);
    if (speed > options_.max_speed_m_s) {
      os << "link " << i << " speed " << speed << " m/s exceeds " << options_.max_speed_m_s << " m/s at t = " << time_s_
         << " s";
      status_ = {true, os.str(), time_s_};
      return false;
    }
    if (std::abs(v.omega_rad_s) > options_.max_angular_speed_rad_s) {
      os << "link " << i << " angular speed " << std::abs(v.omega_rad_s) << " rad/s exceeds "
         << options_.max_angular_speed_rad_s << " rad/s at t = " << time_s_ << " s";
      status_ = {true, os.str(), time_s_};
      return false;
    }
  }
  os << "state out of range at t = " << time_s_ << " s";
  status_ = {true, os.str(), time_s_};
  return false;
}

void Mechanics::compute_applied_forces(const Actuation& a, bool orientation_cached) {
  for (auto& w : forces_.muscle) w = Wrench2{};
  for (std::size_t j = 0; j < body_.joints.size(); ++j) {
    const Joint& jt = body_.joints[j];
    const double t = jt.sign * a.torque_nm[j];
    forces_.muscle[jt.link_a].torque_nm += t;
    forces_.muscle[jt.link_b].torque_nm -= t;
  }
  if (!orientation_cached) {
    for (std::size_t i = 0; i < poses_.size(); ++i) {
      ::sincos(poses_[i].theta_rad, &sin_theta_[i], &cos_theta_[i]);  // glibc: one call for both
    }
  }
  medium_forces(medium_, body_, {poses_, velocities_, cos_theta_, sin_theta_}, forces_);
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const Wrench2& m = forces_.muscle[i];
    const Wrench2& w = forces_.water[i];
    const Wrench2& g = forces_.ground[i];
    applied_[i] = {m.fx_n + w.fx_n + g.fx_n, m.fy_n + w.fy_n + g.fy_n, m.torque_nm + w.torque_nm + g.torque_nm};
  }
}

std::vector<Pose2> Mechanics::initial_poses(const Body& body, const InitialState& init) {
  const auto nj = body.joints.size();
  if (!init.joint_angles_rad.empty() && init.joint_angles_rad.size() != nj)
    throw std::invalid_argument("mechanics: initial joint_angles_rad needs one angle per joint (" + std::to_string(nj) +
                                "), got " + std::to_string(init.joint_angles_rad.size()));
  std::vector<Pose2> poses(body.links.size());
  std::vector<char> placed(body.links.size(), 0);
  poses[0] = init.head;
  placed[0] = 1;
  // Joints are listed so that one of their links is always placed already (trunk from the head
  // back, then the limbs on their trunk links).
  for (std::size_t j = 0; j < nj; ++j) {
    const Joint& jt = body.joints[j];
    const double angle = init.joint_angles_rad.empty() ? 0.0 : init.joint_angles_rad[j];
    if (!std::isfinite(angle))
      throw std::invalid_argument("mechanics: initial joint_angles_rad[" + std::to_string(j) + "] is not finite");
    const double rel = jt.sign * (angle + jt.rest_angle_rad);  // θ_a − θ_b
    if (!placed[jt.link_a] && !placed[jt.link_b])
      throw std::invalid_argument("mechanics: joint " + std::to_string(j) +
                                  " comes before any joint that reaches it from the head");
    int known = jt.link_b, other = jt.link_a;
    Vec2 r_known = jt.anchor_b_m, r_other = jt.anchor_a_m;
    double theta_other = poses[known].theta_rad + rel;
    if (placed[jt.link_a]) {
      known = jt.link_a;
      other = jt.link_b;
      r_known = jt.anchor_a_m;
      r_other = jt.anchor_b_m;
      theta_other = poses[known].theta_rad - rel;
    }
    const Pose2& pk = poses[known];
    const Vec2 a = rotate(std::cos(pk.theta_rad), std::sin(pk.theta_rad), r_known);
    const Vec2 b = rotate(std::cos(theta_other), std::sin(theta_other), r_other);
    poses[other] = {pk.x_m + a.x - b.x, pk.y_m + a.y - b.y, theta_other};
    placed[other] = 1;
  }
  return poses;
}

std::vector<Twist2> Mechanics::initial_velocities(const Body& body, const InitialState& init) {
  if (!init.link_velocities.empty()) {
    if (init.link_velocities.size() != body.links.size())
      throw std::invalid_argument("mechanics: initial link_velocities needs one twist per link (" +
                                  std::to_string(body.links.size()) + ")");
    return init.link_velocities;
  }
  // A common ω about the head's centre plus a common translation: a rigid motion, which satisfies
  // every joint constraint.
  const std::vector<Pose2> poses = initial_poses(body, init);
  std::vector<Twist2> v(body.links.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double rx = poses[i].x_m - init.head.x_m, ry = poses[i].y_m - init.head.y_m;
    v[i] = {init.velocity.vx_m_s - init.velocity.omega_rad_s * ry,
            init.velocity.vy_m_s + init.velocity.omega_rad_s * rx, init.velocity.omega_rad_s};
  }
  return v;
}

}  // namespace animat::engine
