#pragma once
// The plain implementation of Ekeberg 1993 that the optimised Network::step is checked against:
// every synapse of Network::expanded_synapses() (bands already divided by their source count),
// one multiply-add each, std::exp, forward Euler in the order documented on Network::step.
// Deliberately naive; header-only so the benchmark can time it in the same binary.
#include <cmath>
#include <cstddef>
#include <vector>

#include "animat/neural/network.hpp"

namespace animat::test {

class ReferenceNetwork {
 public:
  explicit ReferenceNetwork(const neural::Network& net) : synapses_(net.expanded_synapses()) {
    const int n = net.unit_count();
    for (int i = 0; i < n; ++i) {
      params_.push_back(net.params(i));
      drive_weight_.push_back(net.drive_weight(i));
    }
    exc_.assign(static_cast<std::size_t>(n), 0.0);
    inh_.assign(static_cast<std::size_t>(n), 0.0);
  }

  std::size_t synapse_count() const { return synapses_.size(); }

  // Same state layout as the optimised network (its workspace is not used).
  void step(neural::NetworkState& s, double dt) {
    const std::size_t n = params_.size();
    for (std::size_t i = 0; i < n; ++i) {
      exc_[i] = drive_weight_[i] * s.drive[i] + s.external[i];
      inh_[i] = 0.0;
    }
    for (const auto& syn : synapses_) {
      const double x = s.output[syn.source_unit];
      if (syn.weight >= 0.0) {
        exc_[syn.target_unit] += syn.weight * x;
      } else {
        inh_[syn.target_unit] += -syn.weight * x;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const neural::UnitParams& p = params_[i];
      s.xi_exc[i] += dt / p.tau_d_s * (exc_[i] - s.xi_exc[i]);
      s.xi_inh[i] += dt / p.tau_d_s * (inh_[i] - s.xi_inh[i]);
      s.adaptation[i] += dt / p.tau_a_s * (s.output[i] - s.adaptation[i]);
      const double u =
          1.0 - std::exp((p.threshold - s.xi_exc[i]) * p.gain) - s.xi_inh[i] - p.adaptation * s.adaptation[i];
      s.output[i] = u > 0.0 ? u : 0.0;
    }
  }

 private:
  std::vector<neural::Synapse> synapses_;
  std::vector<neural::UnitParams> params_;
  std::vector<double> drive_weight_;
  std::vector<double> exc_, inh_;
};

}  // namespace animat::test
