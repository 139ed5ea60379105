#include "animat/scenes/loop.hpp"

#include "animat/engine/muscle.hpp"

namespace animat::scenes {

Plant::Plant(std::unique_ptr<engine::Body> b, std::unique_ptr<engine::Mechanics> m)
    : body(std::move(b)),
      mechanics(std::move(m)),
      actuation(engine::Actuation::zero(*body)),
      m_left(body->joints.size(), 0.0),
      m_right(body->joints.size(), 0.0) {}

namespace stages {

void actuate(const Controller& controller, Plant& plant) {
  controller.motor_output(plant.m_left, plant.m_right);
  muscles(plant);
}

void muscles(Plant& plant) {
  engine::muscle_actuation(*plant.body, plant.m_left, plant.m_right, *plant.mechanics, plant.actuation);
}

}  // namespace stages
}  // namespace animat::scenes
