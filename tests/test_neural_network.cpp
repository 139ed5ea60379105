// Network model/state: builder validation, band semantics, and the optimised step against the
// plain reference (tests/support/reference_network.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <algorithm>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "animat/neural/cpg.hpp"
#include "animat/neural/network.hpp"
#include "reference_network.hpp"

using namespace animat::neural;

namespace {

std::map<std::pair<int, int>, double> synapse_map(const std::vector<Synapse>& syn) {
  std::map<std::pair<int, int>, double> m;
  for (const auto& s : syn) m[{s.source_unit, s.target_unit}] += s.weight;
  return m;
}

template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// The chain of the closed loop: 100 segments, one edge-cell pair at each of the 9 trunk joints
// (segments 10·j − 1), edge cells reaching every segmental type ipsi- and contralaterally.
CpgParams chain_with_edge_cells() {
  CpgParams p;
  for (int j = 1; j <= 9; ++j) p.edge_cell_segments.push_back(10 * j - 1);
  p.edge_cell_connections = {
      {UnitType::EIN, false, 0.5, 5, 5},
      {UnitType::MN, false, 0.8, 5, 5},
      {UnitType::CIN, true, -0.6, 5, 5},
      {UnitType::LIN, true, -0.4, 3, 7},
  };
  return p;
}

// Drives a CPG for `steps` steps with time-varying stretch so the edge cells take part.
template <class StepFn>
void drive_run(const Cpg& cpg, NetworkState& s, int steps, StepFn step) {
  const double dt = 0.0005;
  for (int n = 0; n < steps; ++n) {
    for (int site = 0; site < cpg.edge_cell_sites(); ++site) {
      const double e = 0.004 * std::sin(2.0 * M_PI * 3.0 * n * dt - 0.4 * site);
      cpg.set_stretch(site, Side::Left, e, s);
      cpg.set_stretch(site, Side::Right, -e, s);
    }
    step(s, dt);
  }
}

double max_state_diff(const NetworkState& a, const NetworkState& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.output.size(); ++i) {
    d = std::max({d, std::abs(a.output[i] - b.output[i]), std::abs(a.xi_exc[i] - b.xi_exc[i]),
                  std::abs(a.xi_inh[i] - b.xi_inh[i]), std::abs(a.adaptation[i] - b.adaptation[i])});
  }
  return d;
}

bool same_bits(const UnitArray& a, const UnitArray& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST(Network, BuilderRejectsBadInput) {
  const UnitParams p = UnitTable::ekeberg()[UnitType::EIN];
  NetworkBuilder b;
  const int a = b.add_block("A", UnitType::EIN, Side::Left, 5, p, 1.0);
  const int c = b.add_block("C", UnitType::CIN, Side::Left, 4, p, 1.0);
  EXPECT_NE(error_of([&] { b.add_band({a, c, 1.0, 1, 1}); }).find("same count"), std::string::npos);
  EXPECT_NE(error_of([&] { b.add_band({a, 7, 1.0, 1, 1}); }).find("target_block"), std::string::npos);
  EXPECT_NE(error_of([&] { b.add_band({a, a, 1.0, -1, 1}); }).find("rostral_extent"), std::string::npos);
  EXPECT_NE(error_of([&] { b.add_band({a, a, NAN, 1, 1}); }).find("weight"), std::string::npos);
  EXPECT_NE(error_of([&] {
              b.add_band({c, a, 1.0, 1, 1}, {0, 1, 2});
            }).find("one entry per source"),
            std::string::npos);
  EXPECT_NE(error_of([&] { b.add_band({c, a, 1.0, 1, 1}, {0, 1, 2, 5}); }).find("out of range"), std::string::npos);
  EXPECT_NE(error_of([&] { b.add_synapse({0, 9, 1.0}); }).find("target_unit"), std::string::npos);
  UnitParams bad = p;
  bad.tau_d_s = 0.0;
  EXPECT_NE(error_of([&] { b.add_block("B", UnitType::MN, Side::Right, 3, bad, 1.0); }).find("tau_d_s"),
            std::string::npos);
  EXPECT_THROW((void)b.unit(a, 5), std::invalid_argument);
  EXPECT_EQ(b.unit(c, 2), 7);
}

// paper §2 as stated in network.hpp: target i hears sources [i − caudal, i + rostral], each
// weighted weight / (number of sources in range).
TEST(Network, BandMeanOverSourcesInRange) {
  const UnitParams p = UnitTable::ekeberg()[UnitType::EIN];
  NetworkBuilder b;
  const int src = b.add_block("S", UnitType::EIN, Side::Left, 6, p, 0.0);
  const int tgt = b.add_block("T", UnitType::CIN, Side::Right, 6, p, 0.0);
  b.add_band({src, tgt, -3.0, 1, 2});
  const Network net = std::move(b).build();
  auto m = synapse_map(net.expanded_synapses());
  // target 0 hears sources {0, 1}; target 3 hears {1, 2, 3, 4}; target 5 hears {3, 4, 5}.
  EXPECT_DOUBLE_EQ((m[{0, 6}]), -1.5);
  EXPECT_DOUBLE_EQ((m[{1, 6}]), -1.5);
  EXPECT_EQ(m.count({2, 6}), 0u);
  for (int j = 1; j <= 4; ++j) EXPECT_DOUBLE_EQ((m[{j, 9}]), -0.75);
  EXPECT_EQ(m.count({0, 9}), 0u);
  EXPECT_EQ(m.count({5, 9}), 0u);
  for (int j = 3; j <= 5; ++j) EXPECT_DOUBLE_EQ((m[{j, 11}]), -1.0);
  EXPECT_EQ(net.expanded_synapses().size(), 2u + 3u + 4u + 4u + 4u + 3u);
}

TEST(Network, PositionedBandSites) {
  const UnitParams p = UnitTable::ekeberg()[UnitType::EC];
  NetworkBuilder b;
  const int ec = b.add_block("EC", UnitType::EC, Side::Left, 2, p, 0.0);
  const int mn = b.add_block("MN", UnitType::MN, Side::Left, 8, p, 0.0);
  b.add_band({ec, mn, 0.6, 1, 1}, {2, 4});
  const Network net = std::move(b).build();
  auto m = synapse_map(net.expanded_synapses());
  // Site 0 at position 2 reaches 1..3, site 1 at 4 reaches 3..5; target 3 takes their mean.
  EXPECT_DOUBLE_EQ((m[{0, 3}]), 0.6);
  EXPECT_DOUBLE_EQ((m[{0, 5}]), 0.3);
  EXPECT_DOUBLE_EQ((m[{1, 5}]), 0.3);
  EXPECT_DOUBLE_EQ((m[{1, 7}]), 0.6);
  EXPECT_EQ(net.expanded_synapses().size(), 6u);
  // Output of the step agrees with that wiring.
  NetworkState s = net.initial_state();
  s.output[0] = 0.5;
  s.output[1] = 0.25;
  net.step(s, 0.001);
  const double k = 0.001 / p.tau_d_s;
  EXPECT_NEAR(s.xi_exc[3], k * 0.6 * 0.5, 1e-16);
  EXPECT_NEAR(s.xi_exc[5], k * (0.3 * 0.5 + 0.3 * 0.25), 1e-16);
  EXPECT_EQ(s.xi_exc[2], 0.0);
  EXPECT_EQ(s.xi_exc[9], 0.0);
}

TEST(Network, StepValidatesItsArguments) {
  const Cpg cpg = build_cpg(CpgParams{});
  NetworkState s = cpg.network().initial_state();
  EXPECT_THROW(cpg.network().step(s, 0.0), std::invalid_argument);
  EXPECT_THROW(cpg.network().step(s, -1e-3), std::invalid_argument);
  EXPECT_THROW(cpg.network().step(s, NAN), std::invalid_argument);
  // Forward Euler is only meaningful below the smallest time constant (CIN/MN τ_D = 20 ms).
  EXPECT_THROW(cpg.network().step(s, 0.020), std::invalid_argument);
  EXPECT_NO_THROW(cpg.network().step(s, 0.019));
  CpgParams one;
  one.segments = 1;
  NetworkState foreign = build_cpg(one).network().initial_state();
  EXPECT_THROW(cpg.network().step(foreign, 1e-3), std::invalid_argument);
}

TEST(Network, ChainLayout) {
  const Cpg cpg = build_cpg(chain_with_edge_cells());
  EXPECT_EQ(cpg.network().unit_count(), 818);  // 8 × 100 segmental + 2 × 9 edge cells
  EXPECT_EQ(cpg.edge_cell_sites(), 9);
  EXPECT_EQ(cpg.network().bands().size(), 2u * 9u + 2u * 4u);
  EXPECT_EQ(cpg.mn(0, Side::Left), cpg.network().blocks()[cpg.network().find_block("MN/left")].first_unit);
  EXPECT_EQ(cpg.network().type(cpg.unit(UnitType::EC, Side::Right, 8)), UnitType::EC);
  EXPECT_THROW((void)cpg.unit(UnitType::EC, Side::Left, 9), std::out_of_range);
  EXPECT_THROW((void)cpg.mn(100, Side::Left), std::out_of_range);
  EXPECT_EQ(cpg.network().find_block("nope"), -1);
}

// The optimised network matches the plain reference to 1e-12 over 10 000 steps, with
// drive, extra drive, asymmetry and edge cells all active, for every update kernel the CPU has.
TEST(Network, OptimisedMatchesReference) {
  const Cpg cpg = build_cpg(chain_with_edge_cells());
  const std::string_view best = update_kernel_name();
  for (std::string_view kernel : available_update_kernels()) {
    force_update_kernel(kernel);
    NetworkState opt = cpg.network().initial_state();
    cpg.apply_drive({0.4, 0.3, 5, 0.05}, opt);
    cpg.kick_left(opt);
    NetworkState ref = opt;
    animat::test::ReferenceNetwork plain(cpg.network());
    double worst = 0.0;
    double active = 0.0;
    for (int block = 0; block < 100; ++block) {
      drive_run(cpg, opt, 100, [&](NetworkState& s, double dt) { cpg.network().step(s, dt); });
      drive_run(cpg, ref, 100, [&](NetworkState& s, double dt) { plain.step(s, dt); });
      worst = std::max(worst, max_state_diff(opt, ref));
      for (double u : opt.output) active = std::max(active, u);
    }
    char text[32];
    std::snprintf(text, sizeof text, "%.3g", worst);
    RecordProperty("max_diff_" + std::string(kernel), text);
    EXPECT_LE(worst, 1e-12) << "kernel " << kernel;
    EXPECT_GT(active, 0.5);  // the comparison is not between two silent networks
  }
  force_update_kernel(best);
}

// Same inputs give the same bits: twice in a row, with a second state stepped in between, and
// with every update kernel.
TEST(Network, BitIdentical) {
  const Cpg cpg = build_cpg(chain_with_edge_cells());
  const std::string_view best = update_kernel_name();
  auto run = [&](NetworkState* interleaved) {
    NetworkState s = cpg.network().initial_state();
    cpg.apply_drive({0.5, 0.2, 5, 0.0}, s);
    cpg.kick_left(s);
    drive_run(cpg, s, 6000, [&](NetworkState& st, double dt) {
      cpg.network().step(st, dt);
      if (interleaved) cpg.network().step(*interleaved, dt);
    });
    return s;
  };
  const NetworkState a = run(nullptr);
  NetworkState other = cpg.network().initial_state();
  cpg.apply_drive({0.9, 0.0, 5, 0.1}, other);
  const NetworkState b = run(&other);
  EXPECT_TRUE(same_bits(a.output, b.output));
  EXPECT_TRUE(same_bits(a.xi_exc, b.xi_exc));
  EXPECT_TRUE(same_bits(a.xi_inh, b.xi_inh));
  EXPECT_TRUE(same_bits(a.adaptation, b.adaptation));
  for (std::string_view kernel : available_update_kernels()) {
    force_update_kernel(kernel);
    const NetworkState c = run(nullptr);
    EXPECT_TRUE(same_bits(a.output, c.output)) << "kernel " << kernel;
    EXPECT_TRUE(same_bits(a.xi_exc, c.xi_exc)) << "kernel " << kernel;
    EXPECT_TRUE(same_bits(a.adaptation, c.adaptation)) << "kernel " << kernel;
  }
  force_update_kernel(best);
  EXPECT_THROW(force_update_kernel("sse9"), std::invalid_argument);
}

// Explicit synapses: each target's excitatory and inhibitory sums are over its synapses in
// increasing source order (a pair given twice in the order given), from 0, one rounding for the
// product and one for the addition, on every kernel, wherever the targets sit (in blocks of 100
// and of 1 and 2 units, several targets sharing one list). With τ_D = 2 dt, drive and external
// input 0 and ξ± starting at 0, one step leaves ξ± = sum / 2 exactly, so the sums are seen bit
// for bit.
TEST(Network, ExplicitSynapsesSumInSourceOrderOnEveryKernel) {
  const double dt = 0.001;
  const UnitParams params{-0.2, 1.8, 2.0 * dt, 0.0, 0.2};
  NetworkBuilder b;
  int n = 0;
  for (const int count : {100, 2, 1, 1, 2, 100, 1}) {
    b.add_block("block" + std::to_string(count), UnitType::EIN, Side::Left, count, params, 0.0);
    n += count;
  }
  // A fixed pseudo-random sequence (a linear congruential generator): the test needs no seed.
  std::uint64_t x = 12345;
  auto next = [&x](int range) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<int>((x >> 33) % static_cast<std::uint64_t>(range));
  };
  std::vector<Synapse> synapses;
  for (int k = 0; k < 400; ++k) synapses.push_back({next(n), next(n), 0.01 * static_cast<double>(next(601) - 300)});
  for (int k = 0; k < 20; ++k) synapses.push_back(synapses[static_cast<std::size_t>(next(400))]);  // given twice
  for (const int target : {3, 13, 23, 101, 102, 150, 206}) {  // one list shared by several targets
    synapses.push_back({201, target, 0.7});
    synapses.push_back({5, target, -1.3});
    synapses.push_back({150, target, 2.1});
  }
  for (const Synapse& syn : synapses) b.add_synapse(syn);
  const Network net = std::move(b).build();

  NetworkState start = net.initial_state();
  for (double& u : start.output) u = 0.001 * static_cast<double>(next(1001));
  std::vector<double> exc(static_cast<std::size_t>(n), 0.0), inh(static_cast<std::size_t>(n), 0.0);
  std::vector<Synapse> sorted = synapses;
  std::stable_sort(sorted.begin(), sorted.end(), [](const Synapse& a, const Synapse& c) {
    return a.target_unit != c.target_unit ? a.target_unit < c.target_unit : a.source_unit < c.source_unit;
  });
  for (const Synapse& syn : sorted) {
    const double product = std::abs(syn.weight) * start.output[static_cast<std::size_t>(syn.source_unit)];
    double& sum = (syn.weight < 0.0 ? inh : exc)[static_cast<std::size_t>(syn.target_unit)];
    sum = sum + product;
  }
  const std::string_view best = update_kernel_name();
  for (std::string_view kernel : available_update_kernels()) {
    force_update_kernel(kernel);
    NetworkState s = start;
    net.step(s, dt);
    int wrong = 0;
    for (std::size_t i = 0; i < exc.size(); ++i)
      wrong += (s.xi_exc[i] != 0.5 * exc[i] ? 1 : 0) + (s.xi_inh[i] != 0.5 * inh[i] ? 1 : 0);
    EXPECT_EQ(wrong, 0) << "kernel " << kernel;
  }
  force_update_kernel(best);
}

// Stretch reaches the edge cell as gain × max(0, e) and, through it, the targets within the
// extents around its site only, weighted by the mean over the sites in range. (Segmental
// connections removed: EINs fire even without drive, Θ < 0.)
TEST(Network, EdgeCellStretchReachesTargetsAroundTheSite) {
  CpgParams p;
  p.connections.clear();
  p.edge_cell_segments = {9, 13};
  p.edge_cell_connections = {{UnitType::MN, false, 0.8, 2, 3}};  // site 9: 7..12, site 13: 11..16
  const Cpg cpg = build_cpg(p);
  const Network& net = cpg.network();
  NetworkState s = net.initial_state();
  cpg.set_stretch(0, Side::Left, 0.005, s);
  cpg.set_stretch(1, Side::Left, -0.005, s);  // compressed: no input
  EXPECT_DOUBLE_EQ(s.external[cpg.unit(UnitType::EC, Side::Left, 0)], p.edge_cell_gain_per_m * 0.005);
  EXPECT_EQ(s.external[cpg.unit(UnitType::EC, Side::Left, 1)], 0.0);
  EXPECT_THROW(cpg.set_stretch(2, Side::Left, 0.001, s), std::out_of_range);
  EXPECT_THROW(cpg.set_stretch(0, Side::Left, NAN, s), std::invalid_argument);
  for (int n = 0; n < 200; ++n) net.step(s, 0.0005);
  EXPECT_GT(s.output[cpg.unit(UnitType::EC, Side::Left, 0)], 0.3);  // towards 1 − exp(−1)
  EXPECT_EQ(s.output[cpg.unit(UnitType::EC, Side::Left, 1)], 0.0);
  const double at_site = s.xi_exc[cpg.mn(9, Side::Left)];
  EXPECT_GT(at_site, 0.0);
  for (int seg = 0; seg < 100; ++seg) {
    const double xi = s.xi_exc[cpg.mn(seg, Side::Left)];
    if (seg >= 7 && seg <= 10) {
      EXPECT_DOUBLE_EQ(xi, at_site) << "segment " << seg;
    } else if (seg == 11 || seg == 12) {
      EXPECT_NEAR(xi, 0.5 * at_site, 1e-15) << "segment " << seg;  // mean with the silent site 13
    } else {
      EXPECT_EQ(xi, 0.0) << "segment " << seg;  // site 13 silent, beyond the extents
    }
    EXPECT_EQ(s.xi_exc[cpg.mn(seg, Side::Right)], 0.0) << "segment " << seg;
  }
}

TEST(Network, DrivePlan) {
  const Cpg cpg = build_cpg(chain_with_edge_cells());
  NetworkState s = cpg.network().initial_state();
  cpg.apply_drive({0.4, 0.3, 5, 0.05}, s);
  for (UnitType t : kSegmentTypes) {
    EXPECT_DOUBLE_EQ(s.drive[cpg.unit(t, Side::Left, 0)], 0.4 + 0.3 + 0.05);
    EXPECT_DOUBLE_EQ(s.drive[cpg.unit(t, Side::Right, 4)], 0.4 + 0.3 - 0.05);
    EXPECT_DOUBLE_EQ(s.drive[cpg.unit(t, Side::Left, 5)], 0.4 + 0.05);
    EXPECT_DOUBLE_EQ(s.drive[cpg.unit(t, Side::Right, 99)], 0.4 - 0.05);
  }
  EXPECT_EQ(s.drive[cpg.unit(UnitType::EC, Side::Left, 0)], 0.0);
  EXPECT_EQ(cpg.network().drive_weight(cpg.unit(UnitType::EC, Side::Left, 0)), 0.0);
  EXPECT_EQ(cpg.network().drive_weight(cpg.unit(UnitType::CIN, Side::Right, 3)), 7.0);
  EXPECT_THROW(cpg.apply_drive({0.4, 0.0, -1, 0.0}, s), std::invalid_argument);
  EXPECT_THROW(cpg.apply_drive({NAN, 0.0, 5, 0.0}, s), std::invalid_argument);
}
