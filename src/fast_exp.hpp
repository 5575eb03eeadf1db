// Private to the library: the exponential of the kernel (Eq. 4), for one double or for a
// vector of 8, in code the compiler turns into SIMD instructions of whatever width the target
// has (the C library's exp is a scalar call, and most of the time of a posterior is exp).
//
// The 8-wide type is a GCC/Clang vector extension: on AVX-512 it is one register, on AVX2 two,
// on SSE2 four, and every lane does the same arithmetic, so results are the same at any width.
#pragma once

#include <cstdint>
#include <cstring>

#ifdef __AVX512F__
#include <immintrin.h>
#endif

// Passing 64-byte vectors by value between inlined helpers changes no ABI that anybody sees.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace smoothbeta::internal {

typedef double Vec8 __attribute__((vector_size(64)));
typedef std::int64_t Vec8i __attribute__((vector_size(64)));
constexpr int kVecWidth = 8;

template <class To, class From>
inline To bit_cast(const From& from) {
  static_assert(sizeof(To) == sizeof(From), "bit_cast between types of different size");
  To to;
  std::memcpy(&to, &from, sizeof to);
  return to;
}

inline Vec8 load8(const double* p) {
  Vec8 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void store8(double* p, Vec8 v) { std::memcpy(p, &v, sizeof v); }

// exp(x) for x <= 0 (Real = double with Int = int64_t, or Vec8 with Vec8i).
// exp(x) = 2^n exp(r), n = round(x / ln 2), |r| <= ln(2)/2, with ln 2 split in two parts so
// that r is exact; exp(r) from a polynomial of degree 11 whose own error, 4e-18 relative, is
// far below double rounding; n is rounded by adding 1.5 * 2^52, which leaves it in the low
// mantissa bits, where it is moved into an exponent field (or, with AVX-512, applied by
// vscalefpd, which gives the same exact product in one instruction). Within a few ulp of exp.
// Below x = -708 the true value is under 3.3e-308 and the result is exactly 0: a kernel that
// small cannot change a posterior whose prior is representable. What is computed for such x
// (possibly garbage, since 2^n is then out of range) is discarded by that last selection.
template <class Real, class Int>
inline Real exp_nonpositive(Real x) {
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
  if constexpr (sizeof(Real) == 64) {
    return _mm512_maskz_scalef_pd(_mm512_cmp_pd_mask(x, lowest, _CMP_GE_OQ), p, n);
  }
#endif
  const Int exponent = bit_cast<Int>(shifted) - bit_cast<std::int64_t>(kShift) + 1023;
  const Real value = p * bit_cast<Real>(Int(exponent << 52));
  const Real zero{};
  return x < lowest ? zero : value;
}

inline double exp_nonpositive(double x) { return exp_nonpositive<double, std::int64_t>(x); }
inline Vec8 exp_nonpositive(Vec8 x) { return exp_nonpositive<Vec8, Vec8i>(x); }

}  // namespace smoothbeta::internal
