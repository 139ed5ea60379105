#include "animat/engine/medium.hpp"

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
}  // namespace

const char* to_string(MediumKind k) {
  switch (k) {
    case MediumKind::Water: return "water";
    case MediumKind::Ground: return "ground";
    case MediumKind::Vacuum: return "vacuum";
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
  if (!(std::isfinite(f.width_m) && f.width_m >= 0.0))
    bad("water.counter_flow.width_m", f.width_m, "finite, >= 0");
  if (!(std::isfinite(f.speed_m_s) && f.speed_m_s >= 0.0))
    bad("water.counter_flow.speed_m_s", f.speed_m_s, "finite, >= 0 (flows towards -x)");
  const GroundParams& g = m.ground;
  if (!(std::isfinite(g.mu) && g.mu >= 0.0)) bad("ground.mu", g.mu, "finite, >= 0");
  if (!(std::isfinite(g.g_m_s2) && g.g_m_s2 >= 0.0)) bad("ground.g_m_s2", g.g_m_s2, "finite, >= 0");
  if (!(std::isfinite(g.smoothing_speed_m_s) && g.smoothing_speed_m_s > 0.0))
    bad("ground.smoothing_speed_m_s", g.smoothing_speed_m_s, "finite, > 0");
}

Vec2 water_velocity(const Medium& m, double x_m, double /*y_m: the band spans all y*/) {
  const CounterFlow& f = m.water.counter_flow;
  if (m.kind == MediumKind::Water && f.enabled && x_m >= f.x_start_m && x_m < f.x_start_m + f.width_m)
    return {-f.speed_m_s, 0.0};
  return {0.0, 0.0};
}

}  // namespace animat::engine
