#pragma once
// The stages of one step of the fixed-step loop, as functions over a Controller and a Plant.
// Experiment::step is their composition; the stage benchmark times them through a StageObserver
// on the Experiment's own step; the GA's evaluator calls them in the same order. Per step:
//   sense     Controller::sense        body state at the start of the step → controller inputs
//   neural    Controller::step         the controller's dynamics over dt (Network::step)
//   actuate   Controller::motor_output MN outputs per joint → engine::muscle_actuation: torques,
//                                      stance flags (against the joint state at the step start)
//   mechanics Mechanics::step          one step of the body in its medium
// then the Experiment's record stage. The brainstem drive plan is constant over a run, so it is
// applied once, when the controller is built, not per step.
#include <memory>
#include <vector>

#include "animat/engine/body.hpp"
#include "animat/engine/mechanics.hpp"
#include "animat/scenes/controller.hpp"

namespace animat::scenes {

enum class Stage { Sense, Neural, Actuate, Mechanics, Record };
inline constexpr int kStageCount = 5;

// Told after every stage which one just ended: the stage benchmark's clock. Not for results.
class StageObserver {
 public:
  virtual ~StageObserver() = default;
  virtual void after(Stage stage) = 0;
};

// The body side of a closed loop: the body model, its simulation (which keeps its own copy of
// the body) and the actuation of the step being taken.
struct Plant {
  Plant(std::unique_ptr<engine::Body> body, std::unique_ptr<engine::Mechanics> mechanics);
  std::unique_ptr<engine::Body> body;  // the wiring refers to it: a Plant stays put
  std::unique_ptr<engine::Mechanics> mechanics;
  engine::Actuation actuation;
  std::vector<double> m_left, m_right;  // scratch: the motor command, one per Body joint
};

namespace stages {

inline void sense(Controller& controller, const Plant& plant) { controller.sense(*plant.mechanics); }
// t_s: time at the start of the step.
inline void neural(Controller& controller, double t_s, double dt_s) { controller.step(t_s, dt_s); }
void actuate(const Controller& controller, Plant& plant);
// The second half of "actuate" alone: the motor command already in plant.m_left/m_right through the
// muscle model (a command the caller set instead of the controller's).
void muscles(Plant& plant);
// False once the mechanics has diverged (Mechanics::step).
inline bool mechanics(Plant& plant, double dt_s) { return plant.mechanics->step(plant.actuation, dt_s); }

}  // namespace stages
}  // namespace animat::scenes
