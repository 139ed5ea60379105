#include "animat/neural/network.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#include <immintrin.h>
#endif
#include <stdexcept>

#include "vec_exp.hpp"

namespace animat::neural {

namespace detail {
// A run of explicit synapses from one source to consecutive targets.
struct SynapseRun {
  int source = 0;
  int target_first = 0;
  int length = 0;
  int weight_offset = 0;
};
}  // namespace detail

// What the optimised step iterates over, derived once from the bands and synapses.
struct Network::Compiled {
  int n = 0;
  // Units of a block share their parameters, so the update runs block by block with the
  // constants in registers (fewer loads, and the per-unit arrays stay out of the cache).
  struct BlockUpdate {
    int first_unit = 0;
    int count = 0;
    UnitParams params;
    double drive_weight = 0.0;
  };
  std::vector<BlockUpdate> updates;

  // Prefix sums of u over a source block, padded by `pad` on both sides with the clamped end
  // values, so a window sum is P[i + r + 1] − P[i − c] without any branch at the chain ends.
  struct Prefix {
    int source_block = 0;
    int first_unit = 0;
    int count = 0;   // length of the summed array (the target block's count)
    int offset = 0;  // in the workspace, of the padded array's element −pad
    // Sites: source unit j is added at position positions[j] of a zeroed array of `count`
    // elements (at workspace offset scatter_offset) before summing. Empty: the block itself.
    std::vector<int> positions;
    int scatter_offset = 0;
  };
  // Prefix sums of blocks of equal length are computed together: the serial dependency of a
  // running sum is then overlapped across up to kPrefixBatch independent chains.
  static constexpr int kPrefixBatch = 8;
  struct PrefixBatch {
    int count = 0;
    std::vector<int> prefixes;
  };
  // Bands sharing source block and extents share one mean; each then adds |w|·mean to its
  // targets (or stores it, when it is the first input written to that target range).
  struct Term {
    int target_first = 0;
    bool inhibitory = false;
    bool assign = false;
    double abs_weight = 0.0;
  };
  struct Group {
    int prefix = 0;
    int rostral = 0;
    int caudal = 0;
    std::vector<double> inv_count;  // 1 / (number of sources in range) per target position
    std::vector<Term> terms;
  };
  struct Range {
    int first = 0;
    int count = 0;
  };
  using Run = detail::SynapseRun;

  int pad = 0;
  std::vector<Prefix> prefixes;
  std::vector<PrefixBatch> batches;
  std::vector<Group> groups;
  std::vector<Range> zero_exc, zero_inh;  // synaptic input ranges that no band writes
  std::vector<Run> exc_runs, inh_runs;
  std::vector<double> run_weights;  // |w|
  int max_count = 0;

  // Workspace layout.
  int ws_exc = 0, ws_inh = 0, ws_mean = 0, ws_size = 0;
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

// The hot loops. Each is cloned for AVX-512, AVX2 and the baseline ISA; all clones execute the
// same IEEE operations in the same order per element (no FMA: -ffp-contract=off), so they agree
// bit for bit and the binary still runs on a CPU without AVX2.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define ANIMAT_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define ANIMAT_CLONES
#endif

template <int K>
void prefix_batch(const double* const* src, double* const* dst, int count, int pad) {
  // dst[k] points at element −pad of its padded array.
  double acc[K];
  for (int k = 0; k < K; ++k) {
    acc[k] = 0.0;
    for (int q = 0; q <= pad; ++q) dst[k][q] = 0.0;
  }
  for (int j = 0; j < count; ++j) {
    for (int k = 0; k < K; ++k) {
      acc[k] += src[k][j];
      dst[k][pad + j + 1] = acc[k];
    }
  }
  for (int k = 0; k < K; ++k) {
    for (int q = 0; q < pad; ++q) dst[k][pad + count + 1 + q] = acc[k];
  }
}

void prefix_batch_n(int k, const double* const* src, double* const* dst, int count, int pad) {
  switch (k) {
    case 1: prefix_batch<1>(src, dst, count, pad); break;
    case 2: prefix_batch<2>(src, dst, count, pad); break;
    case 3: prefix_batch<3>(src, dst, count, pad); break;
    case 4: prefix_batch<4>(src, dst, count, pad); break;
    case 5: prefix_batch<5>(src, dst, count, pad); break;
    case 6: prefix_batch<6>(src, dst, count, pad); break;
    case 7: prefix_batch<7>(src, dst, count, pad); break;
    default: prefix_batch<8>(src, dst, count, pad); break;
  }
}

ANIMAT_CLONES
void window_mean(const double* __restrict p, const double* __restrict inv_count, double* __restrict mean, int count,
                 int rostral, int caudal) {
  const double* hi = p + rostral + 1;
  const double* lo = p - caudal;
  for (int i = 0; i < count; ++i) mean[i] = (hi[i] - lo[i]) * inv_count[i];
}

ANIMAT_CLONES
void add_scaled(double* __restrict dst, const double* __restrict mean, double w, int count) {
  for (int i = 0; i < count; ++i) dst[i] += w * mean[i];
}

ANIMAT_CLONES
void store_scaled(double* __restrict dst, const double* __restrict mean, double w, int count) {
  for (int i = 0; i < count; ++i) dst[i] = w * mean[i];
}

// One block: Θ, Γ, μ, the drive weight and the Euler factors are the same for all its units.
using v8d = double __attribute__((vector_size(64)));
using v8l = std::int64_t __attribute__((vector_size(64)));
constexpr int kLanes = 8;

struct BlockConstants {
  double kd, ka, threshold, gain, mu, drive_w;
};

// The update kernel, compiled for AVX-512, AVX2 and the baseline ISA and picked once at start-up
// (target_clones cannot be used: it clones after GCC has lowered the vector compares for the
// baseline ISA).
#define ANIMAT_KERNEL_AVX512 0
#define ANIMAT_KERNEL_NAME update_block_default
#include "update_kernel.inc"
#undef ANIMAT_KERNEL_NAME
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define ANIMAT_HAVE_ISA_KERNELS 1
#pragma GCC push_options
#pragma GCC target("avx2")
#define ANIMAT_KERNEL_NAME update_block_avx2
#include "update_kernel.inc"
#undef ANIMAT_KERNEL_NAME
#pragma GCC pop_options
#undef ANIMAT_KERNEL_AVX512
#define ANIMAT_KERNEL_AVX512 1
#pragma GCC push_options
#pragma GCC target("avx512f")
#define ANIMAT_KERNEL_NAME update_block_avx512
#include "update_kernel.inc"
#undef ANIMAT_KERNEL_NAME
#pragma GCC pop_options
#endif

using UpdateKernel = void (*)(int, const BlockConstants&, const double*, const double*, const double*,
                              const double*, double*, double*, double*, double*);

struct KernelChoice {
  const char* name;
  UpdateKernel fn;
};

KernelChoice best_update_kernel() {
#ifdef ANIMAT_HAVE_ISA_KERNELS
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return {"avx512f", update_block_avx512};
  if (__builtin_cpu_supports("avx2")) return {"avx2", update_block_avx2};
#endif
  return {"default", update_block_default};
}

KernelChoice update_kernel = best_update_kernel();

void add_runs(const std::vector<detail::SynapseRun>& runs, const double* __restrict weights,
              const double* __restrict u, double* __restrict dst) {
  for (const auto& r : runs) {
    const double us = u[r.source];
    const double* w = weights + r.weight_offset;
    double* d = dst + r.target_first;
    for (int k = 0; k < r.length; ++k) d[k] += w[k] * us;
  }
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
      require(p >= 0 && p < t.count, what + "source position " + std::to_string(p) + " out of range [0, " +
                                         std::to_string(t.count) + ")");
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
  require(synapse.source_unit >= 0 && synapse.source_unit < n,
          "synapse: source_unit " + std::to_string(synapse.source_unit) + " out of range [0, " + std::to_string(n) + ")");
  require(synapse.target_unit >= 0 && synapse.target_unit < n,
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
  for (const Block& blk : net.blocks_) {
    if (blk.count == 0) continue;
    c->updates.push_back({blk.first_unit, blk.count, net.unit_params_[blk.first_unit], net.drive_weight_[blk.first_unit]});
  }

  // A window reaching past the chain ends is the same as one clipped at them: clipping the extents
  // to the block length keeps the padding (and the workspace) small whatever extents are asked for.
  auto clip = [&](int extent, int block) { return std::min(extent, net.blocks_[block].count); };
  for (const auto& b : net.bands_) {
    c->pad = std::max({c->pad, clip(b.rostral_extent, b.target_block) + 1, clip(b.caudal_extent, b.target_block) + 1});
  }
  // One prefix array per (source block, positions), one group per (prefix, extents).
  std::vector<bool> exc_written(net.blocks_.size(), false), inh_written(net.blocks_.size(), false);
  for (std::size_t bi = 0; bi < net.bands_.size(); ++bi) {
    const BandProjection& b = net.bands_[bi];
    const std::vector<int>& positions = net.band_positions_[bi];
    const Block& src = net.blocks_[b.source_block];
    const Block& tgt = net.blocks_[b.target_block];
    auto pit = std::find_if(c->prefixes.begin(), c->prefixes.end(), [&](const Network::Compiled::Prefix& x) {
      return x.source_block == b.source_block && x.positions == positions;
    });
    if (pit == c->prefixes.end()) {
      Network::Compiled::Prefix np;
      np.source_block = b.source_block;
      np.first_unit = src.first_unit;
      np.count = tgt.count;
      np.positions = positions;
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
      for (int i = 0; i < tgt.count; ++i) {
        const int sources = band_sources_in_range(b, positions, src.count, i);
        ng.inv_count.push_back(sources > 0 ? 1.0 / static_cast<double>(sources) : 0.0);
      }
      c->groups.push_back(std::move(ng));
      g = c->groups.end() - 1;
    }
    const bool inh = b.weight < 0.0;
    auto& written = inh ? inh_written : exc_written;
    g->terms.push_back({tgt.first_unit, inh, !written[b.target_block], std::abs(b.weight)});
    written[b.target_block] = true;
    c->max_count = std::max(c->max_count, tgt.count);
  }
  for (std::size_t bi = 0; bi < net.blocks_.size(); ++bi) {
    const Block& blk = net.blocks_[bi];
    if (blk.count == 0) continue;
    if (!exc_written[bi]) c->zero_exc.push_back({blk.first_unit, blk.count});
    if (!inh_written[bi]) c->zero_inh.push_back({blk.first_unit, blk.count});
  }
  // A term stores only if it comes before every other term writing the same range, in the order
  // the step runs them: groups in order, terms in order. That is the order they were made in.
  for (std::size_t pi = 0; pi < c->prefixes.size(); ++pi) {
    const int count = c->prefixes[pi].count;
    auto it = std::find_if(c->batches.begin(), c->batches.end(), [&](const Network::Compiled::PrefixBatch& x) {
      return x.count == count && static_cast<int>(x.prefixes.size()) < Network::Compiled::kPrefixBatch;
    });
    if (it == c->batches.end()) {
      c->batches.push_back({count, {}});
      it = c->batches.end() - 1;
    }
    it->prefixes.push_back(static_cast<int>(pi));
  }

  // Explicit synapses, sorted by (sign, source, target) into runs of consecutive targets. The
  // order is fixed here, so the sums are the same at every step and in every copy.
  std::vector<Synapse> syn = net.synapses_;
  std::stable_sort(syn.begin(), syn.end(), [](const Synapse& a, const Synapse& b) {
    const bool ia = a.weight < 0.0, ib = b.weight < 0.0;
    if (ia != ib) return ia < ib;
    if (a.source_unit != b.source_unit) return a.source_unit < b.source_unit;
    return a.target_unit < b.target_unit;
  });
  for (std::size_t k = 0; k < syn.size(); ++k) {
    const Synapse& s = syn[k];
    const bool inh = s.weight < 0.0;
    auto& runs = inh ? c->inh_runs : c->exc_runs;
    const bool extend = k > 0 && !runs.empty() && (syn[k - 1].weight < 0.0) == inh &&
                        syn[k - 1].source_unit == s.source_unit && syn[k - 1].target_unit + 1 == s.target_unit;
    if (extend) {
      ++runs.back().length;
    } else {
      runs.push_back({s.source_unit, s.target_unit, 1, static_cast<int>(c->run_weights.size())});
    }
    c->run_weights.push_back(std::abs(s.weight));
  }

  c->ws_exc = 0;
  c->ws_inh = n;
  c->ws_mean = 2 * n;
  int off = 2 * n + c->max_count;
  for (auto& p : c->prefixes) {
    p.offset = off;
    off += p.count + 1 + 2 * c->pad;
    if (!p.positions.empty()) {
      p.scatter_offset = off;
      off += p.count;
    }
  }
  c->ws_size = off;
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
  const auto n = static_cast<std::size_t>(c.n);
  if (state.xi_exc.size() != n || state.xi_inh.size() != n || state.adaptation.size() != n ||
      state.output.size() != n || state.drive.size() != n || state.external.size() != n ||
      state.workspace.size() != static_cast<std::size_t>(c.ws_size)) {
    throw std::invalid_argument("Network::step: state does not belong to this network (use initial_state())");
  }
  double* ws = state.workspace.data();
  double* exc = ws + c.ws_exc;
  double* inh = ws + c.ws_inh;
  double* mean = ws + c.ws_mean;
  const double* u = state.output.data();

  // 1. Synaptic inputs, from the outputs at the start of the step.
  for (const auto& batch : c.batches) {
    const double* src[Compiled::kPrefixBatch];
    double* dst[Compiled::kPrefixBatch];
    const int k = static_cast<int>(batch.prefixes.size());
    for (int q = 0; q < k; ++q) {
      const auto& p = c.prefixes[batch.prefixes[q]];
      if (p.positions.empty()) {
        src[q] = u + p.first_unit;
      } else {
        double* scatter = ws + p.scatter_offset;
        std::fill_n(scatter, p.count, 0.0);
        for (std::size_t j = 0; j < p.positions.size(); ++j) scatter[p.positions[j]] += u[p.first_unit + static_cast<int>(j)];
        src[q] = scatter;
      }
      dst[q] = ws + p.offset;
    }
    prefix_batch_n(k, src, dst, batch.count, c.pad);
  }
  for (const auto& r : c.zero_exc) std::fill_n(exc + r.first, r.count, 0.0);
  for (const auto& r : c.zero_inh) std::fill_n(inh + r.first, r.count, 0.0);
  for (const auto& g : c.groups) {
    const auto& p = c.prefixes[g.prefix];
    window_mean(ws + p.offset + c.pad, g.inv_count.data(), mean, p.count, g.rostral, g.caudal);
    for (const auto& t : g.terms) {
      double* dst = (t.inhibitory ? inh : exc) + t.target_first;
      if (t.assign) {
        store_scaled(dst, mean, t.abs_weight, p.count);
      } else {
        add_scaled(dst, mean, t.abs_weight, p.count);
      }
    }
  }
  add_runs(c.exc_runs, c.run_weights.data(), u, exc);
  add_runs(c.inh_runs, c.run_weights.data(), u, inh);

  // 2. Advance every unit, block by block; brainstem drive and external input join ξ+'s target here.
  for (const auto& b : c.updates) {
    const std::size_t f = static_cast<std::size_t>(b.first_unit);
    const BlockConstants k{dt / b.params.tau_d_s, dt / b.params.tau_a_s, b.params.threshold,
                           b.params.gain,         b.params.adaptation,     b.drive_weight};
    update_kernel.fn(b.count, k, exc + f, inh + f, state.drive.data() + f,
                 state.external.data() + f, state.xi_exc.data() + f, state.xi_inh.data() + f,
                 state.adaptation.data() + f, state.output.data() + f);
  }
}

std::string_view update_kernel_name() { return update_kernel.name; }

std::vector<std::string_view> available_update_kernels() {
  std::vector<std::string_view> out{"default"};
#ifdef ANIMAT_HAVE_ISA_KERNELS
  if (__builtin_cpu_supports("avx2")) out.push_back("avx2");
  if (__builtin_cpu_supports("avx512f")) out.push_back("avx512f");
#endif
  return out;
}

void force_update_kernel(std::string_view name) {
  if (name == "default") {
    update_kernel = {"default", update_block_default};
    return;
  }
#ifdef ANIMAT_HAVE_ISA_KERNELS
  if (name == "avx2" && __builtin_cpu_supports("avx2")) {
    update_kernel = {"avx2", update_block_avx2};
    return;
  }
  if (name == "avx512f" && __builtin_cpu_supports("avx512f")) {
    update_kernel = {"avx512f", update_block_avx512};
    return;
  }
#endif
  throw std::invalid_argument("force_update_kernel: \"" + std::string(name) + "\" is not available on this CPU");
}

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
