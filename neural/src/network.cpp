#include "animat/neural/network.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#endif
#include <stdexcept>

#include "vec_exp.hpp"

namespace animat::neural {

namespace detail {
// The explicit synapses of one sign summed for a vector of targets at once: lane l's sum is that
// of one target's synapses (or of one list that several targets share: the trunk MNs of one
// walking region and side), in increasing source order. Rows [first, first + count) each add
// |w| · u[source] in every lane, a lane without a synapse from that source having weight 0. The
// sums go to workspace offset `sums`: the targets' own entries when the lanes are the units of
// one vector of the unit index, else a scratch run that SynapseCopy hands out to the targets.
struct SynapseVector {
  int first = 0;
  int count = 0;
  int sums = 0;
};
struct SynapseCopy {
  int from = 0;  // workspace offsets
  int to = 0;
};
// One band input of a packed unit, ws[sum] = fmadd(w, (ws[hi] − ws[lo]) · inv, ws[sum]): its mean
// formed as the window kernel forms it, from the prefix sums (workspace offsets).
struct PackTerm {
  int sum = 0;
  int hi = 0;
  int lo = 0;
  double inv = 0.0;
  double w = 0.0;
};
}  // namespace detail

// What the optimised step iterates over, derived once from the bands and synapses.
struct Network::Compiled {
  int n = 0;
  // Smallest time constant in use (τ_D, and τ_A where μ > 0), s. Forward Euler keeps ξ−, ϑ ≥ 0
  // only for dt below it, and the AVX-512 kernel's skip of silent vectors relies on that.
  double min_tau_s = 0.0;

  // Prefix sums of u over a source block: P[k] at workspace offset + pad + k, P[0] = 0,
  // P[j + 1] = u_0 + … + u_j, padded on both sides with the end values, so that a window sum is
  // P[i + r + 1] − P[i − c] without any branch at the chain ends. The cost is independent of the
  // extents.
  struct Prefix {
    int source_block = 0;
    int first_unit = 0;
    int count = 0;   // length of the summed array (the target block's count)
    int offset = 0;  // in the workspace, of the padded array's element −pad
    // Sites: source unit j sits at position positions[j]; empty: the block itself. For sites the
    // sum runs sequentially over (position, unit) in sorted order.
    std::vector<int> positions;
    std::vector<std::pair<int, int>> sites;  // (position, source unit offset), sorted
  };
  // Bands sharing source (and positions) and extents share one mean over the window.
  struct Group {
    int prefix = 0;
    int rostral = 0;
    int caudal = 0;
    int count = 0;
    int mean_offset = 0;  // in the workspace
    int uses = 0;         // bands reading it; with one, the mean is formed where it is used
    int block_uses = 0;   // of them, by blocks outside a pack (packs form every mean themselves)
    int lead = 0;         // mean_offset mod kLanes: the first target block's lead
    // 1 / (number of sources in range) per target position (0 if none), from element `lead` on:
    // in the lanes of the target block's units, so that the update's vector loads of it never
    // straddle two cache lines.
    UnitArray inv_lanes;
    const double* inv_count() const { return inv_lanes.data() + lead; }
  };
  // Units of a block share their parameters, so the update runs block by block with the
  // constants in registers; each block sums its band inputs from the group means on the fly.
  struct BlockUpdate {
    int block = 0;
    int first_unit = 0;
    int count = 0;
    UnitParams params;
    double drive_weight = 0.0;
    std::vector<int> exc_groups, inh_groups;          // band inputs: group, in band order
    std::vector<double> exc_w, inh_w;                 // |weight| of each
    bool exc_synapses = false, inh_synapses = false;  // explicit synapses reach this block
    int pack = -1;                                    // the pack it belongs to, if any
  };
  // Two or more consecutive blocks shorter than a vector: one step for all their units (on
  // AVX-512 whole vectors instead of a partial one per block). The per-unit arrays are in the
  // units' lanes: element lead + j is unit first_unit + j.
  struct Pack {
    int first_unit = 0;
    int count = 0;
    int lead = 0;
    std::vector<int> updates;  // indices into `updates`
    UnitArray tau_d, tau_a, threshold, gain, mu, drive_w;
    int ws_exc = 0, ws_inh = 0;  // summed inputs, workspace offsets of element lead
    // Each unit's sums start from its explicit-synapse sums (0 where none reach it) and get its
    // band terms in band order: the terms are listed by their rank within their unit (every
    // unit's first term, then every second term, ...), one loop without per-unit branches.
    std::vector<detail::PackTerm> terms;
  };
  int pad = 0;
  std::vector<Prefix> prefixes;
  std::vector<Group> groups;
  std::vector<BlockUpdate> updates;
  std::vector<Pack> packs;
  std::vector<detail::SynapseVector> syn_vectors;
  std::vector<int> syn_row_source;
  UnitArray syn_row_weights;  // kLanes |w| per row
  std::vector<detail::SynapseCopy> syn_copies;
  int max_count = 0;

  // Workspace layout: explicit-synapse sums (0 for a target no synapse reaches), the fallback
  // kernels' summed inputs (max_count each), the shared synapse sums, then the group means and
  // the prefix arrays.
  int ws_exc = 0, ws_inh = 0, ws_scratch_exc = 0, ws_scratch_inh = 0, ws_size = 0;
};

namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument(what);
}

// Whether source j of a band reaches target position i, and how many sources reach i: the one
// definition of the band semantics, used to build the normalisation and the expanded synapses.
bool band_reaches(const BandProjection& b, const std::vector<int>& positions, int j, int i) {
  const int p = positions.empty() ? j : positions[j];
  return p - b.rostral_extent <= i && i <= p + b.caudal_extent;
}

int band_sources_in_range(const BandProjection& b, const std::vector<int>& positions, int source_count, int i) {
  int n = 0;
  for (int j = 0; j < source_count; ++j) n += band_reaches(b, positions, j, i) ? 1 : 0;
  return n;
}

std::string block_name(const std::vector<Block>& blocks, int b) {
  return "block " + std::to_string(b) + " (\"" + blocks[b].label + "\")";
}

// One block: Θ, Γ, μ, the drive weight and the Euler factors are the same for all its units.
using v8d = double __attribute__((vector_size(64)));
using v8l = std::int64_t __attribute__((vector_size(64)));
constexpr int kLanes = 8;
constexpr int kMaxTerms = kMaxBandsPerTarget;  // band inputs per block and sign handled without spilling to a list

struct BlockConstants {
  double kd, ka, threshold, gain, mu, drive_w;
};

// One band input of a block, w · mean[i]: the mean read from its group's array (lo == nullptr:
// hi is the array), or, for a group no other band reads, formed where it is used exactly as the
// window kernel forms it, (hi[i] − lo[i]) · inv[i] from the prefix sums (saves the array's store
// and reload). Block-relative like the block's arrays.
struct Term {
  const double* hi;
  const double* lo;
  const double* inv;
  double w;
};

// The state of a run of units from its first unit: what an update reads and writes.
struct UnitPointers {
  const double* drive;
  const double* external;
  double* xi_exc;
  double* xi_inh;
  double* theta;
  double* u;
};

UnitPointers unit_pointers(NetworkState& s, std::size_t first) {
  return {s.drive.data() + first,  s.external.data() + first,   s.xi_exc.data() + first,
          s.xi_inh.data() + first, s.adaptation.data() + first, s.output.data() + first};
}

// Everything the update of one block reads and writes. Band inputs are sums over terms
// w_t · mean_t[i], added in term order onto the explicit-synapse sum (or onto 0).
struct BlockArgs {
  int count;
  int lead;  // first unit's lane in its vector (first_unit mod kLanes); all arrays below are block-relative
  BlockConstants k;
  Term exc[kMaxTerms];
  int n_exc;
  Term inh[kMaxTerms];
  int n_inh;
  const double* extra_exc;  // explicit-synapse sums, or nullptr
  const double* extra_inh;
  UnitPointers units;
  double* scratch_exc;  // count doubles each, for kernels that sum the inputs first
  double* scratch_inh;
};

// A pack of consecutive blocks shorter than a vector, advanced as one run of units: per-unit
// constants and summed inputs, all arrays indexed from the pack's first unit and laid out in the
// units' lanes.
struct PackArgs {
  int count;
  int lead;             // first unit's lane in its vector
  double dt;            // s
  const double* tau_d;  // s
  const double* tau_a;  // s
  const double* threshold;
  const double* gain;
  const double* mu;
  const double* drive_w;
  double* ws;  // the workspace, for the terms below
  const detail::PackTerm* terms;
  int n_terms;
  const double* extra_exc;  // the units' explicit-synapse sums
  const double* extra_inh;
  double* s_exc;  // the summed synaptic inputs, written by the kernel
  double* s_inh;
  UnitPointers units;
};

// The explicit synapses' sums (Network::Compiled's SynapseVector), into the workspace.
struct SynapseArgs {
  const detail::SynapseVector* vectors;
  int n_vectors;
  const int* row_source;
  const double* row_weights;  // kLanes per row
  const detail::SynapseCopy* copies;
  int n_copies;
  const double* u;
  double* ws;
};

// The band inputs of LaneNetworks: for each target unit its excitatory slots, then its inhibitory
// ones (slot s of target i is of sign exc when s < exc_end[i]); a slot adds w · u of its source to
// the target in every lane, rows of `stride` lanes.
struct LaneTermArgs {
  int units;
  int stride;
  const int* slot_source;   // the unit whose output slot s carries
  const int* slot_weights;  // the offset of its stride weights
  const int* exc_end;
  const int* inh_end;
  const double* weights;
  const double* u;
  double* acc_exc;  // units · stride each, written by the kernel
  double* acc_inh;
};

// The update kernel, compiled for AVX-512, AVX2 and the baseline ISA and picked once at start-up
// (target_clones cannot be used: it clones after GCC has lowered the vector compares for the
// baseline ISA).
#define ANIMAT_CAT2(a, b) a##b
#define ANIMAT_CAT(a, b) ANIMAT_CAT2(a, b)
#define ANIMAT_KERNEL_AVX512 0
#define ANIMAT_KERNEL_NAME update_block_default
#define ANIMAT_SCAN_NAME scan_default
#include "update_kernel.inc"
#undef ANIMAT_SCAN_NAME
#undef ANIMAT_KERNEL_NAME
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define ANIMAT_HAVE_ISA_KERNELS 1
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#define ANIMAT_KERNEL_NAME update_block_avx2
#define ANIMAT_SCAN_NAME scan_avx2
#include "update_kernel.inc"
#undef ANIMAT_SCAN_NAME
#undef ANIMAT_KERNEL_NAME
#pragma GCC pop_options
#undef ANIMAT_KERNEL_AVX512
#define ANIMAT_KERNEL_AVX512 1
#pragma GCC push_options
#pragma GCC target("avx512f,fma")
#pragma GCC optimize("fp-contract=fast")  // for update_kernel.inc's fmadd on vectors, see there
#define ANIMAT_KERNEL_NAME update_block_avx512
#define ANIMAT_SCAN_NAME scan_avx512
#include "update_kernel.inc"
#undef ANIMAT_SCAN_NAME
#undef ANIMAT_KERNEL_NAME
#pragma GCC pop_options
#endif

using UpdateKernel = void (*)(const BlockArgs&);
using ScanKernel = void (*)(const double*, int, double*, int);
using WindowKernel = void (*)(const double*, const double*, double*, int, int, int);
using PackKernel = void (*)(const PackArgs&);
using LaneTermsKernel = void (*)(const LaneTermArgs&);
using SynapseKernel = void (*)(const SynapseArgs&);

struct KernelChoice {
  const char* name;
  UpdateKernel fn;
  ScanKernel scan;
  WindowKernel window;
  PackKernel pack;
  LaneTermsKernel lane_terms;
  SynapseKernel synapses;
};

KernelChoice default_kernel() {
  return {"default",
          update_block_default,
          scan_default,
          update_block_default_window,
          update_block_default_pack,
          update_block_default_lane_terms,
          update_block_default_synapses};
}

#ifdef ANIMAT_HAVE_ISA_KERNELS
KernelChoice avx2_kernel() {
  return {"avx2",
          update_block_avx2,
          scan_avx2,
          update_block_avx2_window,
          update_block_avx2_pack,
          update_block_avx2_lane_terms,
          update_block_avx2_synapses};
}
KernelChoice avx512_kernel() {
  return {"avx512f",
          update_block_avx512,
          scan_avx512,
          update_block_avx512_window,
          update_block_avx512_pack,
          update_block_avx512_lane_terms,
          update_block_avx512_synapses};
}
#endif

KernelChoice best_update_kernel() {
#ifdef ANIMAT_HAVE_ISA_KERNELS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return avx512_kernel();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return avx2_kernel();
#endif
  return default_kernel();
}

// The kernel of that name; std::invalid_argument naming `what` when the CPU lacks it.
KernelChoice kernel_named(std::string_view name, const std::string& what) {
  if (name == "default") return default_kernel();
#ifdef ANIMAT_HAVE_ISA_KERNELS
  __builtin_cpu_init();
  if (name == "avx2" && __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return avx2_kernel();
  if (name == "avx512f" && __builtin_cpu_supports("avx512f")) return avx512_kernel();
#endif
  throw std::invalid_argument(
      what + ": \"" + std::string(name) +
      "\" is not an update kernel this CPU has (default, avx2 or avx512f where the CPU has it)");
}

// A function-local static: chosen on first use, whatever the order of static initialisation; the
// environment's choice (kKernelVariable) when it names one.
KernelChoice& current_kernel() {
  static KernelChoice k = [] {
    const char* forced = std::getenv(kKernelVariable);
    if (forced == nullptr || *forced == '\0') return best_update_kernel();
    return kernel_named(forced, kKernelVariable);
  }();
  return k;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Builder

int NetworkBuilder::add_block(std::string label, UnitType type, Side side, int count, const UnitParams& params,
                              double drive_weight) {
  const std::string where = "network block \"" + label + "\": ";
  require(count >= 0, where + "count must be >= 0, got " + std::to_string(count));
  require(std::isfinite(params.threshold), where + "threshold must be finite");
  require(std::isfinite(params.gain), where + "gain must be finite");
  require(std::isfinite(params.tau_d_s) && params.tau_d_s > 0.0, where + "tau_d_s must be > 0 s");
  require(std::isfinite(params.adaptation) && params.adaptation >= 0.0, where + "adaptation must be >= 0");
  require(std::isfinite(params.tau_a_s) && params.tau_a_s > 0.0, where + "tau_a_s must be > 0 s");
  require(std::isfinite(drive_weight), where + "drive weight must be finite");
  Block b;
  b.label = std::move(label);
  b.type = type;
  b.side = side;
  b.first_unit = net_.unit_count();
  b.count = count;
  net_.blocks_.push_back(b);
  for (int i = 0; i < count; ++i) {
    net_.type_.push_back(type);
    net_.unit_params_.push_back(params);
    net_.drive_weight_.push_back(drive_weight);
  }
  return static_cast<int>(net_.blocks_.size()) - 1;
}

void NetworkBuilder::add_band(const BandProjection& band, std::vector<int> source_positions) {
  const int nb = static_cast<int>(net_.blocks_.size());
  require(band.source_block >= 0 && band.source_block < nb,
          "band: source_block " + std::to_string(band.source_block) + " out of range [0, " + std::to_string(nb) + ")");
  require(band.target_block >= 0 && band.target_block < nb,
          "band: target_block " + std::to_string(band.target_block) + " out of range [0, " + std::to_string(nb) + ")");
  const auto& s = net_.blocks_[band.source_block];
  const auto& t = net_.blocks_[band.target_block];
  const std::string what = "band from " + block_name(net_.blocks_, band.source_block) + " to " +
                           block_name(net_.blocks_, band.target_block) + ": ";
  if (source_positions.empty()) {
    require(s.count == t.count, what + "blocks must have the same count (" + std::to_string(s.count) + " vs " +
                                    std::to_string(t.count) + ") unless source_positions is given");
  } else {
    require(static_cast<int>(source_positions.size()) == s.count,
            what + "source_positions must have one entry per source unit (" + std::to_string(s.count) + ")");
    for (int p : source_positions) {
      require(p >= 0 && p < t.count,
              what + "source position " + std::to_string(p) + " out of range [0, " + std::to_string(t.count) + ")");
    }
  }
  require(band.rostral_extent >= 0, "band: rostral_extent must be >= 0 segments");
  require(band.caudal_extent >= 0, "band: caudal_extent must be >= 0 segments");
  require(std::isfinite(band.weight), "band: weight must be finite");
  net_.bands_.push_back(band);
  net_.band_positions_.push_back(std::move(source_positions));
}

void NetworkBuilder::add_synapse(const Synapse& synapse) {
  const int n = net_.unit_count();
  require(
      synapse.source_unit >= 0 && synapse.source_unit < n,
      "synapse: source_unit " + std::to_string(synapse.source_unit) + " out of range [0, " + std::to_string(n) + ")");
  require(
      synapse.target_unit >= 0 && synapse.target_unit < n,
      "synapse: target_unit " + std::to_string(synapse.target_unit) + " out of range [0, " + std::to_string(n) + ")");
  require(std::isfinite(synapse.weight), "synapse: weight must be finite");
  net_.synapses_.push_back(synapse);
}

int NetworkBuilder::unit(int block, int position) const {
  const int nb = static_cast<int>(net_.blocks_.size());
  require(block >= 0 && block < nb, "unit: block " + std::to_string(block) + " out of range");
  const auto& b = net_.blocks_[block];
  require(position >= 0 && position < b.count, "unit: position " + std::to_string(position) + " out of range [0, " +
                                                   std::to_string(b.count) + ") of " + block_name(net_.blocks_, block));
  return b.first_unit + position;
}

Network NetworkBuilder::build() && {
  Network net = std::move(net_);
  auto c = std::make_shared<Network::Compiled>();
  const int n = net.unit_count();
  c->n = n;
  c->min_tau_s = std::numeric_limits<double>::infinity();
  for (const auto& p : net.unit_params_) {
    c->min_tau_s = std::min(c->min_tau_s, p.tau_d_s);
    if (p.adaptation > 0.0) c->min_tau_s = std::min(c->min_tau_s, p.tau_a_s);
  }
  std::vector<int> update_of(net.blocks_.size(), -1);
  for (std::size_t bi = 0; bi < net.blocks_.size(); ++bi) {
    const Block& blk = net.blocks_[bi];
    if (blk.count == 0) continue;
    update_of[bi] = static_cast<int>(c->updates.size());
    Network::Compiled::BlockUpdate bu;
    bu.block = static_cast<int>(bi);
    bu.first_unit = blk.first_unit;
    bu.count = blk.count;
    bu.params = net.unit_params_[blk.first_unit];
    bu.drive_weight = net.drive_weight_[blk.first_unit];
    c->updates.push_back(std::move(bu));
    c->max_count = std::max(c->max_count, blk.count);
  }

  // A window reaching past the chain ends is the same as one clipped at them: clipping the extents
  // to the block length keeps the padding (and the workspace) small whatever extents are asked for.
  // At least kLanes, so the vector scan may store a whole vector past the end.
  auto clip = [&](int extent, int block) { return std::min(extent, net.blocks_[block].count); };
  c->pad = kLanes;
  for (const auto& b : net.bands_) {
    c->pad = std::max({c->pad, clip(b.rostral_extent, b.target_block) + 1, clip(b.caudal_extent, b.target_block) + 1});
  }
  // One prefix array per (source block, positions), one group per (prefix, extents).
  for (std::size_t bi = 0; bi < net.bands_.size(); ++bi) {
    const BandProjection& b = net.bands_[bi];
    const std::vector<int>& positions = net.band_positions_[bi];
    const Block& src = net.blocks_[b.source_block];
    const Block& tgt = net.blocks_[b.target_block];
    if (tgt.count == 0) continue;
    auto pit = std::find_if(c->prefixes.begin(), c->prefixes.end(), [&](const Network::Compiled::Prefix& x) {
      return x.source_block == b.source_block && x.positions == positions;
    });
    if (pit == c->prefixes.end()) {
      Network::Compiled::Prefix np;
      np.source_block = b.source_block;
      np.first_unit = src.first_unit;
      np.count = tgt.count;
      np.positions = positions;
      for (std::size_t j = 0; j < positions.size(); ++j) np.sites.emplace_back(positions[j], static_cast<int>(j));
      std::sort(np.sites.begin(), np.sites.end());
      c->prefixes.push_back(std::move(np));
      pit = c->prefixes.end() - 1;
    }
    const int pi = static_cast<int>(pit - c->prefixes.begin());
    const int rostral = clip(b.rostral_extent, b.target_block);
    const int caudal = clip(b.caudal_extent, b.target_block);
    auto g = std::find_if(c->groups.begin(), c->groups.end(), [&](const Network::Compiled::Group& x) {
      return x.prefix == pi && x.rostral == rostral && x.caudal == caudal;
    });
    if (g == c->groups.end()) {
      Network::Compiled::Group ng;
      ng.prefix = pi;
      ng.rostral = rostral;
      ng.caudal = caudal;
      ng.count = tgt.count;
      ng.lead = tgt.first_unit % kLanes;
      ng.inv_lanes.assign(static_cast<std::size_t>(ng.lead), 0.0);
      for (int i = 0; i < tgt.count; ++i) {
        const int sources = band_sources_in_range(b, positions, src.count, i);
        ng.inv_lanes.push_back(sources > 0 ? 1.0 / static_cast<double>(sources) : 0.0);
      }
      c->groups.push_back(std::move(ng));
      g = c->groups.end() - 1;
    }
    ++g->uses;
    auto& bu = c->updates[update_of[b.target_block]];
    const int gi = static_cast<int>(g - c->groups.begin());
    if (b.weight < 0.0) {
      bu.inh_groups.push_back(gi);
      bu.inh_w.push_back(-b.weight);
    } else {
      bu.exc_groups.push_back(gi);
      bu.exc_w.push_back(b.weight);
    }
  }
  for (const auto& bu : c->updates) {
    if (bu.exc_groups.size() > kMaxTerms || bu.inh_groups.size() > kMaxTerms) {
      throw std::invalid_argument("network block \"" + net.blocks_[bu.block].label + "\": more than " +
                                  std::to_string(kMaxTerms) + " bands of one sign reach it");
    }
  }

  // Explicit synapses, sorted by (sign, target, source): one sum per target, over its sources in
  // increasing order (equal pairs in the order they were added).
  std::vector<Synapse> syn = net.synapses_;
  std::stable_sort(syn.begin(), syn.end(), [](const Synapse& a, const Synapse& b) {
    const bool ia = a.weight < 0.0, ib = b.weight < 0.0;
    if (ia != ib) return ia < ib;
    if (a.target_unit != b.target_unit) return a.target_unit < b.target_unit;
    return a.source_unit < b.source_unit;
  });
  struct TargetList {
    bool inh = false;
    std::vector<int> sources;
    std::vector<double> weights;  // |w|
    std::vector<int> targets;
  };
  std::vector<TargetList> lists;
  for (std::size_t k = 0; k < syn.size(); ++k) {
    const Synapse& s = syn[k];
    const bool inh = s.weight < 0.0;
    if (k == 0 || syn[k - 1].target_unit != s.target_unit || (syn[k - 1].weight < 0.0) != inh) {
      lists.push_back({inh, {}, {}, {s.target_unit}});
    }
    lists.back().sources.push_back(s.source_unit);
    lists.back().weights.push_back(std::abs(s.weight));
    for (auto& bu : c->updates) {
      if (s.target_unit >= bu.first_unit && s.target_unit < bu.first_unit + bu.count) {
        (inh ? bu.inh_synapses : bu.exc_synapses) = true;
      }
    }
  }
  std::vector<TargetList> distinct;
  for (auto& l : lists) {
    auto same = std::find_if(distinct.begin(), distinct.end(), [&](const TargetList& d) {
      return d.inh == l.inh && d.sources == l.sources && d.weights == l.weights;
    });
    if (same == distinct.end())
      distinct.push_back(std::move(l));
    else
      same->targets.push_back(l.targets.front());
  }
  // The lists into vectors of sums, per sign: a list with one target in its target's lane of the
  // target's vector of the unit index (the sums are stored straight into the targets' entries, and
  // a lane without a list gets the 0 of a unit that no synapse of that sign reaches), the shared
  // lists kLanes to a vector, into a scratch run copied to their targets afterwards.
  struct LaneVector {
    bool inh = false;
    int first_unit = -1;  // of the unit-index vector its lanes are; −1 for shared lists
    std::array<const TargetList*, kLanes> lanes{};
  };
  std::vector<LaneVector> lane_vectors;
  for (const bool inh : {false, true}) {
    std::map<int, std::size_t> vector_of;  // first unit → index in lane_vectors
    for (const auto& d : distinct) {
      if (d.inh != inh || d.targets.size() != 1) continue;
      const int first = d.targets.front() / kLanes * kLanes;
      const auto [at, added] = vector_of.try_emplace(first, lane_vectors.size());
      if (added) lane_vectors.push_back({inh, first, {}});
      lane_vectors[at->second].lanes[static_cast<std::size_t>(d.targets.front() - first)] = &d;
    }
    std::size_t in_vector = kLanes;
    for (const auto& d : distinct) {
      if (d.inh != inh || d.targets.size() == 1) continue;
      if (in_vector == kLanes) lane_vectors.push_back({inh, -1, {}}), in_vector = 0;
      lane_vectors.back().lanes[in_vector++] = &d;
    }
  }
  // A vector's rows: each (source, n-th synapse from it) of any of its lanes, in increasing order,
  // so that every lane adds its own list's terms in its own order (a list is sorted by source).
  using Row = std::pair<int, int>;  // source unit, n
  for (const LaneVector& v : lane_vectors) {
    std::array<std::vector<Row>, kLanes> lane_rows;
    std::vector<Row> rows;
    for (std::size_t l = 0; l < kLanes; ++l) {
      if (v.lanes[l] == nullptr) continue;
      const std::vector<int>& sources = v.lanes[l]->sources;
      for (std::size_t j = 0; j < sources.size(); ++j) {
        const int n_th = j > 0 && sources[j - 1] == sources[j] ? lane_rows[l].back().second + 1 : 0;
        lane_rows[l].emplace_back(sources[j], n_th);
      }
      rows.insert(rows.end(), lane_rows[l].begin(), lane_rows[l].end());
    }
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    c->syn_vectors.push_back({static_cast<int>(c->syn_row_source.size()), static_cast<int>(rows.size()), 0});
    std::array<std::size_t, kLanes> next{};  // each lane's next synapse
    for (const Row& r : rows) {
      c->syn_row_source.push_back(r.first);
      for (std::size_t l = 0; l < kLanes; ++l) {
        const bool has = next[l] < lane_rows[l].size() && lane_rows[l][next[l]] == r;
        c->syn_row_weights.push_back(has ? v.lanes[l]->weights[next[l]++] : 0.0);
      }
    }
  }

  // Packs: maximal runs of at least two consecutive blocks shorter than a vector (consecutive
  // updates are adjacent in the unit index).
  for (std::size_t k = 0; k < c->updates.size();) {
    std::size_t end = k;
    while (end < c->updates.size() && c->updates[end].count < kLanes) ++end;
    if (end - k >= 2) {
      Network::Compiled::Pack pk;
      pk.first_unit = c->updates[k].first_unit;
      pk.lead = pk.first_unit % kLanes;
      const int length =
          (pk.lead + c->updates[end - 1].first_unit + c->updates[end - 1].count - pk.first_unit + kLanes - 1) / kLanes *
          kLanes;
      pk.count = c->updates[end - 1].first_unit + c->updates[end - 1].count - pk.first_unit;
      // Lanes outside the pack get harmless constants (they are computed, never stored).
      for (UnitArray* a : {&pk.tau_d, &pk.tau_a}) a->assign(static_cast<std::size_t>(length), 1.0);
      for (UnitArray* a : {&pk.threshold, &pk.gain, &pk.mu, &pk.drive_w})
        a->assign(static_cast<std::size_t>(length), 0.0);
      for (std::size_t b = k; b < end; ++b) {
        auto& bu = c->updates[b];
        bu.pack = static_cast<int>(c->packs.size());
        pk.updates.push_back(static_cast<int>(b));
        for (int j = 0; j < bu.count; ++j) {
          const auto at = static_cast<std::size_t>(pk.lead + bu.first_unit - pk.first_unit + j);
          pk.tau_d[at] = bu.params.tau_d_s;
          pk.tau_a[at] = bu.params.tau_a_s;
          pk.threshold[at] = bu.params.threshold;
          pk.gain[at] = bu.params.gain;
          pk.mu[at] = bu.params.adaptation;
          pk.drive_w[at] = bu.drive_weight;
        }
      }
      c->packs.push_back(std::move(pk));
    }
    k = end == k ? k + 1 : end;
  }

  // Offsets keep each array in the lanes of the units it is read with (the workspace starts on
  // a cache line): the explicit-synapse sums like the units, each group's means like its first
  // target block, each pack's summed inputs like its units.
  auto round_up = [](int x) { return (x + kLanes - 1) / kLanes * kLanes; };
  c->ws_exc = 0;
  c->ws_inh = round_up(n);
  c->ws_scratch_exc = c->ws_inh + round_up(n);
  c->ws_scratch_inh = c->ws_scratch_exc + round_up(c->max_count);
  int off = c->ws_scratch_inh + round_up(c->max_count);
  for (std::size_t k = 0; k < lane_vectors.size(); ++k) {
    const LaneVector& v = lane_vectors[k];
    const int sums = v.inh ? c->ws_inh : c->ws_exc;
    if (v.first_unit >= 0) {
      c->syn_vectors[k].sums = sums + v.first_unit;
      continue;
    }
    c->syn_vectors[k].sums = off;
    for (std::size_t l = 0; l < kLanes; ++l)
      if (v.lanes[l] != nullptr)
        for (int t : v.lanes[l]->targets) c->syn_copies.push_back({off + static_cast<int>(l), sums + t});
    off += kLanes;
  }
  for (auto& g : c->groups) {
    g.mean_offset = off + g.lead;
    off = round_up(g.mean_offset + g.count);
  }
  for (auto& pk : c->packs) {
    pk.ws_exc = off + pk.lead;
    off = round_up(pk.ws_exc + pk.count);
    pk.ws_inh = off + pk.lead;
    off = round_up(pk.ws_inh + pk.count);
  }
  for (auto& p : c->prefixes) {
    p.offset = off;
    off += p.count + 1 + 2 * c->pad + kLanes;  // kLanes of slack for the scan's last vector store
  }
  c->ws_size = off;
  for (const auto& bu : c->updates) {
    if (bu.pack >= 0) continue;
    for (const auto* gs : {&bu.exc_groups, &bu.inh_groups})
      for (int g : *gs) ++c->groups[static_cast<std::size_t>(g)].block_uses;
  }
  for (auto& pk : c->packs) {
    std::vector<std::vector<detail::PackTerm>> by_rank;
    for (int ui : pk.updates) {
      const auto& bu = c->updates[static_cast<std::size_t>(ui)];
      for (int i = 0; i < bu.count; ++i) {
        const int j = bu.first_unit - pk.first_unit + i;
        auto add = [&](const std::vector<int>& groups, const std::vector<double>& weights, int sum) {
          for (std::size_t t = 0; t < groups.size(); ++t) {
            const auto& g = c->groups[static_cast<std::size_t>(groups[t])];
            const int p0 = c->prefixes[static_cast<std::size_t>(g.prefix)].offset + c->pad;  // P[0]
            if (by_rank.size() <= t) by_rank.resize(t + 1);
            by_rank[t].push_back({sum, p0 + i + g.rostral + 1, p0 + i - g.caudal, g.inv_count()[i], weights[t]});
          }
        };
        add(bu.exc_groups, bu.exc_w, pk.ws_exc + j);
        add(bu.inh_groups, bu.inh_w, pk.ws_inh + j);
      }
    }
    for (const auto& rank : by_rank) pk.terms.insert(pk.terms.end(), rank.begin(), rank.end());
  }
  net.compiled_ = std::move(c);
  return net;
}

// ---------------------------------------------------------------------------------------------
// Network

int Network::find_block(const std::string& label) const {
  for (std::size_t b = 0; b < blocks_.size(); ++b) {
    if (blocks_[b].label == label) return static_cast<int>(b);
  }
  return -1;
}

NetworkState Network::initial_state() const {
  const auto n = static_cast<std::size_t>(unit_count());
  NetworkState s;
  s.xi_exc.assign(n, 0.0);
  s.xi_inh.assign(n, 0.0);
  s.adaptation.assign(n, 0.0);
  s.output.assign(n, 0.0);
  s.drive.assign(n, 0.0);
  s.external.assign(n, 0.0);
  s.workspace.assign(compiled_ ? static_cast<std::size_t>(compiled_->ws_size) : 0, 0.0);
  return s;
}

void Network::step(NetworkState& state, double dt) const {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("Network::step: dt must be > 0 s and finite");
  if (!compiled_) throw std::invalid_argument("Network::step: network was not built by NetworkBuilder::build()");
  const Compiled& c = *compiled_;
  if (!(dt < c.min_tau_s))
    throw std::invalid_argument(
        "Network::step: dt = " + std::to_string(dt) +
        " s must be less than every unit time constant (smallest: " + std::to_string(c.min_tau_s) + " s)");
  const auto n = static_cast<std::size_t>(c.n);
  if (state.xi_exc.size() != n || state.xi_inh.size() != n || state.adaptation.size() != n ||
      state.output.size() != n || state.drive.size() != n || state.external.size() != n ||
      state.workspace.size() != static_cast<std::size_t>(c.ws_size)) {
    throw std::invalid_argument("Network::step: state does not belong to this network (use initial_state())");
  }
  double* ws = state.workspace.data();
  double* exc = ws + c.ws_exc;
  double* inh = ws + c.ws_inh;
  const double* u = state.output.data();
  const KernelChoice kernel = current_kernel();
  // A block's band inputs of one sign as kernel terms.
  auto make_terms = [&c](const double* wsp, const std::vector<int>& groups, const std::vector<double>& weights,
                         Term* out) {
    const int nt = static_cast<int>(groups.size());
    for (int t = 0; t < nt; ++t) {
      const auto& g = c.groups[static_cast<std::size_t>(groups[static_cast<std::size_t>(t)])];
      const double w = weights[static_cast<std::size_t>(t)];
      if (g.uses == 1) {
        const double* p = wsp + c.prefixes[static_cast<std::size_t>(g.prefix)].offset + c.pad;  // P[0]
        out[t] = {p + g.rostral + 1, p - g.caudal, g.inv_count(), w};
      } else {
        out[t] = {wsp + g.mean_offset, nullptr, nullptr, w};
      }
    }
    return nt;
  };

  // 1. Synaptic inputs, from the outputs at the start of the step: prefix sums, window means.
  for (const auto& p : c.prefixes) {
    const double* src = u + p.first_unit;
    double* pre = ws + p.offset + c.pad;  // P[0]; P[−pad..0] stay 0 from initial_state()
    if (p.sites.empty()) {
      kernel.scan(src, p.count, pre, c.pad);
    } else {
      // P is a staircase: constant between sites, stepping up by the outputs at each site.
      double run = 0.0;
      int k = 1;  // next P index to write
      for (const auto& [position, j] : p.sites) {
        std::fill(pre + k, pre + position + 1, run);
        k = std::max(k, position + 1);
        run += src[j];
      }
      std::fill(pre + k, pre + p.count + c.pad + 1, run);
    }
  }
  for (const auto& g : c.groups) {
    // Read from an array only by blocks with more than one band on it (packs form their own).
    if (g.uses == 1 || g.block_uses == 0) continue;
    const auto& p = c.prefixes[g.prefix];
    kernel.window(ws + p.offset + c.pad, g.inv_count(), ws + g.mean_offset, g.count, g.rostral, g.caudal);
  }
  // Explicit synapses into the targets they reach.
  if (!c.syn_vectors.empty()) {
    kernel.synapses({c.syn_vectors.data(), static_cast<int>(c.syn_vectors.size()), c.syn_row_source.data(),
                     c.syn_row_weights.data(), c.syn_copies.data(), static_cast<int>(c.syn_copies.size()), u, ws});
  }

  // 2. Advance every unit, pack by pack and block by block; band inputs, brainstem drive and
  // external input are summed into ξ+'s and ξ−'s targets on the way.
  for (const auto& pk : c.packs) {
    const std::size_t f = static_cast<std::size_t>(pk.first_unit);
    const auto lead = static_cast<std::size_t>(pk.lead);
    const PackArgs a{pk.count,
                     pk.lead,
                     dt,
                     pk.tau_d.data() + lead,
                     pk.tau_a.data() + lead,
                     pk.threshold.data() + lead,
                     pk.gain.data() + lead,
                     pk.mu.data() + lead,
                     pk.drive_w.data() + lead,
                     ws,
                     pk.terms.data(),
                     static_cast<int>(pk.terms.size()),
                     exc + pk.first_unit,
                     inh + pk.first_unit,
                     ws + pk.ws_exc,
                     ws + pk.ws_inh,
                     unit_pointers(state, f)};
    kernel.pack(a);
  }
  for (const auto& b : c.updates) {
    if (b.pack >= 0) continue;
    const std::size_t f = static_cast<std::size_t>(b.first_unit);
    BlockArgs a;
    a.count = b.count;
    a.lead = b.first_unit % kLanes;
    a.k = {dt / b.params.tau_d_s, dt / b.params.tau_a_s, b.params.threshold,
           b.params.gain,         b.params.adaptation,   b.drive_weight};
    a.n_exc = make_terms(ws, b.exc_groups, b.exc_w, a.exc);
    a.n_inh = make_terms(ws, b.inh_groups, b.inh_w, a.inh);
    a.extra_exc = b.exc_synapses ? exc + f : nullptr;
    a.extra_inh = b.inh_synapses ? inh + f : nullptr;
    a.units = unit_pointers(state, f);
    a.scratch_exc = ws + c.ws_scratch_exc;
    a.scratch_inh = ws + c.ws_scratch_inh;
    kernel.fn(a);
  }
}

LaneNetworks::LaneNetworks(std::span<const Network* const> networks) {
  require(!networks.empty(), "LaneNetworks: no network");
  const Network& first = *networks.front();
  for (const Network* n : networks) {
    require(n->blocks().size() == first.blocks().size(), "LaneNetworks: the networks have different blocks");
    for (std::size_t b = 0; b < n->blocks().size(); ++b) {
      const Block& x = n->blocks()[b];
      require(x.count == 1 && x.first_unit == static_cast<int>(b) && x.type == first.blocks()[b].type &&
                  x.side == first.blocks()[b].side,
              "LaneNetworks: the networks have different blocks, or blocks of more than one unit");
    }
    require(n->synapses().empty(), "LaneNetworks: a network with explicit synapses");
    for (std::size_t b = 0; b < n->bands().size(); ++b)
      require(n->band_source_positions(static_cast<int>(b)).empty(), "LaneNetworks: a band with source positions");
  }
  lanes_ = static_cast<int>(networks.size());
  stride_ = (lanes_ + kLanes - 1) / kLanes * kLanes;
  units_ = first.unit_count();
  const auto n = static_cast<std::size_t>(stride_ * units_);
  // Lanes past the last network get harmless constants (computed, never read).
  for (UnitArray* a : {&tau_d_, &tau_a_}) a->assign(n, 1.0);
  for (UnitArray* a : {&threshold_, &gain_, &mu_, &drive_w_}) a->assign(n, 0.0);
  min_tau_s_ = std::numeric_limits<double>::infinity();
  for (int k = 0; k < lanes_; ++k) {
    const Network& net = *networks[static_cast<std::size_t>(k)];
    for (int i = 0; i < units_; ++i) {
      const auto at = static_cast<std::size_t>(i * stride_ + k);
      const UnitParams& p = net.params(i);
      tau_d_[at] = p.tau_d_s;
      tau_a_[at] = p.tau_a_s;
      threshold_[at] = p.threshold;
      gain_[at] = p.gain;
      mu_[at] = p.adaptation;
      drive_w_[at] = net.drive_weight(i);
      min_tau_s_ = std::min(min_tau_s_, p.tau_d_s);
      if (p.adaptation > 0.0) min_tau_s_ = std::min(min_tau_s_, p.tau_a_s);
    }
  }
  // Per target and sign, each network's bands in its band order (as Network::step sums them, with
  // the weights it uses), merged into one list that holds every network's list in order: at each
  // slot the source most networks have next.
  using Band = std::pair<int, double>;  // source unit, weight
  for (int i = 0; i < units_; ++i) {
    for (const bool inh : {false, true}) {
      std::vector<std::vector<Band>> lists(static_cast<std::size_t>(lanes_));
      for (int k = 0; k < lanes_; ++k)
        for (const BandProjection& b : networks[static_cast<std::size_t>(k)]->bands())
          if (b.target_block == i && (b.weight < 0.0) == inh)
            lists[static_cast<std::size_t>(k)].push_back({b.source_block, inh ? -b.weight : b.weight});
      std::vector<std::size_t> next(lists.size(), 0);
      for (;;) {
        std::vector<int> votes(static_cast<std::size_t>(units_), 0);
        int best = -1;
        for (std::size_t k = 0; k < lists.size(); ++k) {
          if (next[k] == lists[k].size()) continue;
          const int src = lists[k][next[k]].first;
          if (++votes[static_cast<std::size_t>(src)] > (best < 0 ? 0 : votes[static_cast<std::size_t>(best)]))
            best = src;
        }
        if (best < 0) break;
        const int off = static_cast<int>(weights_.size());
        weights_.resize(weights_.size() + static_cast<std::size_t>(stride_), 0.0);
        for (std::size_t k = 0; k < lists.size(); ++k) {
          if (next[k] == lists[k].size() || lists[k][next[k]].first != best) continue;
          weights_[static_cast<std::size_t>(off) + k] = lists[k][next[k]].second;
          ++next[k];
        }
        slot_source_.push_back(best);
        slot_weights_.push_back(off);
      }
      (inh ? inh_end_ : exc_end_).push_back(static_cast<int>(slot_source_.size()));
    }
  }
}

NetworkState LaneNetworks::initial_state() const {
  const auto n = static_cast<std::size_t>(stride_ * units_);
  NetworkState s;
  for (UnitArray* a : {&s.xi_exc, &s.xi_inh, &s.adaptation, &s.output, &s.drive, &s.external}) a->assign(n, 0.0);
  s.workspace.assign(4 * n, 0.0);  // the summed inputs, then the pack kernel's copy of them
  return s;
}

namespace {
// The unit arrays of a state, in one order, for copying a lane in and out.
std::array<UnitArray*, 6> unit_arrays(NetworkState& s) {
  return {&s.xi_exc, &s.xi_inh, &s.adaptation, &s.output, &s.drive, &s.external};
}
}  // namespace

void LaneNetworks::set_lane(NetworkState& all, int lane, const NetworkState& alone) const {
  auto to = unit_arrays(all);
  auto from = unit_arrays(const_cast<NetworkState&>(alone));
  for (std::size_t a = 0; a < to.size(); ++a)
    for (int i = 0; i < units_; ++i)
      (*to[a])[static_cast<std::size_t>(unit(lane, i))] = (*from[a])[static_cast<std::size_t>(i)];
}

NetworkState LaneNetworks::lane_state(const NetworkState& all, int lane) const {
  NetworkState out;
  auto to = unit_arrays(out);
  auto from = unit_arrays(const_cast<NetworkState&>(all));
  for (std::size_t a = 0; a < to.size(); ++a) {
    to[a]->resize(static_cast<std::size_t>(units_));
    for (int i = 0; i < units_; ++i)
      (*to[a])[static_cast<std::size_t>(i)] = (*from[a])[static_cast<std::size_t>(unit(lane, i))];
  }
  return out;
}

void LaneNetworks::step(NetworkState& state, double dt) const {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw std::invalid_argument("LaneNetworks::step: dt must be > 0 s and finite");
  if (!(dt < min_tau_s_))
    throw std::invalid_argument(
        "LaneNetworks::step: dt = " + std::to_string(dt) +
        " s must be less than every unit time constant (smallest: " + std::to_string(min_tau_s_) + " s)");
  const auto n = static_cast<std::size_t>(stride_ * units_);
  for (UnitArray* a : unit_arrays(state))
    if (a->size() != n) throw std::invalid_argument("LaneNetworks::step: state does not belong to these lanes");
  if (state.workspace.size() != 4 * n)
    throw std::invalid_argument("LaneNetworks::step: state does not belong to these lanes");
  const KernelChoice kernel = current_kernel();
  double* ws = state.workspace.data();
  const LaneTermArgs t{units_,
                       stride_,
                       slot_source_.data(),
                       slot_weights_.data(),
                       exc_end_.data(),
                       inh_end_.data(),
                       weights_.data(),
                       state.output.data(),
                       ws,
                       ws + n};
  kernel.lane_terms(t);
  const PackArgs a{static_cast<int>(n),
                   0,
                   dt,
                   tau_d_.data(),
                   tau_a_.data(),
                   threshold_.data(),
                   gain_.data(),
                   mu_.data(),
                   drive_w_.data(),
                   ws,
                   nullptr,
                   0,
                   ws,
                   ws + n,
                   ws + 2 * n,
                   ws + 3 * n,
                   unit_pointers(state, 0)};
  kernel.pack(a);
}

std::string_view update_kernel_name() { return current_kernel().name; }

std::vector<std::string_view> available_update_kernels() {
  std::vector<std::string_view> out{"default"};
#ifdef ANIMAT_HAVE_ISA_KERNELS
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) out.push_back("avx2");
  if (__builtin_cpu_supports("avx512f")) out.push_back("avx512f");
#endif
  return out;
}

void force_update_kernel(std::string_view name) { current_kernel() = kernel_named(name, "force_update_kernel"); }

std::vector<Synapse> Network::expanded_synapses() const {
  std::vector<Synapse> out;
  for (std::size_t bi = 0; bi < bands_.size(); ++bi) {
    const BandProjection& b = bands_[bi];
    const std::vector<int>& positions = band_positions_[bi];
    const Block& src = blocks_[b.source_block];
    const Block& tgt = blocks_[b.target_block];
    for (int i = 0; i < tgt.count; ++i) {
      const int sources = band_sources_in_range(b, positions, src.count, i);
      if (sources == 0) continue;
      const double w = b.weight / static_cast<double>(sources);
      for (int j = 0; j < src.count; ++j) {
        if (band_reaches(b, positions, j, i)) out.push_back({src.first_unit + j, tgt.first_unit + i, w});
      }
    }
  }
  out.insert(out.end(), synapses_.begin(), synapses_.end());
  return out;
}

}  // namespace animat::neural
