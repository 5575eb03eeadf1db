// The visual descriptor bank of paper Sec. 5.2 and Fig. 4: every pixel of an image becomes a
// vector of 151 filter responses on the saturation channel, a candidate grasping point.
//
// The bank (default options; every kernel is written out in docs/FEATURES.md):
//   gauss_s<i>              isotropic Gaussian, 8 scales                              8
//   half_<side>_s<i>        Gaussian on one half-plane (top, bottom, left, right)    32
//   log_s<i>                Laplacian of Gaussian, scale-normalised                   8
//   agauss_s<i>_k<j>        Gaussian with covariance diag(d, s d), 8 x 6 skews       48
//   alog_s<i>_k<j>          Laplacian of that anisotropic Gaussian                   48
//   sobel_a<deg>            Sobel derivative along 5 orientations                     5
//   laplacian_h<h>          5-point Laplacian with spacing h = 1, 2                   2
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace smoothbeta::vision {

// How the Gaussian-family 1-D kernels (Gaussian, second derivative, half-Gaussian) at large
// scales are applied (docs/FEATURES.md, "Large scales"):
//  - kExact: every kernel is the FIR filter written out in docs/FEATURES.md, truncated at
//    `truncation` sigma; the cost of a pass grows with sigma.
//  - kRecursive: those with sigma >= recursive_min_sigma are recursive (IIR) filters whose cost
//    per pixel does not depend on sigma (Deriche's parallel form, src/vision/
//    recursive_gaussian.hpp); they approximate the untruncated sampled kernels, to within 6e-6
//    of the kernel's peak, and differ from kExact by kExact's truncation.
enum class LargeScaleMethod { kExact, kRecursive };

struct FilterBankOptions {
  // Standard deviations (pixels) of the 8 scales: powers of sqrt(2) from 1 to 8 sqrt(2).
  std::vector<double> scales{1.0, 1.4142135623730951, 2.0, 2.8284271247461903,
                             4.0, 5.6568542494923806, 8.0, 11.313708498984761};
  // Skews s of the anisotropic filters: covariance diag(sigma^2, s sigma^2), so the vertical
  // standard deviation is sigma sqrt(s). Powers of 2, so every sigma stays on the sqrt(2) grid.
  std::vector<double> skews{0.125, 0.25, 0.5, 2.0, 4.0, 8.0};
  std::vector<double> sobel_angles_deg{0.0, 36.0, 72.0, 108.0, 144.0};
  std::vector<int> laplacian_spacings{1, 2};
  double truncation = 4.0;  // a Gaussian of standard deviation sigma has radius ceil(4 sigma)
  // Default exact: the recursive responses differ from the exact ones by up to 1.3e-3 of a
  // response's range on random images (the exact kernels' truncation at 4 sigma; measured,
  // docs/FEATURES.md), above the 1e-4 the exact bank is held to. Threshold 4 (radius 16):
  // measured, the bank's time hardly changes between 2.83 and 8, and grows below 2.
  LargeScaleMethod large_scale = LargeScaleMethod::kExact;
  double recursive_min_sigma = 4.0;

  // The features to compute, by name, in the order of the output's channels; empty: all of
  // them in the bank's order. Only the 1-D passes these features need are run, so a model
  // with 12 active features pays for about 12 filters, not 151. A channel of a subset equals
  // the same channel of the full bank bit for bit (every output is the same sum in the same
  // order; tests/vision/filter_bank_test.cpp). Unknown or repeated names: the constructor
  // throws std::invalid_argument naming them.
  std::vector<std::string> features;

  int stride = 1;  // keep every stride-th row and column (of the region of interest)
  cv::Rect roi;    // empty: the whole image

  void validate() const;  // std::invalid_argument naming the bad option
};

class FilterBank {
 public:
  explicit FilterBank(FilterBankOptions options = {});

  // The output's channels: 151 by default, else those of FilterBankOptions::features.
  int size() const noexcept { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const noexcept { return names_; }
  // Every feature the bank defines with these options, whatever FilterBankOptions::features
  // selects (the names a subset may choose from).
  const std::vector<std::string>& all_names() const noexcept { return all_names_; }
  const FilterBankOptions& options() const noexcept { return options_; }

  // The saturation channel scaled to [0, 1] (CV_32F): from an 8-bit BGR image through
  // cv::cvtColor to HSV, or a single-channel float image taken as saturation already.
  // std::invalid_argument for an empty image or another type.
  static cv::Mat saturation(const cv::Mat& image);

  // The responses: (rows / stride) x (cols / stride) pixels (rounded up) of the region of
  // interest, size() channels of CV_32F, each pixel's values contiguous (a row of the result is
  // directly a set of model queries).
  cv::Mat compute(const cv::Mat& image) const;
  // The same into `features`, which is reallocated only if its size or type differs: a
  // caller filtering many images of one size pays for the 185 MB of a 640 x 480 result once.
  // smoothbeta::LimitError if memory_for the image passes input_limits().max_image_bytes.
  void compute(const cv::Mat& image, cv::Mat& features) const;

  // The bytes compute() allocates for an image of rows x cols (its responses, the planes it
  // filters through, the saturation image), the figure compute() checks against
  // input_limits().max_image_bytes (limits.hpp) before allocating any of it.
  std::uint64_t memory_for(int rows, int cols) const;

  // The explicit 2-D kernel of one feature (CV_64F, odd size, centre at the middle), so that
  // response = sum over (u, v) of kernel(v, u) * image(y + v - r, x + u - r) with the border rule
  // BORDER_REFLECT_101; for tests and the contact sheet of docs/FEATURES.md. With kRecursive,
  // still the exact kernel (the recursive responses approximate it untruncated).
  cv::Mat kernel(int feature) const;

  // Every kernel in a grid, each scaled to a cell of `cell` pixels with its name under it
  // (grey = 0, white = the kernel's largest |value|, black = minus that): an 8-bit BGR image,
  // the contact sheet of docs/FEATURES.md.
  cv::Mat contact_sheet(int cell = 72) const;

 private:
  struct Plan;       // kernels, features and pass batches (src/vision/filter_bank_plan.hpp)
  struct Workspace;  // intermediate planes kept between calls (filter_bank_plan.hpp)

  // LargeScaleMethod::kRecursive (src/vision/filter_bank_recursive.cpp).
  void compute_recursive(const cv::Mat& sat, const cv::Rect& roi, cv::Mat& result) const;

  FilterBankOptions options_;
  std::shared_ptr<const Plan> plan_;
  std::shared_ptr<Workspace> workspace_;
  std::vector<std::string> names_;
  std::vector<std::string> all_names_;
};

}  // namespace smoothbeta::vision
