// Private to the vision library: how the bank is laid out (filter_bank.cpp builds it, once per
// bank) and the batches its passes run in (filter_bank_compute.cpp).
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "../fast_exp.hpp"  // the target's vector width
#include "recursive_gaussian.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::vision::detail {

// A centred 1-D kernel of length 2 radius + 1; index i is offset i - radius. The Gaussian
// family also records its shape and sigma, for LargeScaleMethod::kRecursive.
struct Kernel1D {
  int radius = 0;
  std::vector<double> taps;
  bool gaussian = false;
  GaussianShape shape = GaussianShape::kGaussian;
  double sigma = 0.0;
};

// One separable term of a feature: weight * vertical(v) * horizontal(u).
struct Term {
  int horizontal;  // indices into Plan::kernels
  int vertical;
  double weight;
};

struct Feature {
  std::string name;
  std::vector<Term> terms;
};

// The passes accumulate in registers: a GCC/Clang vector extension of floats as wide as the
// target's registers (src/fast_exp.hpp), kBatch 1-D kernels at once over kChunkVecs vectors of
// outputs: 21 of AVX-512's 32 registers (7 kernels: the largest groups have 14), 7 of AVX2's
// or SSE's 16. Measured on the project's machine; the choice changes no result.
constexpr int kFloatLanes = internal::kVecBytes / 4;
typedef float VecF __attribute__((vector_size(internal::kVecBytes)));
constexpr int kBatch = 7;  // compute()'s dispatch over active slots handles 1 to 7
constexpr int kChunkVecs = internal::kVecBytes == 64 ? 3 : 1;

// Up to kBatch 1-D kernels applied together to the same input, each into its own output
// (`slot`: a feature's line, or a horizontal plane).
struct Batch {
  int slot[kBatch];      // -1 for an unused slot
  int radius;            // of the longest kernel
  bool symmetric;        // every kernel has tap(o) = tap(-o)
  std::vector<float> c;  // c[(offset + radius) * kBatch + i]: weight x tap of slot i, or 0
  // Offsets [first, last] at which exactly `active` slots have taps: slots are longest first,
  // so the active ones are always the first `active`, and the zeros of shorter kernels are
  // skipped. For a symmetric batch, offsets 1..radius only (the centre and mirrors apart).
  struct Segment {
    int first, last, active;
  };
  std::vector<Segment> segments;
};

struct BatchItem {
  int slot;
  int kernel;
  double weight;
};

// Batches of similar length (longest first) for the items, all reading one input.
std::vector<Batch> make_batches(std::vector<BatchItem> items, const std::vector<Kernel1D>& kernels);

// LargeScaleMethod::kRecursive (filter_bank_recursive.cpp). A recursion needs whole lines, so
// a term whose vertical kernel is recursive runs its vertical pass first, on the image, once per
// distinct kernel down whole columns (a "vertical plane"), and its horizontal pass per output
// row along that plane's row; every other term runs as in the exact path, horizontal pass first
// (FIR, or recursive along whole image rows, one row per vector lane), vertical pass (FIR) per
// output row. Recursive horizontal passes of the first kind run in groups, one term per vector
// lane, each lane with its own kernel (lanes_compatible).
struct RecursivePlan {
  std::vector<RecursiveKernel> filters;
  // Horizontal first: the planes (their kernel; recursive filter or -1), the FIR ones batched
  // (slot = plane), and for each plane the vertical FIR terms that read it (slot = feature).
  std::vector<int> row_kernel, row_filter;
  std::vector<Batch> row_fir;
  std::vector<std::vector<Batch>> row_terms;
  // Vertical first: the planes' recursive filters; each plane's FIR horizontal terms (slot =
  // feature) and the recursive horizontal terms in lane groups.
  std::vector<int> column_filter;
  std::vector<std::vector<Batch>> column_terms;
  struct Lane {
    int plane, feature, filter;
    double weight;
  };
  std::vector<std::vector<Lane>> groups;  // at most filter_lanes_width() compatible lanes each
  int row_pad = 0;                        // the longest FIR horizontal radius
  int column_pad = 0;                     // the longest FIR vertical radius
};

}  // namespace smoothbeta::vision::detail

namespace smoothbeta::vision {

struct FilterBank::Plan {
  std::vector<detail::Kernel1D> kernels;
  std::vector<detail::Feature> features;
  int max_radius = 0;
  std::map<std::string, int> index;  // kernel key -> position in `kernels`
  // The horizontal kernels the features use, batched over one image row; and, for every such
  // kernel k, the vertical terms that read its plane, batched (vertical[k]).
  std::vector<detail::Batch> horizontal;
  std::vector<std::vector<detail::Batch>> vertical;
  detail::RecursivePlan recursive;  // for LargeScaleMethod::kRecursive only

  int add(const std::string& key, const std::function<detail::Kernel1D()>& make);
  // Keeps only the named features, in that order (FilterBankOptions::features).
  void select(const std::vector<std::string>& names);
  void make_batches();  // fills `horizontal` and `vertical` once the features are defined
  // Fills `recursive` (src/vision/filter_bank_recursive.cpp).
  void make_recursive(double min_sigma);
};

// The horizontal planes of the last call, reused by the next (fresh pages cost more than the
// filtering on some machines); a call that finds them busy allocates its own.
struct FilterBank::Workspace {
  std::mutex busy;
  std::vector<cv::Mat> horizontal;
  cv::Mat part;  // a bank of several channels: one channel's responses before interleaving
  std::vector<cv::Mat> vertical;  // LargeScaleMethod::kRecursive: the vertical planes,
  cv::Mat image;                  // the saturation image padded to whole vectors, and
  struct Scratch {                // each thread's buffers (fresh ones cost page faults)
    std::vector<float> lines, padded, full, in, out;
  };
  std::vector<Scratch> scratch;
};

}  // namespace smoothbeta::vision
