// The per-step kernels, included by network.cpp once per instruction set between
// `#pragma GCC push_options / target(...) / pop_options`, with ANIMAT_KERNEL_NAME and
// ANIMAT_SCAN_NAME defined and ANIMAT_KERNEL_AVX512 set to 1 for the AVX-512 variant. The code
// must be defined here, inside the pragma region (see vec_exp.hpp). Every variant runs the same
// IEEE operations in the same order on each unit, so all produce the same bits.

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
// 8 units at a time, the band inputs summed in registers. A vector of units that are all silent
// skips the exp: u is ((1 − e) − ξ−) − μ·ϑ with e = exp((Θ − ξ+)·Γ) > 0 and rounding is
// monotone, so if (1 − ξ−) − μ·ϑ ≤ 0 (inhibited or adapted) or Θ − ξ+ ≥ 0 (e ≥ 1) the result is
// ≤ 0 and u is exactly 0 whatever e is: skipping changes no bit. Neighbouring segments are in
// nearly the same phase, so in a travelling wave about 40 % of the vectors are skipped.
static inline void avx512_eval(const BlockArgs& a, int i, v8d& xe, v8d& xi, v8d& th, v8d& un) {
  const BlockConstants& k = a.k;
  const v8d zero{};
  const v8d one = zero + 1.0;
  v8d s_exc = zero, s_inh = zero;
  if (a.extra_exc) std::memcpy(&s_exc, a.extra_exc + i, sizeof(v8d));
  if (a.extra_inh) std::memcpy(&s_inh, a.extra_inh + i, sizeof(v8d));
  for (int t = 0; t < a.n_exc; ++t) {
    v8d m;
    std::memcpy(&m, a.exc_mean[t] + i, sizeof m);
    s_exc = s_exc + a.exc_w[t] * m;
  }
  for (int t = 0; t < a.n_inh; ++t) {
    v8d m;
    std::memcpy(&m, a.inh_mean[t] + i, sizeof m);
    s_inh = s_inh + a.inh_w[t] * m;
  }
  v8d xe0, xi0, th0, u0, dr, ex;
  std::memcpy(&dr, a.drive + i, sizeof(v8d));
  std::memcpy(&ex, a.external + i, sizeof(v8d));
  std::memcpy(&xe0, a.xi_exc + i, sizeof(v8d));
  std::memcpy(&xi0, a.xi_inh + i, sizeof(v8d));
  std::memcpy(&th0, a.theta + i, sizeof(v8d));
  std::memcpy(&u0, a.u + i, sizeof(v8d));
  const v8d in_exc = s_exc + (k.drive_w * dr + ex);
  xe = xe0 + k.kd * (in_exc - xe0);
  xi = xi0 + k.kd * (s_inh - xi0);
  th = th0 + k.ka * (u0 - th0);
  v8d e = (k.threshold - xe) * k.gain;
  const v8d rest = (one - xi) - k.mu * th;
  const __mmask8 live = _mm512_cmp_pd_mask(static_cast<__m512d>(e), static_cast<__m512d>(zero), _CMP_LT_OQ) &
                        _mm512_cmp_pd_mask(static_cast<__m512d>(rest), static_cast<__m512d>(zero), _CMP_GT_OQ);
  un = zero;
  if (live != 0) {
    ANIMAT_VEC_EXP(v8d, v8l, e);
    const v8d v = ((one - e) - xi) - k.mu * th;
    un = v > zero ? v : zero;
  }
}

static inline void avx512_store(const BlockArgs& a, int i, const v8d& xe, const v8d& xi, const v8d& th,
                                const v8d& un) {
  std::memcpy(a.xi_exc + i, &xe, sizeof(v8d));
  std::memcpy(a.xi_inh + i, &xi, sizeof(v8d));
  std::memcpy(a.theta + i, &th, sizeof(v8d));
  std::memcpy(a.u + i, &un, sizeof(v8d));
}
#endif

// Sums a block's inputs into the scratch arrays, in the order the vector kernel uses.
static void ANIMAT_CAT(ANIMAT_KERNEL_NAME, _sum)(int count, const double* extra, const double* const* mean, const double* w,
                                     int terms, double* acc) {
  if (extra == nullptr) {
    std::fill_n(acc, count, 0.0);
  } else if (extra != acc) {
    std::copy_n(extra, count, acc);
  }
  for (int t = 0; t < terms; ++t) {
    const double* m = mean[t];
    const double wt = w[t];
    for (int i = 0; i < count; ++i) acc[i] = acc[i] + wt * m[i];
  }
}

// The per-unit loop, for blocks shorter than a vector and for the AVX2 and baseline variants
// (GCC vectorises it; restrict only holds reliably on parameters, hence a function of its own).
static void ANIMAT_CAT(ANIMAT_KERNEL_NAME, _loop)(int count, const BlockConstants& kref,
                                                  const double* __restrict syn_exc, const double* __restrict syn_inh,
                                                  const double* __restrict drive, const double* __restrict external,
                                                  double* __restrict xi_exc, double* __restrict xi_inh,
                                                  double* __restrict theta, double* __restrict u) {
  const BlockConstants k = kref;
  for (int i = 0; i < count; ++i) {
    const double in_exc = syn_exc[i] + (k.drive_w * drive[i] + external[i]);
    const double xe = xi_exc[i] + k.kd * (in_exc - xi_exc[i]);
    const double xi = xi_inh[i] + k.kd * (syn_inh[i] - xi_inh[i]);
    const double th = theta[i] + k.ka * (u[i] - theta[i]);
    double e = (k.threshold - xe) * k.gain;
    ANIMAT_VEC_EXP(double, std::int64_t, e);
    const double v = ((1.0 - e) - xi) - k.mu * th;
    xi_exc[i] = xe;
    xi_inh[i] = xi;
    theta[i] = th;
    u[i] = v > 0.0 ? v : 0.0;
  }
}

static void ANIMAT_KERNEL_NAME(const BlockArgs& a) {
#if ANIMAT_KERNEL_AVX512
  if (a.count >= kLanes) {
    // The last, partial vector is done as the full vector ending at the block's end, evaluated
    // before the main loop overwrites the units it shares with the previous vector and stored
    // after it: those units get the same values twice.
    const int t = a.count - kLanes;
    v8d txe, txi, tth, tun;
    avx512_eval(a, t, txe, txi, tth, tun);
    int i = 0;
    // Two vectors per iteration: two independent dependency chains side by side.
    for (; i + 2 * kLanes <= t; i += 2 * kLanes) {
      v8d xe, xi, th, un, xe2, xi2, th2, un2;
      avx512_eval(a, i, xe, xi, th, un);
      avx512_eval(a, i + kLanes, xe2, xi2, th2, un2);
      avx512_store(a, i, xe, xi, th, un);
      avx512_store(a, i + kLanes, xe2, xi2, th2, un2);
    }
    for (; i < t; i += kLanes) {
      v8d xe, xi, th, un;
      avx512_eval(a, i, xe, xi, th, un);
      avx512_store(a, i, xe, xi, th, un);
    }
    avx512_store(a, t, txe, txi, tth, tun);
    return;
  }
#endif
  ANIMAT_CAT(ANIMAT_KERNEL_NAME, _sum)(a.count, a.extra_exc, a.exc_mean, a.exc_w, a.n_exc, a.scratch_exc);
  ANIMAT_CAT(ANIMAT_KERNEL_NAME, _sum)(a.count, a.extra_inh, a.inh_mean, a.inh_w, a.n_inh, a.scratch_inh);
  ANIMAT_CAT(ANIMAT_KERNEL_NAME, _loop)(a.count, a.k, a.scratch_exc, a.scratch_inh, a.drive, a.external, a.xi_exc,
                                        a.xi_inh, a.theta, a.u);
}
