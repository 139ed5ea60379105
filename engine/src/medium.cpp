#include "animat/engine/medium.hpp"

#include "animat/engine/mechanics.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "animat/engine/parameter_error.hpp"

namespace animat::engine {
namespace {
// Fields are named relative to Medium; scenes maps them to its keys.
[[noreturn]] void bad(const char* field, double value, const char* allowed) {
  std::ostringstream os;
  os << "= " << value << " is out of range (allowed: " << allowed << ")";
  throw ParameterError("medium", field, os.str());
}

// Quadratic drag on every link, on its velocity relative to the local water, along and across
// the link with its own λ∥, λ⊥ (docs/model-mechanics.md, Media). No drag torque.
void water_drag(const Medium& m, const Body& body, const LinkStates& s, std::vector<Wrench2>& out) {
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    const Link& k = body.links[i];
    const Pose2& p = s.poses[i];
    const Twist2& v = s.velocities[i];
    const Vec2 u = water_velocity(m, p.x_m, p.y_m);
    const double rx = v.vx_m_s - u.x, ry = v.vy_m_s - u.y;
    const double c = s.cos_theta[i], sn = s.sin_theta[i];
    const double v_par = c * rx + sn * ry;    // along the link's local +x
    const double v_perp = -sn * rx + c * ry;  // along its local +y
    const double f_par = -k.lambda_par * v_par * std::abs(v_par);
    const double f_perp = -k.lambda_perp * v_perp * std::abs(v_perp);
    Wrench2 w{};
    w.fx_n = c * f_par - sn * f_perp;  // back to the world frame
    w.fy_n = sn * f_par + c * f_perp;
    out[i] = w;
  }
}

// Smoothed sliding friction on the trunk links, as GroundParams defines it; limbs touch the
// ground through their pinned feet only (docs/model-mechanics.md, Media).
void ground_friction(const Medium& m, const Body& body, const LinkStates& s, std::vector<Wrench2>& out) {
  const double mu_g = m.ground.mu * m.ground.g_m_s2;
  const double vs2 = m.ground.smoothing_speed_m_s * m.ground.smoothing_speed_m_s;
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    const Link& k = body.links[i];
    const Twist2& v = s.velocities[i];
    Wrench2 g{};
    if (k.kind == LinkKind::Trunk) {
      const double scale = -mu_g * k.mass_kg / std::sqrt(v.vx_m_s * v.vx_m_s + v.vy_m_s * v.vy_m_s + vs2);
      g.fx_n = scale * v.vx_m_s;
      g.fy_n = scale * v.vy_m_s;
    }
    out[i] = g;
  }
}

void zero(std::vector<Wrench2>& out) {
  for (auto& w : out) w = Wrench2{};
}

}  // namespace

const char* to_string(MediumKind k) {
  switch (k) {
    case MediumKind::Water:
      return "water";
    case MediumKind::Ground:
      return "ground";
    case MediumKind::Vacuum:
      return "vacuum";
  }
  return "?";
}

Medium water_medium() { return Medium{}; }

Medium ground_medium() {
  Medium m;
  m.kind = MediumKind::Ground;
  return m;
}

Medium vacuum_medium() {
  Medium m;
  m.kind = MediumKind::Vacuum;
  return m;
}

void validate(const Medium& m) {
  const CounterFlow& f = m.water.counter_flow;
  if (!std::isfinite(f.x_start_m)) bad("water.counter_flow.x_start_m", f.x_start_m, "finite");
  if (!(std::isfinite(f.width_m) && f.width_m >= 0.0)) bad("water.counter_flow.width_m", f.width_m, "finite, >= 0");
  if (!(std::isfinite(f.speed_m_s) && f.speed_m_s >= 0.0))
    bad("water.counter_flow.speed_m_s", f.speed_m_s, "finite, >= 0 (flows towards -x)");
  const GroundParams& g = m.ground;
  if (!(std::isfinite(g.mu) && g.mu >= 0.0)) bad("ground.mu", g.mu, "finite, >= 0");
  if (!(std::isfinite(g.g_m_s2) && g.g_m_s2 >= 0.0)) bad("ground.g_m_s2", g.g_m_s2, "finite, >= 0");
  if (!(std::isfinite(g.smoothing_speed_m_s) && g.smoothing_speed_m_s > 0.0))
    bad("ground.smoothing_speed_m_s", g.smoothing_speed_m_s, "finite, > 0");
}

bool pins_feet(const Medium& m) { return m.kind == MediumKind::Ground; }

void medium_forces(const Medium& m, const Body& body, const LinkStates& links, ForceBuckets& out) {
  switch (m.kind) {
    case MediumKind::Water:
      water_drag(m, body, links, out.water);
      zero(out.ground);
      return;
    case MediumKind::Ground:
      zero(out.water);
      ground_friction(m, body, links, out.ground);
      return;
    case MediumKind::Vacuum:
      zero(out.water);
      zero(out.ground);
      return;
  }
}

Vec2 water_velocity(const Medium& m, double x_m, double /*y_m: the band spans all y*/) {
  const CounterFlow& f = m.water.counter_flow;
  if (m.kind == MediumKind::Water && f.enabled && x_m >= f.x_start_m && x_m < f.x_start_m + f.width_m)
    return {-f.speed_m_s, 0.0};
  return {0.0, 0.0};
}

}  // namespace animat::engine
