// The unit update of one block, included by network.cpp once per instruction set between
// `#pragma GCC push_options / target(...) / pop_options`, with ANIMAT_KERNEL_NAME defined and
// ANIMAT_KERNEL_AVX512 set to 1 for the AVX-512 variant. The code must be defined here, inside the
// pragma region (see vec_exp.hpp). Every variant runs the same IEEE operations in the same order
// on each unit, so all produce the same bits.

// One unit, the reference order of operations. Also the whole loop of the AVX2 and baseline
// variants, which GCC vectorises.
#define ANIMAT_UPDATE_ONE(i)                                                                     \
  do {                                                                                           \
    const double in_exc = syn_exc[i] + (k.drive_w * drive[i] + external[i]);                     \
    const double xe = xi_exc[i] + k.kd * (in_exc - xi_exc[i]);                                   \
    const double xi = xi_inh[i] + k.kd * (syn_inh[i] - xi_inh[i]);                               \
    const double th = theta[i] + k.ka * (u[i] - theta[i]);                                       \
    double e = (k.threshold - xe) * k.gain;                                                      \
    ANIMAT_VEC_EXP(double, std::int64_t, e);                                                     \
    const double v = ((1.0 - e) - xi) - k.mu * th;                                               \
    xi_exc[i] = xe;                                                                              \
    xi_inh[i] = xi;                                                                              \
    theta[i] = th;                                                                               \
    u[i] = v > 0.0 ? v : 0.0;                                                                    \
  } while (false)

#if ANIMAT_KERNEL_AVX512
// 8 units at a time. A vector of units that are all silent skips the exp: u is
// ((1 − e) − ξ−) − μ·ϑ with e = exp((Θ − ξ+)·Γ) > 0 and rounding is monotone, so if
// (1 − ξ−) − μ·ϑ ≤ 0 (inhibited or adapted) or Θ − ξ+ ≥ 0 (e ≥ 1) the result is ≤ 0 and u is
// exactly 0 whatever e is: skipping changes no bit. Neighbouring segments are in nearly the same
// phase, so in a travelling wave about 40 % of the vectors are skipped.
static inline void avx512_eval(const BlockConstants& k, const double* syn_exc, const double* syn_inh,
                                             const double* drive, const double* external, const double* xi_exc,
                                             const double* xi_inh, const double* theta, const double* u, v8d& xe,
                                             v8d& xi, v8d& th, v8d& un) {
  const v8d zero{};
  const v8d one = zero + 1.0;
  v8d xe0, xi0, th0, u0, s_exc, s_inh, dr, ex;
  std::memcpy(&s_exc, syn_exc, sizeof(v8d));
  std::memcpy(&s_inh, syn_inh, sizeof(v8d));
  std::memcpy(&dr, drive, sizeof(v8d));
  std::memcpy(&ex, external, sizeof(v8d));
  std::memcpy(&xe0, xi_exc, sizeof(v8d));
  std::memcpy(&xi0, xi_inh, sizeof(v8d));
  std::memcpy(&th0, theta, sizeof(v8d));
  std::memcpy(&u0, u, sizeof(v8d));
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
#endif

static void ANIMAT_KERNEL_NAME(int count, const BlockConstants& kref, const double* __restrict syn_exc,
                               const double* __restrict syn_inh, const double* __restrict drive,
                               const double* __restrict external, double* __restrict xi_exc,
                               double* __restrict xi_inh, double* __restrict theta, double* __restrict u) {
  const BlockConstants k = kref;
#if ANIMAT_KERNEL_AVX512
  if (count >= kLanes) {
    // The last, partial vector is done as the full vector ending at the block's end, evaluated
    // before the main loop overwrites the units it shares with the previous vector and stored
    // after it: those units get the same values twice.
    const int t = count - kLanes;
    v8d txe, txi, tth, tun;
    avx512_eval(k, syn_exc + t, syn_inh + t, drive + t, external + t, xi_exc + t, xi_inh + t, theta + t,
                              u + t, txe, txi, tth, tun);
    for (int i = 0; i < t; i += kLanes) {
      v8d xe, xi, th, un;
      avx512_eval(k, syn_exc + i, syn_inh + i, drive + i, external + i, xi_exc + i, xi_inh + i,
                                theta + i, u + i, xe, xi, th, un);
      std::memcpy(xi_exc + i, &xe, sizeof(v8d));
      std::memcpy(xi_inh + i, &xi, sizeof(v8d));
      std::memcpy(theta + i, &th, sizeof(v8d));
      std::memcpy(u + i, &un, sizeof(v8d));
    }
    std::memcpy(xi_exc + t, &txe, sizeof(v8d));
    std::memcpy(xi_inh + t, &txi, sizeof(v8d));
    std::memcpy(theta + t, &tth, sizeof(v8d));
    std::memcpy(u + t, &tun, sizeof(v8d));
    return;
  }
#endif
  for (int i = 0; i < count; ++i) ANIMAT_UPDATE_ONE(i);
}

#undef ANIMAT_UPDATE_ONE
