#include "animat/engine/muscle.hpp"

#include <stdexcept>
#include <string>

namespace animat::engine {

void muscle_actuation(const Body& body, std::span<const double> m_left,
                      std::span<const double> m_right, const Mechanics& mechanics, Actuation& out) {
  const auto nj = body.joints.size();
  if (m_left.size() != nj || m_right.size() != nj)
    throw std::invalid_argument("muscle_actuation: one left and one right MN output per joint (" +
                                std::to_string(nj) + ")");
  out.torque_nm.resize(nj);
  out.stance.resize(body.limbs.size());
  for (std::size_t j = 0; j < nj; ++j) {
    const int ji = static_cast<int>(j);
    out.torque_nm[j] = muscle_torque(body.muscle(ji), m_left[j], m_right[j],
                                     mechanics.joint_angle(ji), mechanics.joint_rate(ji));
  }
  for (std::size_t k = 0; k < body.limbs.size(); ++k) {
    const auto j = static_cast<std::size_t>(body.limbs[k].joint);
    out.stance[k] = body.feet.pin && limb_stance(m_left[j], m_right[j], body.feet.stance_margin) ? 1 : 0;
  }
}

}  // namespace animat::engine
