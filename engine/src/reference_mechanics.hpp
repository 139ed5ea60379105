#pragma once
// Hand-written maximal-coordinate Newton-Euler mechanics (model.md 4.5), internal header.
#include <Eigen/Core>
#include <vector>

#include "animat/engine/mechanics.hpp"

namespace animat::engine::detail {

std::unique_ptr<Mechanics> make_reference_mechanics(const Body& body, const Medium& medium,
                                                    const InitialState& init,
                                                    const MechanicsOptions& options);
std::unique_ptr<Mechanics> make_ode_mechanics(const Body& body, const Medium& medium,
                                              const InitialState& init,
                                              const MechanicsOptions& options);

}  // namespace animat::engine::detail
