// The per-step kernels, included by network.cpp once per instruction set between
// `#pragma GCC push_options / target(...) / pop_options`, with ANIMAT_KERNEL_NAME and
// ANIMAT_SCAN_NAME defined and ANIMAT_KERNEL_AVX512 set to 1 for the AVX-512 variant. The code
// must be defined here, inside the pragma region (see vec_exp.hpp). Every variant runs the same
// IEEE operations in the same order on each unit, so all produce the same bits.

using detail::fmadd;

// ---------------------------------------------------------------------------------------------
// Prefix sum of src[0..count) into p[1..count], then p[count + 1 .. count + pad] = the total
// (p[−pad..0] are zeros that nothing overwrites; the array has kLanes elements of slack after
// p[count + pad]). The sum runs in blocks of 8: a Hillis–Steele scan inside the block (shifts by
// 1, 2, 4, zeros shifted in), then the carry of the previous blocks is added. The scalar variant
// does exactly these additions in the same order.
#if ANIMAT_KERNEL_AVX512
static void ANIMAT_SCAN_NAME(const double* src, int count, double* p, int pad) {
  const v8d zero{};
  // The carry is a scalar so that the serial chain from block to block is one addition; the
  // in-block scans are independent of it and overlap.
  double carry = 0.0;
  int i = 0;
  for (; i < count; i += kLanes) {
    v8d x;
    if (i + kLanes <= count) {
      std::memcpy(&x, src + i, sizeof x);
    } else {
      const __mmask8 m = static_cast<__mmask8>((1u << (count - i)) - 1u);
      x = static_cast<v8d>(_mm512_maskz_loadu_pd(m, src + i));
    }
    x = x + __builtin_shuffle(x, zero, v8l{8, 0, 1, 2, 3, 4, 5, 6});
    x = x + __builtin_shuffle(x, zero, v8l{8, 8, 0, 1, 2, 3, 4, 5});
    x = x + __builtin_shuffle(x, zero, v8l{8, 8, 8, 8, 0, 1, 2, 3});
    const v8d y = x + carry;
    std::memcpy(p + 1 + i, &y, sizeof y);
    carry = x[7] + carry;
  }
  // From count + 1 on, also over the last vector's lanes past the end: their in-block sums are
  // associated differently and may differ from the total in the last bit.
  const v8d total = zero + carry;
  for (int k = count + 1; k <= count + pad; k += kLanes) std::memcpy(p + k, &total, sizeof total);
  (void)i;
}
#else
static void ANIMAT_SCAN_NAME(const double* src, int count, double* p, int pad) {
  double carry = 0.0;
  for (int i = 0; i < count; i += kLanes) {
    double x[kLanes] = {};
    for (int l = 0; l < kLanes && i + l < count; ++l) x[l] = src[i + l];
    for (int shift : {1, 2, 4}) {
      double y[kLanes];
      for (int l = 0; l < kLanes; ++l) y[l] = x[l] + (l >= shift ? x[l - shift] : 0.0);
      std::memcpy(x, y, sizeof x);
    }
    for (int l = 0; l < kLanes && i + l < count; ++l) p[1 + i + l] = x[l] + carry;
    carry = x[kLanes - 1] + carry;
  }
  for (int k = count + 1; k <= count + pad; ++k) p[k] = carry;
}
#endif

// ---------------------------------------------------------------------------------------------
// Window means of one group: mean[i] = (P[i + r + 1] − P[i − c]) · inv[i], p pointing at P[0].
static void ANIMAT_CAT(ANIMAT_KERNEL_NAME, _window)(const double* __restrict p, const double* __restrict inv,
                                                    double* __restrict mean, int count, int rostral, int caudal) {
  const double* hi = p + rostral + 1;
  const double* lo = p - caudal;
#if ANIMAT_KERNEL_AVX512
  if (count >= kLanes) {
    // Whole vectors; the last one ends at the block's end and overlaps the one before it (the
    // same values are written twice).
    for (int i = 0;; i += kLanes) {
      if (i > count - kLanes) i = count - kLanes;
      v8d h, l, w;
      std::memcpy(&h, hi + i, sizeof h);
      std::memcpy(&l, lo + i, sizeof l);
      std::memcpy(&w, inv + i, sizeof w);
      const v8d m = (h - l) * w;
      std::memcpy(mean + i, &m, sizeof m);
      if (i == count - kLanes) break;
    }
    return;
  }
#endif
  for (int i = 0; i < count; ++i) mean[i] = (hi[i] - lo[i]) * inv[i];
}

// ---------------------------------------------------------------------------------------------
// The unit update of one block.
#if ANIMAT_KERNEL_AVX512
// 8 units at a time, the band inputs summed in registers. The vectors are those of the unit
// index (units 8k .. 8k + 7), not of the block: the per-unit arrays start on a cache line
// (UnitArray), so every load and store of the state is aligned; lanes outside the block are
// masked off (masked loads do not touch them, masked stores leave them alone).
//
// A vector whose units are all silent skips the exp: u is ((1 − e) − ξ−) − μ·ϑ with
// e = exp((Θ − ξ+)·Γ) > 0 and rounding is monotone, so if (1 − ξ−) − μ·ϑ ≤ 0 (inhibited or
// adapted) or Θ − ξ+ ≥ 0 (e ≥ 1) the result is ≤ 0 and u is exactly 0 whatever e is: skipping
// changes no bit.
// a·b + c rounded once: this region is compiled with fp-contract=fast (network.cpp), and a
// product whose only use is one addition is always contracted into a vfmadd. (The intrinsic
// _mm512_fmadd_pd gives the same bits but GCC 12 ties its result to the first operand, adding a
// register copy per call and spilling the exp's constants; measured 8 % slower.) Nothing else in
// this region multiplies straight into an addition, so no other operation is fused; the
// kernels' bit-identity test (Network.BitIdentical) checks it.
static inline v8d fmadd(v8d a, v8d b, v8d c) { return a * b + c; }
// A scalar factor stays a broadcast memory operand of the vfmadd (0 + w would be a real addition).
static inline v8d fmadd(double a, v8d b, v8d c) { return a * b + c; }
// The intrinsic, where the same product feeds two additions: GCC computes such a shared product
// once and then fuses neither (found by Network.BitIdentical: 1 ulp off in u).
static inline v8d fmadd_intrinsic(v8d a, v8d b, v8d c) {
  return static_cast<v8d>(_mm512_fmadd_pd(static_cast<__m512d>(a), static_cast<__m512d>(b), static_cast<__m512d>(c)));
}

// Whole vectors use plain loads and stores (masked stores are slow on some cores, e.g. AMD Zen 4).
template <bool kWhole>
static inline v8d avx512_load(__mmask8 m, const double* p) {
  if constexpr (kWhole) {
    v8d x;
    std::memcpy(&x, p, sizeof x);
    return x;
  } else {
    return static_cast<v8d>(_mm512_maskz_loadu_pd(m, p));
  }
}

template <bool kWhole>
static inline void avx512_store(double* p, __mmask8 m, const v8d& x) {
  if constexpr (kWhole) {
    std::memcpy(p, &x, sizeof x);
  } else {
    _mm512_mask_storeu_pd(p, m, static_cast<__m512d>(x));
  }
}

// One vector's Euler step of ξ+, ξ−, ϑ and u from its summed synaptic inputs. K holds the units'
// constants: a block's (BlockConstants, scalars broadcast as memory operands) or a pack's (one per
// lane); the operations, and so the bits, are the same. The vector starts at unit i of `p`.
template <bool kWhole, class K>
static inline void avx512_advance(const K& k, __mmask8 lanes, v8d s_exc, v8d s_inh, const UnitPointers& p, int i) {
  const double* drive = p.drive + i;
  const double* external = p.external + i;
  double* xi_exc = p.xi_exc + i;
  double* xi_inh = p.xi_inh + i;
  double* theta = p.theta + i;
  double* u = p.u + i;
  const v8d zero{};
  const v8d one = zero + 1.0;
  const v8d dr = avx512_load<kWhole>(lanes, drive);
  const v8d ex = avx512_load<kWhole>(lanes, external);
  const v8d xe0 = avx512_load<kWhole>(lanes, xi_exc);
  const v8d xi0 = avx512_load<kWhole>(lanes, xi_inh);
  const v8d th0 = avx512_load<kWhole>(lanes, theta);
  const v8d u0 = avx512_load<kWhole>(lanes, u);
  const v8d neg_mu = zero - k.mu;
  const v8d in_exc = s_exc + fmadd(k.drive_w, dr, ex);
  const v8d xe = fmadd(k.kd, in_exc - xe0, xe0);
  const v8d xi = fmadd(k.kd, s_inh - xi0, xi0);
  const v8d th = fmadd(k.ka, u0 - th0, th0);
  v8d e = (k.threshold - xe) * k.gain;
  const v8d rest = fmadd_intrinsic(neg_mu, th, one - xi);
  const __mmask8 live = lanes &
                        _mm512_cmp_pd_mask(static_cast<__m512d>(e), static_cast<__m512d>(zero), _CMP_LT_OQ) &
                        _mm512_cmp_pd_mask(static_cast<__m512d>(rest), static_cast<__m512d>(zero), _CMP_GT_OQ);
  v8d un = zero;
  if (live != 0) {
#undef ANIMAT_EXP_CLAMP
// (the maskz forms: GCC 12's plain _mm512_max_pd trips -Wmaybe-uninitialized in its own header)
#define ANIMAT_EXP_CLAMP(x, lo, hi)                                                             \
  x = static_cast<v8d>(_mm512_maskz_min_pd(                                                     \
      0xFF, _mm512_maskz_max_pd(0xFF, static_cast<__m512d>(x), static_cast<__m512d>(lo)),      \
      static_cast<__m512d>(hi)))
    ANIMAT_VEC_EXP(v8d, v8l, e);
#undef ANIMAT_EXP_CLAMP
#define ANIMAT_EXP_CLAMP ANIMAT_EXP_CLAMP_PORTABLE
    const v8d v = fmadd_intrinsic(neg_mu, th, (one - e) - xi);
    un = v > zero ? v : zero;
  }
  avx512_store<kWhole>(xi_exc, lanes, xe);
  avx512_store<kWhole>(xi_inh, lanes, xi);
  avx512_store<kWhole>(theta, lanes, th);
  avx512_store<kWhole>(u, lanes, un);
}

// A term's mean at the vector (see Term).
template <bool kWhole>
static inline v8d avx512_term(const Term& t, __mmask8 lanes, int i) {
  const v8d h = avx512_load<kWhole>(lanes, t.hi + i);
  if (t.lo == nullptr) return h;
  return (h - avx512_load<kWhole>(lanes, t.lo + i)) * avx512_load<kWhole>(lanes, t.inv + i);
}

template <bool kWhole>
static inline void avx512_update(const BlockArgs& a, int i, __mmask8 lanes) {
  const v8d zero{};
  v8d s_exc = a.extra_exc ? avx512_load<kWhole>(lanes, a.extra_exc + i) : zero;
  v8d s_inh = a.extra_inh ? avx512_load<kWhole>(lanes, a.extra_inh + i) : zero;
  for (int t = 0; t < a.n_exc; ++t) s_exc = fmadd(a.exc[t].w, avx512_term<kWhole>(a.exc[t], lanes, i), s_exc);
  for (int t = 0; t < a.n_inh; ++t) s_inh = fmadd(a.inh[t].w, avx512_term<kWhole>(a.inh[t], lanes, i), s_inh);
  avx512_advance<kWhole>(a.k, lanes, s_exc, s_inh, a.units, i);
}

// A pack's vector: the constants of each lane's own unit (Euler factors from its time constants:
// the same division as the block path's, one rounding).
struct PackLanes {
  v8d kd, ka, threshold, gain, mu, drive_w;
};

template <bool kWhole>
static inline void avx512_pack_update(const PackArgs& a, int i, __mmask8 lanes) {
  const v8d dt = v8d{} + a.dt;
  const PackLanes k{dt / avx512_load<kWhole>(lanes, a.tau_d + i), dt / avx512_load<kWhole>(lanes, a.tau_a + i),
                    avx512_load<kWhole>(lanes, a.threshold + i),  avx512_load<kWhole>(lanes, a.gain + i),
                    avx512_load<kWhole>(lanes, a.mu + i),         avx512_load<kWhole>(lanes, a.drive_w + i)};
  avx512_advance<kWhole>(k, lanes, avx512_load<kWhole>(lanes, a.s_exc + i), avx512_load<kWhole>(lanes, a.s_inh + i),
                         a.units, i);
}

// The vectors from the one holding unit 0 (lead lanes before it) to the one holding unit
// count − 1; only the first and the last may be partial.
template <class Args, class Whole, class Part>
static inline void avx512_for_vectors(const Args& a, Whole whole, Part part) {
  for (int i = -a.lead; i < a.count; i += kLanes) {
    const int lo = i < 0 ? -i : 0;
    const int hi = a.count - i < kLanes ? a.count - i : kLanes;
    const __mmask8 lanes = static_cast<__mmask8>(((1u << hi) - 1u) & ~((1u << lo) - 1u));
    if (lanes == 0xFF) {
      whole(a, i, lanes);
    } else {
      part(a, i, lanes);
    }
  }
}

#endif

// Sums a block's inputs into the scratch arrays, in the order the vector kernel uses.
static void ANIMAT_CAT(ANIMAT_KERNEL_NAME, _sum)(int count, const double* extra, const Term* terms, int n_terms,
                                                 double* acc) {
  if (extra == nullptr) {
    std::fill_n(acc, count, 0.0);
  } else if (extra != acc) {
    std::copy_n(extra, count, acc);
  }
  for (int t = 0; t < n_terms; ++t) {
    const Term& term = terms[t];
    const double wt = term.w;
    if (term.lo == nullptr) {
      for (int i = 0; i < count; ++i) acc[i] = fmadd(wt, term.hi[i], acc[i]);
    } else {
      for (int i = 0; i < count; ++i) acc[i] = fmadd(wt, (term.hi[i] - term.lo[i]) * term.inv[i], acc[i]);
    }
  }
}

// The per-unit loop, for the AVX2 and baseline variants (GCC vectorises it; restrict only holds
// reliably on parameters, hence a function of its own): a block's, with its constants
// (kPerUnit false, the per-unit constant arrays unused), or a pack's, each unit with its own
// (the Euler factors from its time constants: the same division as the block path's).
template <bool kPerUnit>
static void ANIMAT_CAT(ANIMAT_KERNEL_NAME, _units)(int count, const BlockConstants& kref, double dt,
                                                   const double* __restrict tau_d, const double* __restrict tau_a,
                                                   const double* __restrict threshold,
                                                   const double* __restrict gain, const double* __restrict mu,
                                                   const double* __restrict drive_w,
                                                   const double* __restrict syn_exc, const double* __restrict syn_inh,
                                                   const double* __restrict drive, const double* __restrict external,
                                                   double* __restrict xi_exc, double* __restrict xi_inh,
                                                   double* __restrict theta, double* __restrict u) {
  const BlockConstants kb = kref;
  for (int i = 0; i < count; ++i) {
    BlockConstants k = kb;
    if constexpr (kPerUnit) k = {dt / tau_d[i], dt / tau_a[i], threshold[i], gain[i], mu[i], drive_w[i]};
    const double in_exc = syn_exc[i] + fmadd(k.drive_w, drive[i], external[i]);
    const double xe = fmadd(k.kd, in_exc - xi_exc[i], xi_exc[i]);
    const double xi = fmadd(k.kd, syn_inh[i] - xi_inh[i], xi_inh[i]);
    const double th = fmadd(k.ka, u[i] - theta[i], theta[i]);
    double e = (k.threshold - xe) * k.gain;
    ANIMAT_VEC_EXP(double, std::int64_t, e);
    const double v = fmadd(-k.mu, th, (1.0 - e) - xi);
    xi_exc[i] = xe;
    xi_inh[i] = xi;
    theta[i] = th;
    u[i] = v > 0.0 ? v : 0.0;
  }
}

static void ANIMAT_KERNEL_NAME(const BlockArgs& a) {
#if ANIMAT_KERNEL_AVX512
  avx512_for_vectors(
      a, [](const BlockArgs& x, int i, __mmask8 m) { avx512_update<true>(x, i, m); },
      [](const BlockArgs& x, int i, __mmask8 m) { avx512_update<false>(x, i, m); });
  return;
#endif
  ANIMAT_CAT(ANIMAT_KERNEL_NAME, _sum)(a.count, a.extra_exc, a.exc, a.n_exc, a.scratch_exc);
  ANIMAT_CAT(ANIMAT_KERNEL_NAME, _sum)(a.count, a.extra_inh, a.inh, a.n_inh, a.scratch_inh);
  const UnitPointers& p = a.units;
  ANIMAT_CAT(ANIMAT_KERNEL_NAME, _units)<false>(a.count, a.k, 0.0, nullptr, nullptr, nullptr, nullptr, nullptr, nullptr,
                                                a.scratch_exc, a.scratch_inh, p.drive, p.external, p.xi_exc, p.xi_inh,
                                                p.theta, p.u);
}

// Blocks shorter than a vector, consecutive in the unit index (the walking CPG's, a one-segment
// chain's), advanced together: first each unit's inputs, in the order of the block path (onto the
// explicit-synapse sum, which is 0 where no synapse reaches, one fmadd per band in band order,
// each mean formed as the window kernel forms it), then the units, each with its own constants
// (AVX-512: whole vectors instead of a partial one per block).
static void ANIMAT_CAT(ANIMAT_KERNEL_NAME, _pack)(const PackArgs& a) {
  std::copy_n(a.extra_exc, a.count, a.s_exc);
  std::copy_n(a.extra_inh, a.count, a.s_inh);
  double* ws = a.ws;
  for (int t = 0; t < a.n_terms; ++t) {
    const detail::PackTerm& p = a.terms[t];
    ws[p.sum] = fmadd(p.w, (ws[p.hi] - ws[p.lo]) * p.inv, ws[p.sum]);
  }
#if ANIMAT_KERNEL_AVX512
  avx512_for_vectors(
      a, [](const PackArgs& x, int i, __mmask8 m) { avx512_pack_update<true>(x, i, m); },
      [](const PackArgs& x, int i, __mmask8 m) { avx512_pack_update<false>(x, i, m); });
  return;
#endif
  const UnitPointers& p = a.units;
  ANIMAT_CAT(ANIMAT_KERNEL_NAME, _units)<true>(a.count, BlockConstants{}, a.dt, a.tau_d, a.tau_a, a.threshold, a.gain,
                                               a.mu, a.drive_w, a.s_exc, a.s_inh, p.drive, p.external, p.xi_exc,
                                               p.xi_inh, p.theta, p.u);
}

// ---------------------------------------------------------------------------------------------
// The explicit synapses, a vector of sums at a time: each lane's sum from 0 over the rows in
// order, the product rounded before the addition (as the sum of one target alone). In a row
// where a lane has no synapse its weight is 0, and adding 0 · u changes no bit: the product is
// ±0 (outputs are finite), and s + ±0 = s for every s but −0, which no sum is (it starts at +0 and
// adds products of |w| ≥ 0 and outputs u ≥ 0).
static void ANIMAT_CAT(ANIMAT_KERNEL_NAME, _synapses)(const SynapseArgs& a) {
  for (int v = 0; v < a.n_vectors; ++v) {
    const detail::SynapseVector& sv = a.vectors[v];
#if ANIMAT_KERNEL_AVX512
    v8d sum{};
    for (int r = sv.first; r < sv.first + sv.count; ++r) {
      v8d w;
      std::memcpy(&w, a.row_weights + static_cast<std::size_t>(r) * kLanes, sizeof w);
      v8d product = w * a.u[a.row_source[r]];
      // This region fuses a product that feeds an addition (fp-contract, see fmadd above): the
      // empty asm hands the product over rounded.
      __asm__("" : "+v"(product));
      sum = sum + product;
    }
    std::memcpy(a.ws + sv.sums, &sum, sizeof sum);
#else
    // (a 64-byte vector type would live in memory here: narrower registers, lane by lane)
    double sum[kLanes] = {};
    for (int r = sv.first; r < sv.first + sv.count; ++r) {
      const double x = a.u[a.row_source[r]];
      const double* w = a.row_weights + static_cast<std::size_t>(r) * kLanes;
      for (int l = 0; l < kLanes; ++l) sum[l] = sum[l] + w[l] * x;
    }
    std::copy_n(sum, kLanes, a.ws + sv.sums);
#endif
  }
  for (int k = 0; k < a.n_copies; ++k) a.ws[a.copies[k].to] = a.ws[a.copies[k].from];
}

// ---------------------------------------------------------------------------------------------
// LaneNetworks' band inputs, each lane's from 0 in its slots' order: acc = fmadd(w, u_src + 0, acc)
// per slot and lane. Alone, a one-unit source block's prefix sums are P[1] = P[2] = u + 0 (the
// scan's additions of zeros: −0 becomes +0) and P[0] = P[−1] = 0, so the band's mean
// (P[r + 1] − P[−c]) · 1 with r, c ≤ 1 after clipping is u + 0 exactly: the same fmadd.
// One target's sum over its slots [first, end), from 0, in every lane; the sum of a vector of lanes
// stays in a register over the slots.
static void ANIMAT_CAT(ANIMAT_KERNEL_NAME, _lane_sum)(const LaneTermArgs& a, int first, int end,
                                                      double* __restrict acc) {
  const auto stride = static_cast<std::size_t>(a.stride);
#if ANIMAT_KERNEL_AVX512
  for (std::size_t k = 0; k < stride; k += kLanes) {
    v8d sum{};
    for (int s = first; s < end; ++s) {
      v8d x, w;
      std::memcpy(&x, a.u + static_cast<std::size_t>(a.slot_source[s]) * stride + k, sizeof x);
      std::memcpy(&w, a.weights + static_cast<std::size_t>(a.slot_weights[s]) + k, sizeof w);
      sum = fmadd(w, x + 0.0, sum);
    }
    std::memcpy(acc + k, &sum, sizeof sum);
  }
#else
  std::fill_n(acc, stride, 0.0);
  for (int s = first; s < end; ++s) {
    const double* __restrict x = a.u + static_cast<std::size_t>(a.slot_source[s]) * stride;
    const double* __restrict w = a.weights + static_cast<std::size_t>(a.slot_weights[s]);
    for (std::size_t k = 0; k < stride; ++k) acc[k] = fmadd(w[k], x[k] + 0.0, acc[k]);
  }
#endif
}

static void ANIMAT_CAT(ANIMAT_KERNEL_NAME, _lane_terms)(const LaneTermArgs& a) {
  const auto stride = static_cast<std::size_t>(a.stride);
  int first = 0;
  for (int i = 0; i < a.units; ++i) {
    ANIMAT_CAT(ANIMAT_KERNEL_NAME, _lane_sum)(a, first, a.exc_end[i], a.acc_exc + static_cast<std::size_t>(i) * stride);
    ANIMAT_CAT(ANIMAT_KERNEL_NAME, _lane_sum)(a, a.exc_end[i], a.inh_end[i],
                                              a.acc_inh + static_cast<std::size_t>(i) * stride);
    first = a.inh_end[i];
  }
}
