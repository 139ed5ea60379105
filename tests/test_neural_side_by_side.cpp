// Networks stepped side by side in one (neural::side_by_side, the SIMD lanes over evaluations):
// every part's units get the bits they get when their network is stepped alone, on every kernel.
#include <gtest/gtest.h>

#include <cstring>
#include <string_view>
#include <vector>

#include "animat/neural/cpg.hpp"
#include "animat/neural/network.hpp"
#include "animat/neural/walking.hpp"

using namespace animat::neural;

namespace {

CpgParams one_segment(double scale) {
  CpgParams p;
  p.segments = 1;
  for (auto& c : p.connections) {
    c.weight *= scale;
    c.rostral_extent = c.caudal_extent = 0;
  }
  p.drive_weight[1] *= scale;
  return p;
}

CpgParams chain_with_edge_cells() {
  CpgParams p;
  p.segments = 12;
  p.edge_cell_segments = {3, 8};
  p.edge_cell_connections = {{UnitType::MN, false, 0.8, 2, 3}, {UnitType::CIN, true, -0.6, 1, 2}};
  return p;
}

// A part: its CPG and its state after the drive, the kick and a stretch of its edge cells.
struct Part {
  Cpg cpg;
  NetworkState state;
};

Part part(Cpg cpg, double drive) {
  NetworkState s = cpg.network().initial_state();
  cpg.apply_drive({drive, 0.1, 5, 0.02}, s);
  cpg.kick_left(s);
  for (int site = 0; site < cpg.edge_cell_sites(); ++site) cpg.set_stretch(site, Side::Left, 0.003 * (site + 1), s);
  return {std::move(cpg), std::move(s)};
}

bool same_bits(const double* a, const double* b, std::size_t n) { return std::memcmp(a, b, n * sizeof(double)) == 0; }

}  // namespace

TEST(SideBySide, EveryPartGetsTheBitsOfItsNetworkAlone) {
  WalkingParams w = WalkingParams::from_swimming(chain_with_edge_cells());
  w.anterior_mn_segments = {2, 4};
  w.posterior_mn_segments = {7, 9};
  constexpr WalkingSegment A = WalkingSegment::Anterior, P = WalkingSegment::Posterior;
  w.connections = {{{A, WalkingCell::EIN}, {A, WalkingCell::Flexor}, false, 2.0},
                   {{A, WalkingCell::CIN}, {A, WalkingCell::Trunk}, true, -1.5},
                   {{A, WalkingCell::EIN}, {P, WalkingCell::LIN}, false, 0.5}};
  const std::string_view best = update_kernel_name();
  for (std::string_view kernel : available_update_kernels()) {
    force_update_kernel(kernel);
    std::vector<Part> parts;
    parts.push_back(part(build_cpg(one_segment(1.0)), 0.4));
    parts.push_back(part(build_cpg(one_segment(0.7)), 0.8));
    parts.push_back(part(build_cpg(chain_with_edge_cells()), 0.5));
    const SalamanderCpg walker = build_salamander_cpg(chain_with_edge_cells(), w);  // explicit synapses
    parts.push_back(part(walker.swimming(), 0.6));
    parts.push_back(part(build_cpg(one_segment(1.3)), 0.6));
    std::vector<const Network*> nets;
    for (const Part& p : parts) nets.push_back(&p.cpg.network());
    const Network all = side_by_side(nets);
    NetworkState s = all.initial_state();
    for (std::size_t k = 0; k < parts.size(); ++k) {
      const NetworkState& p = parts[k].state;
      const auto f = static_cast<std::ptrdiff_t>(first_unit_of_part(nets, k));
      for (auto [from, to] : {std::pair{&p.xi_exc, &s.xi_exc},
                              {&p.xi_inh, &s.xi_inh},
                              {&p.adaptation, &s.adaptation},
                              {&p.output, &s.output},
                              {&p.drive, &s.drive},
                              {&p.external, &s.external}})
        std::copy(from->begin(), from->end(), to->begin() + f);
    }
    ASSERT_EQ(all.unit_count(), first_unit_of_part(nets, parts.size()));
    for (int n = 0; n < 3000; ++n) {
      all.step(s, 0.0005);
      for (Part& p : parts) p.cpg.network().step(p.state, 0.0005);
    }
    for (std::size_t k = 0; k < parts.size(); ++k) {
      const NetworkState& p = parts[k].state;
      const auto f = static_cast<std::size_t>(first_unit_of_part(nets, k));
      const std::size_t n = p.output.size();
      EXPECT_TRUE(same_bits(p.output.data(), s.output.data() + f, n)) << "kernel " << kernel << ", part " << k;
      EXPECT_TRUE(same_bits(p.xi_exc.data(), s.xi_exc.data() + f, n)) << "kernel " << kernel << ", part " << k;
      EXPECT_TRUE(same_bits(p.xi_inh.data(), s.xi_inh.data() + f, n)) << "kernel " << kernel << ", part " << k;
      EXPECT_TRUE(same_bits(p.adaptation.data(), s.adaptation.data() + f, n)) << "kernel " << kernel << ", part " << k;
      double sum = 0.0;
      for (double u : p.output) sum += u;
      EXPECT_GT(sum, 0.0) << "part " << k << " is silent: the comparison would say little";
    }
  }
  force_update_kernel(best);
}
