// Private to the library: the exponential of the kernel (Eq. 4), for one double or for a
// vector, in code the compiler turns into SIMD instructions (the C library's exp is a scalar
// call, and most of the time of a posterior is exp).
//
// Vec is a GCC/Clang vector extension as wide as the target's registers: 8 doubles with
// AVX-512, 4 with AVX2, 2 otherwise. (A wider type than the registers would be split by the
// compiler, and its comparisons done lane by lane in scalar code.) Every lane does the same
// arithmetic as the scalar form, so results do not depend on the width.
#pragma once

#include <cstdint>
#include <cstring>

#ifdef __AVX512F__
#include <immintrin.h>
#endif

// Passing vectors by value between inlined helpers changes no ABI that anybody sees.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace smoothbeta::internal {

// Forced inline: otherwise GCC may call these out of line and pass every vector through
// memory.
#define SMOOTHBETA_INLINE inline __attribute__((always_inline))

#if defined(__AVX512F__)
constexpr int kVecBytes = 64;
#elif defined(__AVX2__)
constexpr int kVecBytes = 32;
#else
constexpr int kVecBytes = 16;
#endif
typedef double Vec __attribute__((vector_size(kVecBytes)));
typedef std::int64_t VecI __attribute__((vector_size(kVecBytes)));
typedef std::uint64_t VecU __attribute__((vector_size(kVecBytes)));
constexpr int kVecWidth = kVecBytes / 8;

template <class To, class From>
SMOOTHBETA_INLINE To bit_cast(const From& from) {
  static_assert(sizeof(To) == sizeof(From), "bit_cast between types of different size");
  To to;
  std::memcpy(&to, &from, sizeof to);
  return to;
}

SMOOTHBETA_INLINE Vec load_vec(const double* p) {
  Vec v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

SMOOTHBETA_INLINE void store_vec(double* p, Vec v) { std::memcpy(p, &v, sizeof v); }

// v where keep holds, +0 elsewhere. For vectors this is a bitwise AND with the comparison mask:
// GCC turns a vector `?:` into per-lane scalar code on targets narrower than the vector.
SMOOTHBETA_INLINE double keep_where(bool keep, double v) { return keep ? v : 0.0; }
SMOOTHBETA_INLINE Vec keep_where(VecI keep, Vec v) {
  return bit_cast<Vec>(bit_cast<VecI>(v) & keep);
}

// min(e, 0), the same bits as std::min(e, 0.0) lane by lane.
SMOOTHBETA_INLINE Vec min_zero(Vec e) { return keep_where(~(e > Vec{}), e); }

// exp(x) for x <= 0 (Real = double with UInt = uint64_t, or Vec with VecU).
// exp(x) = 2^n exp(r), n = round(x / ln 2), |r| <= ln(2)/2, with ln 2 split in two parts so
// that r is exact; exp(r) from a polynomial of degree 11 whose own error, 4e-18 relative, is
// far below double rounding; n is rounded by adding 1.5 * 2^52, which leaves it in the low
// mantissa bits, where it is moved into an exponent field (or, with AVX-512, applied by
// vscalefpd, which gives the same exact product in one instruction). Within a few ulp of exp.
// Below x = -708 the true value is under 3.3e-308 and the result is exactly 0: a kernel that
// small cannot change a posterior whose prior is representable. What is computed for such x
// (possibly garbage, since 2^n is then out of range) is discarded by that last selection. The
// exponent field is built in unsigned arithmetic: for such x (down to -inf) it would be negative
// or overflow in signed arithmetic, which is undefined behaviour (UBSan reported it), while
// unsigned arithmetic wraps; for every other x the bits are those of the signed form.
template <class Real, class UInt>
SMOOTHBETA_INLINE Real exp_nonpositive(Real x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShift = 6755399441055744.0;
  const Real lowest = Real{} - 708.0;
  const Real shifted = x * kLog2e + kShift;
  const Real n = shifted - kShift;
  const Real r = (x - n * kLn2Hi) - n * kLn2Lo;
  // Chebyshev interpolant of degree 11 (scripts/fast_exp_coefficients.py).
  Real p = Real{} + 2.5110037605963777e-08;
  p = p * r + 2.763263963904103e-07;
  p = p * r + 2.755724091857897e-06;
  p = p * r + 2.4801485482328494e-05;
  p = p * r + 0.00019841269890047113;
  p = p * r + 0.0013888888952314775;
  p = p * r + 0.008333333333319601;
  p = p * r + 0.0416666666664881;
  p = p * r + 0.1666666666666668;
  p = p * r + 0.5000000000000019;
  p = p * r + 1.0;
  p = p * r + 1.0;
#ifdef __AVX512F__
  if constexpr (sizeof(Real) == 64) {  // p * 2^n in one instruction, 0 where x < -708
    return _mm512_maskz_scalef_pd(_mm512_cmp_pd_mask(x, lowest, _CMP_GE_OQ), p, n);
  }
#endif
  const UInt exponent = bit_cast<UInt>(shifted) - bit_cast<std::uint64_t>(kShift) + 1023u;
  return keep_where(x >= lowest, p * bit_cast<Real>(UInt(exponent << 52)));
}

SMOOTHBETA_INLINE double exp_nonpositive(double x) {
  return exp_nonpositive<double, std::uint64_t>(x);
}
SMOOTHBETA_INLINE Vec exp_nonpositive(Vec x) { return exp_nonpositive<Vec, VecU>(x); }

}  // namespace smoothbeta::internal
