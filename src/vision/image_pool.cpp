// An image as a pool for one model (image_pool.hpp): the bank restricted to the model's active
// features, their standardisation, and the grid of candidates laid over the image.
#include "smoothbeta/vision/image_pool.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "smoothbeta/kernel.hpp"
#include "smoothbeta/limits.hpp"

namespace smoothbeta::vision {
namespace {

// A new pool is tens of MB (92 MB for 151 features at stride 2 of 640 x 480) and is written
// once, in one pass: on Linux most of that pass is page faults, one per 4 KB. Asking for huge
// pages (2 MB) where the kernel grants them on request (transparent_hugepage = madvise) makes
// them 512 times fewer. Only a hint: the values are the same either way.
void prefer_huge_pages(double* data, std::size_t count) {
#ifdef MADV_HUGEPAGE
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t first = (begin + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t last = (begin + count * sizeof(double)) & ~(kHuge - 1);
  if (last > first) ::madvise(reinterpret_cast<void*>(first), last - first, MADV_HUGEPAGE);
#else
  (void)data;
  (void)count;
#endif
}


// The bank's options for the active features, after checking every model feature is one of
// the bank's (an error names all that are not).
FilterBankOptions bank_options(const ImagePoolOptions& options,
                               const std::vector<std::string>& names,
                               const std::vector<Index>& active, Index precisions) {
  options.validate();
  if (precisions != static_cast<Index>(names.size()))
    throw std::invalid_argument("ImagePool: " + std::to_string(precisions) + " precisions for " +
                                std::to_string(names.size()) + " features");
  FilterBankOptions bank = options.bank;
  const std::vector<std::string> every = every_feature_name(bank);  // the kernels only
  const std::set<std::string> known(every.begin(), every.end());
  std::string unknown;
  for (const std::string& name : names)
    if (known.count(name) == 0) unknown += (unknown.empty() ? "'" : ", '") + name + "'";
  if (!unknown.empty())
    throw std::invalid_argument(
        "ImagePool: the model's features " + unknown +
        " are not features of the descriptor bank (`smoothbeta features --names` lists them)");
  for (const Index k : active) bank.features.push_back(names[static_cast<std::size_t>(k)]);
  return bank;
}

Standardization checked(const Standardization& standardization, Index dims) {
  if (!standardization.empty()) standardization.validate(dims);
  return standardization;
}

}  // namespace

void ImagePoolOptions::validate() const {
  if (!bank.features.empty())
    throw std::invalid_argument(
        "ImagePoolOptions::bank.features must be empty: the pool takes the model's features");
  bank.validate();
}

Pixel PixelPool::pixel(Index candidate) const {
  const Index n = grid_size();
  if (candidate < 0 || candidate >= n)
    throw std::invalid_argument("PixelPool::pixel: no candidate " + std::to_string(candidate) +
                                " in a pool of " + std::to_string(n));
  const int gy = static_cast<int>(candidate / grid_cols);
  const int gx = static_cast<int>(candidate % grid_cols);
  return {roi.y + gy * stride, roi.x + gx * stride};
}

Index PixelPool::candidate(Pixel p) const noexcept {
  const int dy = p.row - roi.y, dx = p.col - roi.x;
  if (dy < 0 || dx < 0 || dy % stride != 0 || dx % stride != 0) return -1;
  const int gy = dy / stride, gx = dx / stride;
  if (gy >= grid_rows || gx >= grid_cols) return -1;
  return static_cast<Index>(gy) * grid_cols + gx;
}

ImagePool::ImagePool(std::vector<std::string> feature_names, const VectorXd& precision,
                     const Standardization& standardization, ImagePoolOptions options)
    : names_(std::move(feature_names)),
      active_(active_features(precision)),
      options_(std::move(options)),
      bank_(bank_options(options_, names_, active_, precision.size())) {
  const Standardization s = checked(standardization, static_cast<Index>(names_.size()));
  if (s.empty() || active_.empty()) return;
  Standardization sub;
  sub.mean.resize(static_cast<Index>(active_.size()));
  sub.sd.resize(static_cast<Index>(active_.size()));
  for (std::size_t j = 0; j < active_.size(); ++j) {
    sub.mean(static_cast<Index>(j)) = s.mean(active_[j]);
    sub.sd(static_cast<Index>(j)) = s.sd(active_[j]);
  }
  scaler_ = FeatureScaler::from_standardization(sub, bank_.names());
}

ImagePool::ImagePool(const SmoothedBeta& model, const Standardization& standardization,
                     ImagePoolOptions options)
    : ImagePool(model.feature_names(), model.precision(), standardization, std::move(options)) {}

ImagePool::ImagePool(const SmoothedBeta& model, const FeatureScaler& scaler,
                     ImagePoolOptions options)
    : ImagePool(model.feature_names(), model.precision(),
                scaler.standardization(model.feature_names()), std::move(options)) {}

PixelPool ImagePool::compute(const cv::Mat& image) const {
  PixelPool pool;
  compute_with_depth(image, cv::Mat(), pool);
  return pool;
}

PixelPool ImagePool::compute_with_depth(const cv::Mat& image, const cv::Mat& depth) const {
  PixelPool pool;
  compute_with_depth(image, depth, pool);
  return pool;
}

void ImagePool::compute(const cv::Mat& image, PixelPool& pool) const {
  compute_with_depth(image, cv::Mat(), pool);
}

void ImagePool::compute_with_depth(const cv::Mat& image, const cv::Mat& depth,
                                   PixelPool& pool) const {
  if (image.empty()) throw std::invalid_argument("ImagePool: the image is empty");
  const FilterBankOptions& o = options_.bank;
  const cv::Rect whole(0, 0, image.cols, image.rows);
  pool.stride = o.stride;
  pool.roi = o.roi.area() > 0 ? o.roi : whole;
  if ((pool.roi & whole) != pool.roi)
    throw std::invalid_argument("ImagePool: the region of interest lies outside the image");
  pool.grid_rows = (pool.roi.height + o.stride - 1) / o.stride;
  pool.grid_cols = (pool.roi.width + o.stride - 1) / o.stride;
  const Index n = static_cast<Index>(pool.grid_rows) * pool.grid_cols;
  const Index d = static_cast<Index>(names_.size());
  const std::uint64_t bytes = static_cast<std::uint64_t>(n) * static_cast<std::uint64_t>(d) * 8;
  if (bytes > input_limits().max_image_bytes)
    throw LimitError("ImagePool: the " + std::to_string(n) + " candidates x " + std::to_string(d) +
                     " features of this image need " + size_text(bytes) +
                     ", more than the limit of " + size_text(input_limits().max_image_bytes) +
                     " (InputLimits::max_image_bytes; --max-image-memory): use a larger stride "
                     "or a region, or raise the limit");
  // No active feature: nothing to filter (and a bank of no features would mean all of them).
  if (active_.empty()) {
    FilterBank::saturation(image);  // the same checks of the image as with features
    pool.features.setZero(n, d);
    return;
  }
  std::unique_lock<std::mutex> lock(workspace_->busy, std::try_to_lock);
  cv::Mat own;
  cv::Mat& responses = lock.owns_lock() ? workspace_->responses : own;
  bank_.compute_with_depth(image, depth, responses);
  if (!scaler_.names().empty()) scaler_.apply(responses);
  // Response channel of each model column, or -1 (inactive: 0). Every entry is written once,
  // in one pass over the fresh matrix (no separate zero fill).
  std::vector<int> channel(static_cast<std::size_t>(d), -1);
  for (std::size_t j = 0; j < active_.size(); ++j)
    channel[static_cast<std::size_t>(active_[j])] = static_cast<int>(j);
  const bool fresh = pool.features.rows() * pool.features.cols() != n * d;
  pool.features.resize(n, d);
  if (fresh) prefer_huge_pages(pool.features.data(), static_cast<std::size_t>(n * d));
  const int a = responses.channels();
#pragma omp parallel for schedule(static)
  for (int gy = 0; gy < pool.grid_rows; ++gy) {
    const float* row = responses.ptr<float>(gy);
    for (int gx = 0; gx < pool.grid_cols; ++gx) {
      double* to = pool.features.row(static_cast<Index>(gy) * pool.grid_cols + gx).data();
      const float* from = row + static_cast<std::size_t>(gx) * a;
      for (Index k = 0; k < d; ++k) {
        const int c = channel[static_cast<std::size_t>(k)];
        to[k] = c >= 0 ? static_cast<double>(from[c]) : 0.0;
      }
    }
  }
}

}  // namespace smoothbeta::vision
