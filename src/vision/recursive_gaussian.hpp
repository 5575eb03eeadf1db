// Private to the vision library: recursive (IIR) versions of the bank's Gaussian 1-D kernels,
// whose cost per sample does not depend on sigma (docs/FEATURES.md, "Large scales").
//
// The form is Deriche's (R. Deriche, "Recursively implementing the Gaussian and its
// derivatives", INRIA RR-1893, 1993): the kernel is split at its centre into a causal part (the
// taps on one side, centre included) and an anticausal part (the other side), and each part is
// a sum of K complex-conjugate pairs of decaying exponentials,
//     tap(j) = sum_k 2 Re(r_k z_k^j),   z_k = exp(-(b_k + i w_k) / sigma),   j = 0, 1, ...
// run as K real second-order sections in parallel. Deriche fits K = 2 pairs; with the bank's
// 1e-4 tolerance in mind we use K = 3 for the Gaussian and the half-Gaussians and K = 4 for the
// second derivative, whose poles (b_k, w_k) we fitted once
// (tests/vision/recursive_gaussian_fit.cpp) and whose residues r_k are solved for each sigma by
// least squares against the sampled kernel, with the kernel's sum (1, or 0 for the second
// derivative) as an exact constraint.
//
// Borders: BORDER_REFLECT_101, by running each recursion from zero state over `warmup` samples
// of the reflected signal before the first output (the reflection repeated if the line is
// shorter); what is lost is the response beyond `warmup` = ceil(7 sigma) samples, below 8e-7
// of the sum of the kernel's |taps| (measured, sigma 1 to 32), so the accuracy holds up to the
// borders.
#pragma once

#include <vector>

namespace smoothbeta::vision::detail {

enum class GaussianShape {
  kGaussian,    // g_s, symmetric, sums to 1
  kSecond,      // g''_s, symmetric, sums to 0
  kHalfBefore,  // g<_s: offsets <= 0 only (the pixel and those before it), sums to 1
  kHalfAfter,   // g>_s: offsets >= 0 only, sums to 1
};

// One complex-conjugate pair as a complex first-order recursion, t(n) = x(n) + z t(n -+ 1),
// contributing 2 Re(r t(n)): impulse response 2 Re(r z^j), j >= 0. (The equivalent real
// second-order section, s(n) = b0 x(n) + b1 x(n - 1) - a1 s(n - 1) - a2 s(n - 2), loses up to
// 6e-5 of the response range in float at sigma = 32, where the poles come close to 1; the
// complex form, measured, 100 times less.)
struct Section {
  double zr, zi;  // the pole z
  double rr, ri;  // the residue r
};

// The recursive filter for response(n) = sum_j tap(j) in(n + j) (a correlation, like the bank):
// `before` gives the taps at offsets -j, j >= 0 (run forwards); `after` the taps at offsets
// after_start + j (run backwards), after_start = 1 for symmetric kernels (the centre is in
// `before`) and 0 for kHalfAfter (whose `before` is empty).
struct RecursiveKernel {
  GaussianShape shape;
  double sigma;
  std::vector<Section> before, after;
  int after_start = 1;
  int warmup = 0;
  double tap(int offset) const;  // the impulse response of the recursion, for tests
};

// The design above for one of the bank's kernels at standard deviation sigma (>= 0.5).
RecursiveKernel make_recursive_kernel(GaussianShape shape, double sigma);

// The sampled kernel the recursion approximates, untruncated (sum over all integers): offsets
// -radius..radius. For tests and the documentation of the accuracy.
std::vector<double> sampled_kernel(GaussianShape shape, double sigma, int radius);

// Reference implementation in double: out(n) = sum_j tap(j) in(n + j) over the line extended
// by BORDER_REFLECT_101.
void filter_line(const RecursiveKernel& k, const double* in, int n, double* out);

// The same in float down the columns of a plane: out(y, x) = sum_v tap(v) in(y + v, x) for
// x < cols (a multiple of the vector width) and every row y < rows, reflecting at rows 0 and
// rows - 1. Columns are independent, so results do not depend on the vector width.
void filter_columns(const RecursiveKernel& k, const float* in, std::size_t in_step, int rows,
                    int cols, float* out, std::size_t out_step);

// The same along lines stored interleaved: in[x * L + l] is sample x of line l, for L = the
// target's floats per vector (filter_lanes_width()), x in [0, n); line l is reflected at 0
// and n - 1 and filtered by k[l] (nullptr: out is 0) into out (same layout, not aliasing in)
// like filter_line, in float. The lanes' kernels must have the same number of sections and,
// those with a backward part, the same after_start (lanes_compatible).
int filter_lanes_width();
void filter_lanes(const RecursiveKernel* const* k, const float* in, float* out, int n);
bool lanes_compatible(const RecursiveKernel& a, const RecursiveKernel& b);

}  // namespace smoothbeta::vision::detail
