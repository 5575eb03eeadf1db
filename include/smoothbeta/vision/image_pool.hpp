// An image as a pool of grasp candidates for one model (paper Sec. 5.2 and 6.3): every stride-th
// pixel of an image (or of a region of it) becomes a candidate, described by the descriptor
// bank's responses there, standardised as the model's trials were, and mapped back to its
// full-resolution pixel.
//
// Only the features the model reads are filtered: those with a non-zero precision (a feature
// with w_k = 0 is skipped by the kernel, Eq. 4-5, whatever its value). With the 12 active
// features a learned model typically keeps, the other 139 filters and the 185 MB of a full
// 640 x 480 response are never made. The pool still has one column per model feature, in the
// model's order, so that it goes straight into SmoothedBeta::posterior, PoolCache or select;
// the columns of inactive features hold 0 (they are not read). A column is the same as the
// full bank's channel followed by FeatureScaler::apply and column selection, bit for bit
// (tests/vision/image_pool_test.cpp).
#pragma once

#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "smoothbeta/model.hpp"
#include "smoothbeta/model_file.hpp"
#include "smoothbeta/vision/feature_scaler.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::vision {

struct ImagePoolOptions {
  // The bank's settings: stride (keep every stride-th row and column of the region), roi (the
  // region; empty: the whole image), large_scale and the filters' parameters. `features` must
  // stay empty: the pool chooses them from the model.
  FilterBankOptions bank;

  void validate() const;  // std::invalid_argument naming the bad option
};

// A full-resolution pixel of the image: row (y) and column (x), 0-based.
struct Pixel {
  int row = 0;
  int col = 0;
  bool operator==(const Pixel& other) const noexcept {
    return row == other.row && col == other.col;
  }
};

// The candidates of one image: grid_rows x grid_cols of them, row-major (candidate i is grid
// cell (i / grid_cols, i % grid_cols)), each one pixel of the image.
struct PixelPool {
  RowMatrix features;  // size() x model dims, standardised; inactive columns 0
  int grid_rows = 0;
  int grid_cols = 0;
  int stride = 1;
  cv::Rect roi;  // the region sampled, in image pixels (the whole image when none was given)

  Index size() const noexcept { return features.rows(); }
  // The pixel of candidate i (std::invalid_argument outside the grid). The mapping needs only
  // the grid, so it still works once `features` has been moved away.
  Index grid_size() const noexcept { return static_cast<Index>(grid_rows) * grid_cols; }
  Pixel pixel(Index candidate) const;
  // The candidate at a pixel, or -1 if the pixel is not one of the grid's (outside the region,
  // or between two sampled rows or columns).
  Index candidate(Pixel pixel) const noexcept;
};

class ImagePool {
 public:
  // For a model of these feature names (its columns, in order) and precisions, whose features
  // are standardised with `standardization` (a mean and sd per model feature; empty: the model
  // takes raw bank responses). Every name must be a feature of the bank; otherwise
  // std::invalid_argument naming those that are not.
  ImagePool(std::vector<std::string> feature_names, const VectorXd& precision,
            const Standardization& standardization, ImagePoolOptions options = {});
  ImagePool(const SmoothedBeta& model, const Standardization& standardization,
            ImagePoolOptions options = {});
  // With a FeatureScaler instead: it must hold every feature of the model, by name (other
  // features in it are ignored).
  ImagePool(const SmoothedBeta& model, const FeatureScaler& scaler, ImagePoolOptions options = {});

  // The pool of one image (8-bit BGR, or a float saturation image, as FilterBank::compute).
  // std::invalid_argument if the region does not fit in the image.
  PixelPool compute(const cv::Mat& image) const;
  // The same into `pool`, whose matrix is reallocated only if its size changes, and with the
  // bank's responses kept between calls: a robot asking about image after image of one size
  // pays for the memory once.
  void compute(const cv::Mat& image, PixelPool& pool) const;
  // With the depth image the height and object features need (FilterBank::compute).
  PixelPool compute_with_depth(const cv::Mat& image, const cv::Mat& depth) const;
  void compute_with_depth(const cv::Mat& image, const cv::Mat& depth, PixelPool& pool) const;
  bool needs_depth() const noexcept { return bank_.needs_depth(); }

  const std::vector<std::string>& feature_names() const noexcept { return names_; }
  // The model columns that are computed (non-zero precision), in increasing order.
  const std::vector<Index>& active() const noexcept { return active_; }
  const ImagePoolOptions& options() const noexcept { return options_; }

 private:
  std::vector<std::string> names_;
  std::vector<Index> active_;
  ImagePoolOptions options_;
  FilterBank bank_;      // restricted to the active features, in the order of active_
  FeatureScaler scaler_;  // the active features' standardisation, or none (no names)
  struct Workspace {       // the last call's bank responses; a call finding it busy makes its own
    std::mutex busy;
    cv::Mat responses;
  };
  std::shared_ptr<Workspace> workspace_ = std::make_shared<Workspace>();
};

}  // namespace smoothbeta::vision
