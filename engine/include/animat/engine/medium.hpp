#pragma once
// The medium the body moves in: water (drag, with an optional counter-flow band, the "speed
// barrier" of paper §3.3) or ground (sliding friction on the trunk, pinned feet). Vacuum has no
// environment force at all and exists for the physics tests.
#include "animat/engine/body.hpp"

namespace animat::engine {

enum class MediumKind { Water, Ground, Vacuum };
const char* to_string(MediumKind);

// Inside x_start_m ≤ x < x_start_m + width_m the water flows at speed_m_s towards −x, against the
// swimming direction (+x). Outside it, and everywhere when disabled, the water is still.
struct CounterFlow {
  bool enabled = false;
  double x_start_m = 0.0;  // m, world x of the band's upstream (−x) edge
  double width_m = 0.150;  // m, paper §3.3 [E]: 150 mm, half the lamprey's length
  double speed_m_s = 0.0;  // m/s, ≥ 0; paper §3.3 [P]: XX % above the swimming speed
};

struct WaterParams {
  CounterFlow counter_flow;
};

struct GroundParams {
  double mu = 0.5;       // sliding friction coefficient, paper App. A / 9.4 [I] (0.3-1.0)
  double g_m_s2 = 9.81;  // m/s², paper App. A [I]
  // Friction is F = −μ g m v/√(|v|² + v_s²): full μ g m above v_s, linear through zero below so it
  // does not chatter. Explicit stepping stays stable while v_s > μ g dt / 2 (1.2 mm/s at μ = 0.5,
  // dt = 0.5 ms). [I]
  double smoothing_speed_m_s = 0.005;
};

struct Medium {
  MediumKind kind = MediumKind::Water;
  WaterParams water;
  GroundParams ground;
};

Medium water_medium();
Medium ground_medium();
Medium vacuum_medium();

// Throws ParameterError naming the field relative to Medium ("ground.mu", ...) and its allowed range.
void validate(const Medium& medium);

// Whether a limb in stance is pinned to the world at its foot in this medium (ground only;
// in water and vacuum stance is ignored).
bool pins_feet(const Medium& medium);

// The one definition of the water's velocity field (m/s) at world point (x, y) in m.
Vec2 water_velocity(const Medium& medium, double x_m, double y_m);

}  // namespace animat::engine
