#pragma once
// The muscle stage (paper App. A, 4.4) as pure functions of MN outputs and joint state.
#include <span>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"

namespace animat::engine {

// T = α(M_L − M_R) − β(M_L + M_R + γ)Δφ − δ dΔφ/dt, N·m. β and δ restore towards the rest
// angle; α bends the joint towards the more active side (T > 0 increases the joint angle, which
// is "bent to the left" for trunk joints). For limbs M_L is the flexor, M_R the extensor; T > 0
// swings the limb backwards. Δφ is the joint angle as Mechanics reports it (already relative to
// the rest angle).
inline double muscle_torque(const MuscleParams& p, double m_left, double m_right, double angle_rad, double rate_rad_s) {
  return p.alpha_nm * (m_left - m_right) - p.beta_nm_per_rad * (m_left + m_right + p.gamma) * angle_rad -
         p.delta_nms_per_rad * rate_rad_s;
}

// The joint stiffness β(M_L + M_R + γ) of that law, N·m/rad. MN outputs are ≥ 0 and γ ≥ 0, but a
// hand-built Body may break that; the implicit scheme needs k ≥ 0, so it is clamped there.
inline double muscle_stiffness(const MuscleParams& p, double m_left, double m_right) {
  const double k = p.beta_nm_per_rad * (m_left + m_right + p.gamma);
  return k > 0.0 ? k : 0.0;
}

// paper App. A [E]: a limb is on the ground (stance) when its flexor MN output exceeds its
// extensor's.
// `margin` (≥ 0, FeetParams::stance_margin) is 0 in the paper's rule.
inline bool limb_stance(double flexor, double extensor, double margin = 0.0) { return flexor > extensor + margin; }

}  // namespace animat::engine

namespace animat::engine {

// The whole muscle stage of one step: torques of every joint from the MN outputs and the current
// joint state, and the stance flag of every limb. m_left/m_right: one per Body joint (trunk joints:
// left/right MN; limb joints: flexor/extensor MN). `out` is resized as needed (no allocation once
// sized). With MechanicsOptions::muscles Implicit the spring-damper goes to Actuation's
// stiffness/damping and torque_nm holds α(M_L − M_R) only.
void muscle_actuation(const Body& body, std::span<const double> m_left, std::span<const double> m_right,
                      const Mechanics& mechanics, Actuation& out);

}  // namespace animat::engine
