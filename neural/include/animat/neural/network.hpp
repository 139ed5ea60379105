#pragma once
// A network model (immutable once built) and its per-evaluation state, kept apart so that any
// number of evaluations can share one model across threads (MuJoCo's mjModel/mjData split).
#include <cstddef>
#include <memory>
#include <new>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "animat/neural/neuron.hpp"

namespace animat::neural {

// A block is `count` units of one type on one side, contiguous in the flat arrays and indexed by
// position (for a spinal chain: the segment, 0 = most rostral).
struct Block {
  std::string label;  // e.g. "EIN/left", "walking.CIN/right"
  UnitType type = UnitType::EIN;
  Side side = Side::Left;
  int first_unit = 0;
  int count = 0;
};

// The target at position i of `target_block` receives weight × (mean of u over the source
// positions j whose projection reaches i). A source at j reaches j − rostral_extent ..
// j + caudal_extent (clipped to the block), so i hears j in [i − caudal_extent, i + rostral_extent].
// Dividing by the number of sources in range is paper §2's normalisation; it also corrects
// the chain ends. Both blocks must have the same count. Weight < 0 is inhibition (enters ξ− as |w|).
//
// A band may also be given source positions (NetworkBuilder::add_band's second argument): source
// unit j then sits at target position positions[j] instead of j (sites along the chain, e.g. the
// edge cells at the trunk joints); the blocks may differ in count, several sources may share a
// position, and targets that no source reaches receive nothing from that band.
// The bands of one sign that may reach one block: the optimised step keeps their terms in a
// fixed-size list. A network with more is refused when it is built.
inline constexpr int kMaxBandsPerTarget = 16;

struct BandProjection {
  int source_block = 0;
  int target_block = 0;
  double weight = 0.0;     // dimensionless
  int rostral_extent = 0;  // segments
  int caudal_extent = 0;   // segments
};

// One explicit synapse, for everything that is not a band (edge cells, the walking CPG).
struct Synapse {
  int source_unit = 0;
  int target_unit = 0;
  double weight = 0.0;  // dimensionless; < 0 is inhibition
};

// Per-unit arrays start on a 64-byte cache line, so that the vector step's loads and stores of
// units 8k .. 8k + 7 never straddle two lines (a straddling 64-byte store costs two).
template <class T>
struct CacheLineAllocator {
  using value_type = T;
  static constexpr std::align_val_t kAlign{64};
  CacheLineAllocator() = default;
  template <class U>
  CacheLineAllocator(const CacheLineAllocator<U>&) {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), kAlign)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, kAlign); }
  template <class U>
  bool operator==(const CacheLineAllocator<U>&) const {
    return true;
  }
};
using UnitArray = std::vector<double, CacheLineAllocator<double>>;

struct NetworkState {
  UnitArray xi_exc;      // ξ+ per unit
  UnitArray xi_inh;      // ξ− per unit (kept ≥ 0, subtracted in the output)
  UnitArray adaptation;  // ϑ per unit
  UnitArray output;      // u per unit, in [0, 1]
  // Inputs the caller sets between steps:
  UnitArray drive;     // brainstem drive level reaching each unit (× the unit's drive weight)
  UnitArray external;  // extra excitatory input added to ξ+'s target (edge-cell stretch × gain)
  // Scratch space of step() (prefix sums, summed inputs), made by initial_state(); the caller
  // never writes it (some of it must stay as initial_state() left it). It lives here so that the
  // model stays read-only and the step allocation-free; copying a state copies it too.
  UnitArray workspace;
};

class NetworkBuilder;

class Network {
 public:
  int unit_count() const { return static_cast<int>(type_.size()); }
  const std::vector<Block>& blocks() const { return blocks_; }
  const std::vector<BandProjection>& bands() const { return bands_; }
  // The source positions of band b; empty when source j is at position j.
  const std::vector<int>& band_source_positions(int b) const { return band_positions_[b]; }
  const std::vector<Synapse>& synapses() const { return synapses_; }
  UnitType type(int unit) const { return type_[unit]; }
  const UnitParams& params(int unit) const { return unit_params_[unit]; }
  double drive_weight(int unit) const { return drive_weight_[unit]; }
  int find_block(const std::string& label) const;  // −1 when absent

  // All zero: outputs 0, no drive, no external input.
  NetworkState initial_state() const;

  // One forward-Euler step of every unit: the synaptic input is taken from the outputs at the
  // start of the step, then ξ+, ξ−, ϑ are advanced and u recomputed from the new values.
  // dt in s, > 0 (std::invalid_argument otherwise, or when the state was not made by this
  // network's initial_state()). Allocation-free. Band inputs are means over the sources in range,
  // computed from prefix sums of each source block (cost independent of the extents); explicit
  // synapses are summed per target in source order. Bit-deterministic: the order of every sum
  // is fixed at build time and the exp uses IEEE add/mul only (network_exp).
  void step(NetworkState& state, double dt) const;

  // Every band expanded into explicit, already normalised synapses, plus the explicit ones:
  // what a plain implementation would iterate over.
  std::vector<Synapse> expanded_synapses() const;

 private:
  friend class NetworkBuilder;
  std::vector<Block> blocks_;
  std::vector<BandProjection> bands_;
  std::vector<std::vector<int>> band_positions_;  // parallel to bands_
  std::vector<Synapse> synapses_;
  std::vector<UnitType> type_;
  std::vector<UnitParams> unit_params_;
  std::vector<double> drive_weight_;
  // Implementation-private precomputed data for the optimised step lives behind this.
  struct Compiled;
  std::shared_ptr<const Compiled> compiled_;
};

// One-segment networks (blocks of one unit each, the same blocks in every one: stage (a)'s
// networks) stepped together, the networks in the lanes of the vectors (SIMD lanes over
// evaluations): unit i of network k is unit i · stride() + k of the lanes' state, stride() being
// the number of networks rounded up to a whole vector. A unit's inputs are summed over every band
// that reaches it in any of the networks, in one order that holds each network's own band order,
// with weight 0 where a network lacks the band (adding 0 · u changes no bit), and the units are
// advanced as Network::step advances a pack: every network's units get the bits of Network::step
// alone, on every kernel (test_neural_lanes).
class LaneNetworks {
 public:
  // Throws std::invalid_argument unless there is at least one network and every one has the same
  // blocks (type and side), each of one unit, and neither explicit synapses nor bands with source
  // positions.
  explicit LaneNetworks(std::span<const Network* const> networks);
  int lanes() const { return lanes_; }
  int stride() const { return stride_; }
  int units_per_lane() const { return units_; }
  // The index in the lanes' state of unit i of lane `lane`'s network.
  int unit(int lane, int i) const { return i * stride_ + lane; }

  // All zero (stride() · units_per_lane() units).
  NetworkState initial_state() const;
  // Lane `lane`'s unit arrays (ξ+, ξ−, ϑ, u, drive, external) into the lanes' state, from the
  // state of its network alone, and back (the alone state's workspace is left empty).
  void set_lane(NetworkState& all, int lane, const NetworkState& alone) const;
  NetworkState lane_state(const NetworkState& all, int lane) const;

  // One step of every lane; dt and the state checked as Network::step checks them.
  void step(NetworkState& state, double dt) const;

 private:
  int lanes_ = 0, stride_ = 0, units_ = 0;
  double min_tau_s_ = 0.0;
  // The slots: per target unit its excitatory then its inhibitory bands, each the unit whose
  // output it carries and the offset of its stride() weights (one per lane) in weights_.
  std::vector<int> slot_source_, slot_weights_;
  std::vector<int> exc_end_, inh_end_;  // per target unit, where its slots of each sign end
  UnitArray weights_;                   // |weight| per slot and lane, 0 where a lane lacks the band
  UnitArray tau_d_, tau_a_, threshold_, gain_, mu_, drive_w_;  // per unit of the lanes' state
};

// The unit-update kernel step() uses: "avx512f", "avx2" or "default" (baseline x86-64), picked
// at start-up from the CPU. All give the same bits; forcing one is for tests and benchmarks only
// (not thread-safe: call it before any step runs).
// The environment variable ANIMAT_UPDATE_KERNEL (one of those names) picks the kernel for the
// whole process instead, so that runs of the command line compare the kernels; a name the CPU
// lacks makes update_kernel_name() and every step throw std::invalid_argument naming it.
inline constexpr const char* kKernelVariable = "ANIMAT_UPDATE_KERNEL";
std::string_view update_kernel_name();
std::vector<std::string_view> available_update_kernels();
void force_update_kernel(std::string_view name);  // std::invalid_argument if the CPU lacks it

class NetworkBuilder {
 public:
  // Adds `count` units of `type` on `side` with the given parameters and brainstem drive weight;
  // returns the block index.
  int add_block(std::string label, UnitType type, Side side, int count, const UnitParams& params, double drive_weight);
  // source_positions: see BandProjection; empty for a band between blocks of equal count.
  void add_band(const BandProjection& band, std::vector<int> source_positions = {});
  void add_synapse(const Synapse& synapse);
  int unit(int block, int position) const;
  Network build() &&;

 private:
  Network net_;
};

}  // namespace animat::neural
