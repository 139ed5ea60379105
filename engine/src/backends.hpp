#pragma once
// The two backends behind make_mechanics (internal header).
#include <vector>

#include "animat/engine/mechanics.hpp"

namespace animat::engine::detail {

std::unique_ptr<Mechanics> make_reference_mechanics(const Body& body, const Medium& medium, const InitialState& init,
                                                    const MechanicsOptions& options);
std::unique_ptr<Mechanics> make_ode_mechanics(const Body& body, const Medium& medium, const InitialState& init,
                                              const MechanicsOptions& options);

}  // namespace animat::engine::detail
