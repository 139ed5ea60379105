// The walking CPG (neural::build_salamander_cpg): which neuron reaches which MN, the separate
// drive pathways, the genome layout and its symmetric, signed gene → weight map.
#include <algorithm>
#include <cstring>
#include <set>
#include <string_view>

#include <gtest/gtest.h>

#include "animat/neural/walking.hpp"
#include "reference_network.hpp"

using namespace animat::neural;

namespace {

CpgParams small_chain() {
  CpgParams p;
  p.segments = 20;
  return p;
}

WalkingParams walking(std::vector<WalkingConnection> c) {
  WalkingParams w = WalkingParams::from_swimming(small_chain());
  w.connections = std::move(c);
  w.anterior_mn_segments = {2, 4};
  w.posterior_mn_segments = {10, 12, 14};
  return w;
}

// The weight of the explicit synapse source → target, 0 if none.
double synapse(const Network& n, int source, int target) {
  double w = 0.0;
  for (const auto& s : n.synapses())
    if (s.source_unit == source && s.target_unit == target) w += s.weight;
  return w;
}

constexpr WalkingSegment A = WalkingSegment::Anterior;
constexpr WalkingSegment P = WalkingSegment::Posterior;

}  // namespace

TEST(WalkingCpg, OscillatorsCopyTheSwimmingSegmentsInterneurons) {
  const auto w = WalkingParams::from_swimming(small_chain());
  for (const auto& c : w.segment) {
    EXPECT_NE(c.from, UnitType::MN);
    EXPECT_NE(c.to, UnitType::MN);
  }
  // Ekeberg's segment has 9 connections, two of them onto MN.
  EXPECT_EQ(w.segment.size(), 7u);
  EXPECT_FALSE(is_inhibitory(UnitType::EIN, w.segment));
  EXPECT_TRUE(is_inhibitory(UnitType::CIN, w.segment));
  EXPECT_TRUE(is_inhibitory(UnitType::LIN, w.segment));
}

TEST(WalkingCpg, EachProjectionReachesExactlyItsMotoneurons) {
  const auto sal =
      build_salamander_cpg(small_chain(), walking({
                                              {{A, WalkingCell::EIN}, {A, WalkingCell::Flexor}, false, 2.0},
                                              {{P, WalkingCell::EIN}, {P, WalkingCell::Extensor}, true, 3.0},
                                              {{A, WalkingCell::CIN}, {A, WalkingCell::Trunk}, true, -1.5},
                                              {{A, WalkingCell::EIN}, {P, WalkingCell::LIN}, false, 0.5},
                                          }));
  const Network& n = sal.network();
  const Cpg& chain = sal.swimming();
  for (Side side : {Side::Left, Side::Right}) {
    const Side other = opposite(side);
    EXPECT_EQ(synapse(n, sal.walking_unit(A, UnitType::EIN, side), sal.limb_mn(A, true, side)), 2.0);
    EXPECT_EQ(synapse(n, sal.walking_unit(A, UnitType::EIN, side), sal.limb_mn(A, true, other)), 0.0);
    EXPECT_EQ(synapse(n, sal.walking_unit(A, UnitType::EIN, side), sal.limb_mn(P, true, side)), 0.0);
    EXPECT_EQ(synapse(n, sal.walking_unit(P, UnitType::EIN, side), sal.limb_mn(P, false, other)), 3.0);
    EXPECT_EQ(synapse(n, sal.walking_unit(P, UnitType::EIN, side), sal.limb_mn(P, false, side)), 0.0);
    for (int seg : {2, 4}) EXPECT_EQ(synapse(n, sal.walking_unit(A, UnitType::CIN, side), chain.mn(seg, other)), -1.5);
    for (int seg : {10, 12, 14, 3})
      EXPECT_EQ(synapse(n, sal.walking_unit(A, UnitType::CIN, side), chain.mn(seg, other)), 0.0);
    EXPECT_EQ(synapse(n, sal.walking_unit(A, UnitType::EIN, side), sal.walking_unit(P, UnitType::LIN, side)), 0.5);
  }
  // Everything the walking CPG reaches in the chain is an MN of a trunk region: never a swimming
  // interneuron.
  std::set<int> walking_units;
  for (WalkingSegment s : kWalkingSegments)
    for (UnitType t : {UnitType::EIN, UnitType::CIN, UnitType::LIN})
      for (Side side : {Side::Left, Side::Right}) walking_units.insert(sal.walking_unit(s, t, side));
  const int chain_units = build_cpg(small_chain()).network().unit_count();
  int into_chain = 0;
  for (const auto& s : n.synapses()) {
    if (!walking_units.count(s.source_unit) || s.target_unit >= chain_units) continue;
    EXPECT_EQ(n.type(s.target_unit), UnitType::MN);
    ++into_chain;
  }
  EXPECT_EQ(into_chain, 4);  // CIN → 2 anterior trunk MNs, both sides
}

TEST(WalkingCpg, TheChainIsUnchangedByTheWalkingUnits) {
  const auto sal = build_salamander_cpg(small_chain(), walking({}));
  const Cpg plain = build_cpg(small_chain());
  ASSERT_GT(sal.network().unit_count(), plain.network().unit_count());
  for (int s = 0; s < 20; ++s) EXPECT_EQ(sal.swimming().mn(s, Side::Left), plain.mn(s, Side::Left));
  // Stepped alone (walking pathway silent), the chain's MNs follow the plain chain exactly.
  auto a = sal.network().initial_state();
  auto b = plain.network().initial_state();
  SalamanderDrive d;
  d.swimming.global = 0.5;
  sal.apply_drive(d, a);
  plain.apply_drive(d.swimming, b);
  sal.swimming().kick_left(a);
  plain.kick_left(b);
  for (int k = 0; k < 2000; ++k) {
    sal.network().step(a, 0.0005);
    plain.network().step(b, 0.0005);
  }
  for (int s = 0; s < 20; ++s) EXPECT_EQ(a.output[plain.mn(s, Side::Left)], b.output[plain.mn(s, Side::Left)]);
}

TEST(WalkingCpg, TwoPathways) {
  const auto sal =
      build_salamander_cpg(small_chain(), walking({
                                              {{A, WalkingCell::Brainstem}, {A, WalkingCell::Flexor}, false, 1.5},
                                              {{A, WalkingCell::Brainstem}, {P, WalkingCell::Trunk}, false, 2.0},
                                          }));
  auto st = sal.network().initial_state();
  SalamanderDrive d;
  d.swimming.global = 0.3;
  d.walking = 0.7;
  d.limb_flexor = 0.2;
  sal.apply_drive(d, st);
  const auto& n = sal.network();
  const int ein = sal.walking_unit(A, UnitType::EIN, Side::Left);
  EXPECT_EQ(st.drive[ein], 0.7);
  EXPECT_EQ(st.drive[sal.swimming().unit(UnitType::EIN, Side::Left, 3)], 0.3);
  const int flexor = sal.limb_mn(A, true, Side::Right);
  EXPECT_DOUBLE_EQ(st.drive[flexor] * n.drive_weight(flexor), 0.7 * 1.5);
  EXPECT_EQ(st.external[flexor], 0.2);
  EXPECT_EQ(n.drive_weight(sal.limb_mn(P, true, Side::Right)), 0.0);
  EXPECT_DOUBLE_EQ(st.external[sal.swimming().mn(12, Side::Left)], 0.7 * 2.0);
  EXPECT_EQ(st.external[sal.swimming().mn(2, Side::Left)], 0.0);
}

// Zero walking drive is not rest: Ekeberg's EIN (threshold −0.2) fires without input, and two
// oscillators whose EINs excite each other latch into a tonic state. Held silent, every walking
// interneuron goes to 0 from that latched state and stays there whatever its inputs; the swimming
// chain's interneurons, which the walking CPG never reaches, do not notice.
TEST(WalkingCpg, SilencedOscillatorsStopFiringFromALatchedState) {
  const auto sal = build_salamander_cpg(small_chain(), walking({
                                                           {{A, WalkingCell::EIN}, {P, WalkingCell::EIN}, false, 5.0},
                                                           {{P, WalkingCell::EIN}, {A, WalkingCell::EIN}, false, 5.0},
                                                           {{A, WalkingCell::EIN}, {A, WalkingCell::Trunk}, false, 3.0},
                                                       }));
  const auto& n = sal.network();
  auto st = n.initial_state();
  SalamanderDrive d;
  d.swimming.global = 0.4;
  sal.apply_drive(d, st);
  sal.kick_walking_left(st);
  constexpr double dt = 0.001;
  for (int i = 0; i < 1000; ++i) n.step(st, dt);
  const int ein = sal.walking_unit(A, UnitType::EIN, Side::Left);
  ASSERT_GT(st.output[ein], 0.3) << "drive.walking = 0: the oscillators are expected to be active";

  auto held = st;
  d.walking_silent = true;
  sal.apply_drive(d, held);
  double free_max = 0.0;  // the anterior EIN left alone
  for (int i = 0; i < 1000; ++i) {
    n.step(st, dt);
    n.step(held, dt);
    free_max = std::max(free_max, st.output[ein]);
  }
  for (auto seg : kWalkingSegments)
    for (UnitType t : {UnitType::EIN, UnitType::CIN, UnitType::LIN})
      for (Side side : {Side::Left, Side::Right}) {
        const int u = sal.walking_unit(seg, t, side);
        EXPECT_EQ(held.output[u], 0.0) << (seg == A ? "anterior " : "posterior ") << name(t) << "/" << name(side);
        EXPECT_EQ(held.drive[u], 0.0);
        EXPECT_LE(held.xi_exc[u], n.params(u).threshold);
      }
  EXPECT_GT(free_max, 0.3);
  for (int seg = 0; seg < 20; ++seg)
    for (UnitType t : {UnitType::EIN, UnitType::CIN, UnitType::LIN})
      EXPECT_EQ(held.output[sal.swimming().unit(t, Side::Left, seg)],
                st.output[sal.swimming().unit(t, Side::Left, seg)]);
  // Released, the pathway is what it was: drive back, hold gone.
  d.walking_silent = false;
  d.walking = 0.6;
  sal.apply_drive(d, held);
  EXPECT_EQ(held.drive[ein], 0.6);
  EXPECT_EQ(held.external[ein], 0.0);
}

TEST(WalkingCpg, KickExcitesTheLeftAnteriorInterneuronsOnly) {
  const auto sal = build_salamander_cpg(small_chain(), walking({}));
  auto st = sal.network().initial_state();
  sal.kick_walking_left(st, 1.0);
  for (UnitType t : {UnitType::EIN, UnitType::CIN, UnitType::LIN}) {
    EXPECT_EQ(st.xi_exc[sal.walking_unit(A, t, Side::Left)], 1.0);
    EXPECT_EQ(st.xi_exc[sal.walking_unit(A, t, Side::Right)], 0.0);
    EXPECT_EQ(st.xi_exc[sal.walking_unit(P, t, Side::Left)], 0.0);
  }
}

TEST(WalkingCpg, RejectsConnectionsTheArchitectureForbids) {
  auto bad = [](WalkingConnection c) {
    EXPECT_THROW(build_salamander_cpg(small_chain(), walking({c})), std::invalid_argument)
        << to_string(c.from) << " -> " << to_string(c.to);
  };
  bad({{A, WalkingCell::EIN}, {P, WalkingCell::Flexor}, false, 1.0});     // anterior onto hindlimb
  bad({{A, WalkingCell::EIN}, {A, WalkingCell::CIN}, false, 1.0});        // within an oscillator
  bad({{A, WalkingCell::CIN}, {A, WalkingCell::Flexor}, false, 1.0});     // inhibitory cell, positive weight
  bad({{A, WalkingCell::EIN}, {A, WalkingCell::Flexor}, false, -1.0});    // excitatory cell, negative weight
  bad({{A, WalkingCell::Brainstem}, {A, WalkingCell::EIN}, false, 1.0});  // brainstem → oscillator is fixed
  bad({{A, WalkingCell::Brainstem}, {A, WalkingCell::Flexor}, true, 1.0});
}

TEST(WalkingCpg, EndNamesRoundTrip) {
  for (const auto& c : walking_gene_slots()) {
    for (const auto& e : {c.from, c.to}) {
      auto back = walking_end_from_string(to_string(e));
      ASSERT_TRUE(back);
      EXPECT_EQ(to_string(*back), to_string(e));
    }
  }
  EXPECT_FALSE(walking_end_from_string("fore.EIN"));
  EXPECT_EQ(to_string(WalkingEnd{P, WalkingCell::Flexor}), "hind.flexor");
}

TEST(WalkingGenome, LayoutIsSymmetricAndComplete) {
  const auto slots = walking_gene_slots();
  EXPECT_EQ(slots.size(), 78u);
  // One gene per symmetric pair: no slot names a side, and no slot repeats.
  std::set<std::string> seen;
  for (const auto& s : slots) {
    EXPECT_TRUE(seen.insert(to_string(s.from) + ">" + to_string(s.to) + (s.contralateral ? "c" : "i")).second);
  }
  // Every slot is a connection the builder accepts.
  auto genes = std::vector<double>(slots.size(), 0.5);
  const auto w = WalkingParams::from_swimming(small_chain());
  auto conns = decode_walking_genome(genes, w.segment);
  EXPECT_NO_THROW(build_salamander_cpg(small_chain(), walking(conns)));
}

TEST(WalkingGenome, SignFollowsThePresynapticCell) {
  const auto slots = walking_gene_slots();
  const auto w = WalkingParams::from_swimming(small_chain());
  std::vector<double> genes(slots.size(), 1.0);
  const auto conns = decode_walking_genome(genes, w.segment);
  ASSERT_GT(conns.size(), 0u);
  ASSERT_LT(conns.size(), slots.size());
  // All genes 1: the excitatory sources at their maximum, the inhibitory ones at 0 (dropped).
  for (const auto& c : conns) {
    EXPECT_TRUE(c.from.cell == WalkingCell::EIN || c.from.cell == WalkingCell::Brainstem);
    EXPECT_EQ(c.weight, 10.0);
  }
  genes.assign(slots.size(), 0.0);
  // All genes 0: the inhibitory sources at −5, the excitatory ones dropped.
  for (const auto& c : decode_walking_genome(genes, w.segment)) {
    EXPECT_TRUE(c.from.cell == WalkingCell::CIN || c.from.cell == WalkingCell::LIN);
    EXPECT_EQ(c.weight, -5.0);
  }
  for (std::size_t k = 0; k < slots.size(); ++k)
    if (is_inhibitory_source(slots[k].from, w.segment)) genes[k] = 1.0;
  EXPECT_TRUE(decode_walking_genome(genes, w.segment).empty());
  genes[0] = 0.25;  // anterior EIN → fore flexor, ipsilateral
  const auto one = decode_walking_genome(genes, w.segment);
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].weight, 2.5);
  // A symmetric gene gives mirror synapses on both sides with the same weight.
  const auto sal = build_salamander_cpg(small_chain(), walking(one));
  EXPECT_EQ(synapse(sal.network(), sal.walking_unit(A, UnitType::EIN, Side::Left), sal.limb_mn(A, true, Side::Left)),
            synapse(sal.network(), sal.walking_unit(A, UnitType::EIN, Side::Right), sal.limb_mn(A, true, Side::Right)));
  genes[1] = 1.5;
  EXPECT_THROW(decode_walking_genome(genes, w.segment), std::invalid_argument);
  EXPECT_THROW(decode_walking_genome(std::vector<double>(3, 0.0), w.segment), std::invalid_argument);
}

// The walking network takes the step's special paths (the oscillators' and limb MNs' blocks of 1
// and 2 units advanced as one pack on AVX-512, explicit synapses, trunk MNs sharing one sum, band
// means formed where they are used): every kernel gives the same bits, and all match the plain
// reference.
TEST(WalkingCpg, EveryKernelGivesTheSameBitsAndMatchesTheReference) {
  CpgParams chain = small_chain();
  // Extents that differ per connection, as an evolved chain's: most band means are read once.
  for (std::size_t k = 0; k < chain.connections.size(); ++k) {
    chain.connections[k].rostral_extent = 1 + static_cast<int>(k % 4);
    chain.connections[k].caudal_extent = 2 + static_cast<int>(k % 3);
  }
  WalkingParams w = walking({});
  w.connections = decode_walking_genome(std::vector<double>(walking_gene_slots().size(), 0.6), w.segment);
  const auto sal = build_salamander_cpg(chain, w);
  const Network& net = sal.network();
  auto start = [&] {
    NetworkState s = net.initial_state();
    sal.apply_drive({{0.3, 0.0, 5, 0.0}, 0.6, 0.05, 0.2, false}, s);
    sal.swimming().kick_left(s);
    sal.kick_walking_left(s);
    return s;
  };
  const double dt = 0.0005;
  const std::string_view best = update_kernel_name();
  NetworkState first;
  for (std::string_view kernel : available_update_kernels()) {
    force_update_kernel(kernel);
    NetworkState s = start();
    NetworkState ref = s;
    animat::test::ReferenceNetwork plain(net);
    double worst = 0.0, active = 0.0;
    for (int n = 0; n < 4000; ++n) {
      net.step(s, dt);
      plain.step(ref, dt);
      for (std::size_t i = 0; i < s.output.size(); ++i) {
        worst = std::max({worst, std::abs(s.output[i] - ref.output[i]), std::abs(s.xi_exc[i] - ref.xi_exc[i]),
                          std::abs(s.xi_inh[i] - ref.xi_inh[i]), std::abs(s.adaptation[i] - ref.adaptation[i])});
      }
      for (WalkingSegment g : kWalkingSegments)
        for (bool flexor : {true, false})
          for (Side side : {Side::Left, Side::Right})
            active = std::max(active, s.output[static_cast<std::size_t>(sal.limb_mn(g, flexor, side))]);
    }
    EXPECT_LE(worst, 1e-12) << "kernel " << kernel;
    EXPECT_GT(active, 0.1) << "kernel " << kernel;  // the limb MNs take part
    if (first.output.empty()) {
      first = s;
    } else {
      EXPECT_EQ(std::memcmp(first.output.data(), s.output.data(), s.output.size() * sizeof(double)), 0) << kernel;
      EXPECT_EQ(std::memcmp(first.xi_exc.data(), s.xi_exc.data(), s.xi_exc.size() * sizeof(double)), 0) << kernel;
      EXPECT_EQ(std::memcmp(first.xi_inh.data(), s.xi_inh.data(), s.xi_inh.size() * sizeof(double)), 0) << kernel;
      EXPECT_EQ(std::memcmp(first.adaptation.data(), s.adaptation.data(), s.adaptation.size() * sizeof(double)), 0)
          << kernel;
    }
  }
  force_update_kernel(best);
}
