// The default of walking.connections (scene.hpp, WalkingSceneParams): a controller chosen by hand
// so that the salamander scenes step before any evolution.
#include <vector>

#include "animat/neural/walking.hpp"
#include "animat/scenes/scene.hpp"

namespace animat::scenes {

using neural::WalkingCell;
using neural::WalkingConnection;
using neural::WalkingSegment;

std::vector<WalkingConnection> WalkingSceneParams::hand_picked_walking_connections() {
  // Chosen by hand for stepping under the stance rule, not evolved (docs/model-neural.md).
  // Weights are within the gene ranges ([-5, 0] inhibitory, [0, 10] excitatory).
  std::vector<WalkingConnection> c;
  for (WalkingSegment s : neural::kWalkingSegments) {
    c.push_back({{s, WalkingCell::EIN}, {s, WalkingCell::Flexor}, false, 1.0});
    c.push_back({{s, WalkingCell::EIN}, {s, WalkingCell::Extensor}, true, 1.0});
    // A tonic flexor bias: stance overlaps at the switch of the diagonals (duty factor > 0.5).
    c.push_back({{WalkingSegment::Anterior, WalkingCell::Brainstem}, {s, WalkingCell::Flexor}, false, 1.0});
    c.push_back({{s, WalkingCell::EIN}, {s, WalkingCell::Trunk}, false, 1.0});
    c.push_back({{s, WalkingCell::CIN}, {s, WalkingCell::Trunk}, true, -2.0});
  }
  // Fore and hind in antiphase: each oscillator's EIN excites the other's contralateral EIN.
  c.push_back({{WalkingSegment::Anterior, WalkingCell::EIN}, {WalkingSegment::Posterior, WalkingCell::EIN}, true, 1.0});
  c.push_back({{WalkingSegment::Posterior, WalkingCell::EIN}, {WalkingSegment::Anterior, WalkingCell::EIN}, true, 1.0});
  return c;
}

}  // namespace animat::scenes
