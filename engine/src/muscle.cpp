#include "animat/engine/muscle.hpp"

#include <stdexcept>
#include <string>

namespace animat::engine {

void muscle_actuation(const Body& body, std::span<const double> m_left, std::span<const double> m_right,
                      const Mechanics& mechanics, Actuation& out) {
  const auto nj = body.joints.size();
  if (m_left.size() != nj || m_right.size() != nj)
    throw std::invalid_argument("muscle_actuation: one left and one right MN output per joint (" + std::to_string(nj) +
                                ")");
  out.torque_nm.resize(nj);
  out.stance.resize(body.limbs.size());
  if (mechanics.options().muscles == MuscleScheme::Implicit) {
    // The same law split in two: α(M_L − M_R) explicit, the spring-damper to the step's solve.
    out.stiffness_nm_per_rad.resize(nj);
    out.damping_nms_per_rad.resize(nj);
    for (std::size_t j = 0; j < nj; ++j) {
      const MuscleParams& p = body.muscle(static_cast<int>(j));
      out.torque_nm[j] = muscle_torque(p, m_left[j], m_right[j], 0.0, 0.0);
      out.stiffness_nm_per_rad[j] = muscle_stiffness(p, m_left[j], m_right[j]);
      out.damping_nms_per_rad[j] = p.delta_nms_per_rad;
    }
  } else {
    out.stiffness_nm_per_rad.clear();
    out.damping_nms_per_rad.clear();
    for (std::size_t j = 0; j < nj; ++j) {
      const int ji = static_cast<int>(j);
      out.torque_nm[j] =
          muscle_torque(body.muscle(ji), m_left[j], m_right[j], mechanics.joint_angle(ji), mechanics.joint_rate(ji));
    }
  }
  for (std::size_t k = 0; k < body.limbs.size(); ++k) {
    const auto j = static_cast<std::size_t>(body.limbs[k].joint);
    out.stance[k] = body.feet.pin && limb_stance(m_left[j], m_right[j], body.feet.stance_margin) ? 1 : 0;
  }
}

}  // namespace animat::engine
