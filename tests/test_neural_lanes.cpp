// One-segment networks stepped together in vector lanes (neural::LaneNetworks, the SIMD lanes over
// the evaluations of stage (a)): every lane's units get the bits they get when their network is
// stepped alone, whatever the other lanes hold and however many there are, on every kernel.
#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <string_view>
#include <vector>

#include "animat/neural/cpg.hpp"
#include "animat/neural/network.hpp"

using namespace animat::neural;

namespace {

// Ekeberg's segment with connection c dropped when bit c of `drop` is set, every weight scaled,
// one sign flipped when `flip`, and other drive weights: networks whose bands differ in number,
// order of signs and weight, as the GA's genomes do.
CpgParams one_segment(unsigned drop, double scale, bool flip) {
  CpgParams p;
  p.segments = 1;
  std::vector<SegmentConnection> kept;
  for (std::size_t c = 0; c < p.connections.size(); ++c) {
    if (drop & (1u << c)) continue;
    SegmentConnection x = p.connections[c];
    x.weight *= scale;
    x.rostral_extent = x.caudal_extent = 0;
    kept.push_back(x);
  }
  if (flip && !kept.empty()) kept.front().weight = -kept.front().weight;
  p.connections = kept;
  p.drive_weight[0] *= scale;
  p.drive_weight[2] /= scale;
  return p;
}

struct Alone {
  Cpg cpg;
  NetworkState state;
};

Alone alone(const CpgParams& p, double drive) {
  Cpg cpg = build_cpg(p);
  NetworkState s = cpg.network().initial_state();
  cpg.apply_drive({drive, 0.1, 5, 0.02}, s);
  cpg.kick_left(s);
  return {std::move(cpg), std::move(s)};
}

bool same_bits(const UnitArray& a, const UnitArray& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST(LaneNetworks, EveryLaneGetsTheBitsOfItsNetworkAlone) {
  const std::string_view best = update_kernel_name();
  for (std::string_view kernel : available_update_kernels()) {
    force_update_kernel(kernel);
    for (int lanes : {1, 3, 8, 9}) {
      std::vector<Alone> nets;
      for (int k = 0; k < lanes; ++k)
        nets.push_back(
            alone(one_segment(0x25u * static_cast<unsigned>(k) % 64u, 0.6 + 0.1 * k, k % 2 == 1), 0.3 + 0.07 * k));
      std::vector<const Network*> parts;
      for (const Alone& a : nets) parts.push_back(&a.cpg.network());
      const LaneNetworks together(parts);
      ASSERT_EQ(together.lanes(), lanes);
      ASSERT_EQ(together.stride() % 8, 0);
      NetworkState s = together.initial_state();
      for (int k = 0; k < lanes; ++k) together.set_lane(s, k, nets[static_cast<std::size_t>(k)].state);
      for (int n = 0; n < 3000; ++n) {
        together.step(s, 0.0005);
        for (Alone& a : nets) a.cpg.network().step(a.state, 0.0005);
      }
      int oscillating = 0;
      for (int k = 0; k < lanes; ++k) {
        const NetworkState& a = nets[static_cast<std::size_t>(k)].state;
        const NetworkState l = together.lane_state(s, k);
        EXPECT_TRUE(same_bits(a.output, l.output)) << "kernel " << kernel << ", " << lanes << " lanes, lane " << k;
        EXPECT_TRUE(same_bits(a.xi_exc, l.xi_exc)) << "kernel " << kernel << ", " << lanes << " lanes, lane " << k;
        EXPECT_TRUE(same_bits(a.xi_inh, l.xi_inh)) << "kernel " << kernel << ", " << lanes << " lanes, lane " << k;
        EXPECT_TRUE(same_bits(a.adaptation, l.adaptation))
            << "kernel " << kernel << ", " << lanes << " lanes, lane " << k;
        for (int i = 0; i < together.units_per_lane(); ++i)
          EXPECT_EQ(s.output[static_cast<std::size_t>(together.unit(k, i))], a.output[static_cast<std::size_t>(i)]);
        double sum = 0.0;
        for (double x : a.output) sum += x;
        oscillating += sum > 0.0 ? 1 : 0;
      }
      EXPECT_GE(oscillating, (lanes + 1) / 2) << "most lanes silent: the comparison would say little";
    }
  }
  force_update_kernel(best);
}

TEST(LaneNetworks, RefusesWhatItCannotStepAsLanes) {
  const Cpg seg = build_cpg(one_segment(0, 1.0, false));
  CpgParams two = one_segment(0, 1.0, false);
  two.segments = 2;
  const Cpg chain = build_cpg(two);
  const std::vector<const Network*> mixed{&seg.network(), &chain.network()};
  EXPECT_THROW(LaneNetworks{mixed}, std::invalid_argument);
  const std::vector<const Network*> chains{&chain.network()};
  EXPECT_THROW(LaneNetworks{chains}, std::invalid_argument);
  EXPECT_THROW(LaneNetworks{std::span<const Network* const>{}}, std::invalid_argument);
  const std::vector<const Network*> one{&seg.network()};
  const LaneNetworks lanes(one);
  NetworkState s = lanes.initial_state();
  EXPECT_THROW(lanes.step(s, 0.0), std::invalid_argument);
  NetworkState foreign = seg.network().initial_state();
  EXPECT_THROW(lanes.step(foreign, 0.0005), std::invalid_argument);
}
