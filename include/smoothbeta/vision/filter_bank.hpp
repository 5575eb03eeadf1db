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
//
// Beyond the paper, the same 151 filters on further channels (feature set "rgbd"): saturation
// alone cannot tell a white object from a white table, nor a graspable part standing above the
// table from a flat print, and RGB-D cameras (the simulated one, Cornell's, real robots') give
// depth. A feature of another channel than saturation is named with the channel as a prefix:
// "value:log_s3", "height:gauss_s5", "object:agauss_s6_k2".
#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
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

// The planes the filters run on.
//  - kSaturation: HSV saturation in [0, 1] (the paper's only channel; no prefix).
//  - kValue: HSV value (the brightest of B, G, R) in [0, 1]: dark objects on a light table.
//  - kHeight: height above the table in the depth image's units (vision/depth.hpp,
//    table_height): shape that colour does not show.
//  - kObject: 1 on the object's pixels, 0 elsewhere (vision/depth.hpp, segment_object):
//    filtered at the bank's scales it says how far inside the object a pixel lies, and in which
//    direction the object extends.
// kHeight and kObject need a depth image of the same size as the colour image.
enum class Channel { kSaturation, kValue, kHeight, kObject };
std::string channel_prefix(Channel channel);  // "", "value:", "height:", "object:"
bool needs_depth(Channel channel) noexcept;
// The channel a feature name belongs to (by its prefix) and the name without it.
std::pair<Channel, std::string> split_channel(const std::string& feature);

// The named feature sets: "paper" (the 151 filters on saturation, Sec. 5.2) and "rgbd" (the
// same 151 on saturation, value and height: 453 features, the paper's first). The object
// channel's features are chosen by name (FilterBankOptions::features); a bank computes at most
// 512 features (OpenCV's channel limit).
const std::vector<std::string>& feature_set_names();
std::vector<Channel> feature_set_channels(const std::string& set);  // invalid_argument if unknown
struct FilterBankOptions;
// Every feature name of every channel with these filter options (what `features` may name).
std::vector<std::string> every_feature_name(const FilterBankOptions& options);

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
  // Names may come from any channel, whatever feature_set says.
  std::vector<std::string> features;
  // What an empty `features` computes, and what all_names() lists: "paper" or "rgbd".
  std::string feature_set = "paper";

  int stride = 1;  // keep every stride-th row and column (of the region of interest)
  cv::Rect roi;    // empty: the whole image

  void validate() const;  // std::invalid_argument naming the bad option
};

class FilterBank {
 public:
  explicit FilterBank(FilterBankOptions options = {});

  // The output's channels: the feature set's by default, else FilterBankOptions::features.
  int size() const noexcept { return static_cast<int>(names_.size()); }
  const std::vector<std::string>& names() const noexcept { return names_; }
  // Every feature of the options' feature set, whatever FilterBankOptions::features selects.
  const std::vector<std::string>& all_names() const noexcept { return all_names_; }
  const FilterBankOptions& options() const noexcept { return options_; }
  // Whether compute() needs a depth image (a computed feature is of kHeight or kObject).
  bool needs_depth() const noexcept;

  // The saturation channel scaled to [0, 1] (CV_32F): from an 8-bit BGR image through
  // cv::cvtColor to HSV, or a single-channel float image taken as saturation already.
  // std::invalid_argument for an empty image or another type.
  static cv::Mat saturation(const cv::Mat& image);
  // The value channel in [0, 1] (CV_32F) of an 8-bit BGR image; std::invalid_argument otherwise.
  static cv::Mat value(const cv::Mat& image);

  // The responses: (rows / stride) x (cols / stride) pixels (rounded up) of the region of
  // interest, size() channels of CV_32F, each pixel's values contiguous (a row of the result is
  // directly a set of model queries).
  cv::Mat compute(const cv::Mat& image) const;
  // The same into `features`, which is reallocated only if its size or type differs: a
  // caller filtering many images of one size pays for the 185 MB of a 640 x 480 result once.
  // smoothbeta::LimitError if memory_for the image passes input_limits().max_image_bytes.
  void compute(const cv::Mat& image, cv::Mat& features) const;
  // With a depth image (CV_32F, the image's size; NaN where missing) for the height and object
  // channels. Without one (empty), std::invalid_argument if needs_depth(), naming a feature that
  // needs it. The value and object channels need an 8-bit BGR image.
  // (Not an overload of compute: compute(image, features) would take a non-const depth.)
  void compute_with_depth(const cv::Mat& image, const cv::Mat& depth, cv::Mat& features) const;
  cv::Mat compute_with_depth(const cv::Mat& image, const cv::Mat& depth) const;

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
  // The plan of the paper's features on one plane: every feature's name into `base`, those
  // options.features selects (all when empty) into names_, their plan into plan_.
  void build_plan(const FilterBankOptions& options, std::vector<std::string>& base);
  // The paper's bank on one plane (a saturation image, or any other channel's plane).
  void compute_plane(const cv::Mat& plane, cv::Mat& result) const;

  // A bank of features from several channels is one single-channel bank per channel, each fed
  // its plane; `output` says where each of its features goes in the result.
  struct Part {
    Channel channel;
    std::shared_ptr<const FilterBank> bank;
    std::vector<int> output;
  };
  std::vector<Part> parts_;  // empty: every feature is a saturation feature (the plain path)

  FilterBankOptions options_;
  std::shared_ptr<const Plan> plan_;
  std::shared_ptr<Workspace> workspace_;
  std::vector<std::string> names_;
  std::vector<std::string> all_names_;
};

}  // namespace smoothbeta::vision
