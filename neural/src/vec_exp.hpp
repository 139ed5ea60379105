#pragma once
// A branch-free exp written once, as a macro, for plain doubles and for GCC vector types alike
// (std::exp is a library call and blocks vectorisation). Cody–Waite range reduction
// x = n·ln2 + r, |r| ≤ ln2/2, then a degree-11 polynomial (Chebyshev economisation of the Taylor
// series on |r| ≤ 0.3467: truncation error 4e-18 relative), then the scale 2^n built from the
// exponent bits. Only IEEE add/mul, fused multiply-adds (fmadd: one rounding, so the same bits
// from a vfmadd instruction and from libm's fma) and integer ops, so the scalar, AVX2 and AVX-512
// code all produce the same bits. It is a macro rather than a template because the vector kernels are
// compiled under `#pragma GCC target` and a function defined outside that region would have its
// vector compares lowered for the baseline ISA.
#include <bit>
#include <cstdint>

namespace animat::neural::detail {

// a·b + c rounded once. Inlined into a kernel compiled for FMA it is one vfmadd (and GCC
// vectorises it); in the baseline kernel it is a call to libm's fma, slower but the same bits.
// The AVX-512 kernel adds an overload for its vector type.
inline double fmadd(double a, double b, double c) { return __builtin_fma(a, b, c); }

inline constexpr double kExpMin = -708.0;  // below this std::exp goes subnormal; the outputs cannot tell
inline constexpr double kExpMax = 709.0;   // keeps 2^n finite (n ≤ 1023)

// The clamp, with the semantics of x86's maxpd then minpd (the second operand when the values are
// equal or unordered): an AVX-512 kernel may redefine it as the two instructions, and every
// definition gives the same result.
#define ANIMAT_EXP_CLAMP_PORTABLE(x, lo, hi) \
  x = x > lo ? x : lo;                       \
  x = x < hi ? x : hi
#ifndef ANIMAT_EXP_CLAMP
#define ANIMAT_EXP_CLAMP ANIMAT_EXP_CLAMP_PORTABLE
#endif

// V is double or a GCC vector of doubles, I the integer type of the same shape; `x` is a V lvalue
// holding the argument, replaced by exp(x).
#define ANIMAT_VEC_EXP(V, I, x)                                                                              \
  do {                                                                                                       \
    const V ve_lo_ = V{} + ::animat::neural::detail::kExpMin;                                                \
    const V ve_hi_ = V{} + ::animat::neural::detail::kExpMax;                                                \
    const V ve_shift_ = V{} + 6755399441055744.0; /* 1.5·2^52: rounds to an integer in the low bits */      \
    ANIMAT_EXP_CLAMP(x, ve_lo_, ve_hi_);                                                                     \
    const V ve_t_ = fmadd(x, V{} + 1.4426950408889634074, ve_shift_);                                        \
    const V ve_n_ = ve_t_ - ve_shift_;                                                                       \
    /* ln2 split in two: n·0x3fe62e42fee00000 is exact for |n| < 2^11 */                                    \
    const V ve_r_ =                                                                                          \
        fmadd(-ve_n_, V{} + 1.90821492927058770002e-10, fmadd(-ve_n_, V{} + 6.93147180369123816490e-01, x)); \
    /* Estrin's scheme: the same polynomial with a dependency chain of 4 mul-add levels instead */           \
    /* of 11, so that consecutive vectors overlap in the out-of-order core. */                               \
    const V ve_r2_ = ve_r_ * ve_r_;                                                                          \
    const V ve_r4_ = ve_r2_ * ve_r2_;                                                                        \
    const V ve_r8_ = ve_r4_ * ve_r4_;                                                                        \
    const V ve_p01_ = ve_r_ + 1.0;                                                                           \
    const V ve_p23_ = fmadd(ve_r_, V{} + 0x1.5555555555562p-3, V{} + 0x1.0000000000011p-1);                  \
    const V ve_p45_ = fmadd(ve_r_, V{} + 0x1.111111110db4dp-7, V{} + 0x1.555555554f081p-5);                  \
    const V ve_p67_ = fmadd(ve_r_, V{} + 0x1.a01a01b80fd00p-13, V{} + 0x1.6c16c1880be58p-10);                \
    const V ve_p89_ = fmadd(ve_r_, V{} + 0x1.71dde74b2cb3dp-19, V{} + 0x1.a0199181c799fp-16);                \
    const V ve_pab_ = fmadd(ve_r_, V{} + 0x1.af7891a847204p-26, V{} + 0x1.28b42cf24e65cp-22);                \
    const V ve_q0_ = fmadd(ve_p23_, ve_r2_, ve_p01_);                                                        \
    const V ve_q1_ = fmadd(ve_p67_, ve_r2_, ve_p45_);                                                        \
    const V ve_q2_ = fmadd(ve_pab_, ve_r2_, ve_p89_);                                                        \
    const V ve_p_ = fmadd(ve_q2_, ve_r8_, fmadd(ve_q1_, ve_r4_, ve_q0_));                                    \
    const I ve_ni_ = std::bit_cast<I>(ve_t_) - std::bit_cast<I>(ve_shift_);                                  \
    x = ve_p_ * std::bit_cast<V>((ve_ni_ + 1023) << 52);                                                     \
  } while (false)

inline double vec_exp(double x) {
  ANIMAT_VEC_EXP(double, std::int64_t, x);
  return x;
}

}  // namespace animat::neural::detail
