// The passes of the descriptor bank (filter_bank_plan.hpp describes the batches): horizontal
// 1-D kernels along every image row, then the vertical kernels of every term, both with
// several kernels accumulating in registers at once; then each output row from planar to
// interleaved. Every output is a sum over taps in a fixed order, so results depend neither on
// the thread count nor, with FMA contraction off (CMakeLists.txt), on the vector width.
#include <algorithm>
#include <cstdint>
#include <mutex>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "../interrupt_poll.hpp"
#include "filter_bank_passes.hpp"
#include "filter_bank_plan.hpp"
#include "smoothbeta/limits.hpp"
#include "smoothbeta/vision/depth.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::vision {
namespace {

using detail::Batch;
using detail::interleave;
using detail::kBatch;
using detail::kChunkVecs;
using detail::kFloatLanes;
using detail::round_up;
using detail::run_batch;
using detail::store;
using detail::VecF;

}  // namespace

cv::Mat FilterBank::compute(const cv::Mat& image) const {
  cv::Mat features;
  compute(image, features);
  return features;
}

std::uint64_t FilterBank::memory_for(int rows, int cols) const {
  if (rows <= 0 || cols <= 0) return 0;
  if (!parts_.empty()) {  // each part in turn, its plane, and the interleaved result
    std::uint64_t most = 0;
    for (const Part& part : parts_) most = std::max(most, part.bank->memory_for(rows, cols));
    const cv::Rect roi = options_.roi.area() > 0 ? options_.roi : cv::Rect(0, 0, cols, rows);
    const auto s = static_cast<std::uint64_t>(options_.stride);
    const std::uint64_t out = (static_cast<std::uint64_t>(roi.height) + s - 1) / s *
                              ((static_cast<std::uint64_t>(roi.width) + s - 1) / s);
    return most + static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols) * 16 +
           out * static_cast<std::uint64_t>(size()) * sizeof(float);
  }
  const cv::Rect roi = options_.roi.area() > 0 ? options_.roi : cv::Rect(0, 0, cols, rows);
  const std::uint64_t stride = static_cast<std::uint64_t>(options_.stride);
  const std::uint64_t chunk = static_cast<std::uint64_t>(kChunkVecs * kFloatLanes);
  const auto up = [&](std::uint64_t v) { return (v + chunk - 1) / chunk * chunk; };
  const std::uint64_t r = static_cast<std::uint64_t>(rows), c = static_cast<std::uint64_t>(cols);
  const std::uint64_t out_rows = (static_cast<std::uint64_t>(roi.height) + stride - 1) / stride;
  const std::uint64_t out_cols = (static_cast<std::uint64_t>(roi.width) + stride - 1) / stride;
  const std::uint64_t f = sizeof(float);
  // The saturation: HSV (3 bytes a pixel), its S channel (1) and that as float (4).
  std::uint64_t bytes = r * c * 8;
  bytes += out_rows * out_cols * static_cast<std::uint64_t>(size()) * f;  // the responses
  if (options_.large_scale == LargeScaleMethod::kRecursive) {
    const detail::RecursivePlan& rp = plan_->recursive;
    bytes += rp.row_kernel.size() * r * up(out_cols) * f;
    bytes += (rp.column_filter.size() + 1) * r * up(c) * f;  // and the padded image
  } else {
    bytes += plan_->kernels.size() * r * up(out_cols) * f;
  }
  return bytes;
}

void FilterBank::compute(const cv::Mat& image, cv::Mat& result) const {
  compute_with_depth(image, cv::Mat(), result);
}

cv::Mat FilterBank::compute_with_depth(const cv::Mat& image, const cv::Mat& depth) const {
  cv::Mat features;
  compute_with_depth(image, depth, features);
  return features;
}

void FilterBank::compute_with_depth(const cv::Mat& image, const cv::Mat& depth,
                                    cv::Mat& result) const {
  if (!image.empty()) {
    const std::uint64_t needed = memory_for(image.rows, image.cols);
    const std::uint64_t limit = input_limits().max_image_bytes;
    if (needed > limit)
      throw LimitError("FilterBank: filtering this " + std::to_string(image.cols) + " x " +
                       std::to_string(image.rows) + " image (stride " +
                       std::to_string(options_.stride) + ", " + std::to_string(size()) +
                       " features) needs " + size_text(needed) + ", more than the limit of " +
                       size_text(limit) +
                       " (InputLimits::max_image_bytes; --max-image-memory): use a larger "
                       "stride, a region or fewer features, or raise the limit");
  }
  if (parts_.empty()) {
    compute_plane(saturation(image), result);
    return;
  }
  if (image.empty()) throw std::invalid_argument("FilterBank: the image is empty");
  if (needs_depth()) {
    if (depth.empty()) {
      const Part& part = *std::find_if(parts_.begin(), parts_.end(), [](const Part& p) {
        return vision::needs_depth(p.channel);
      });
      throw std::invalid_argument("FilterBank: feature '" +
                                  names_[static_cast<std::size_t>(part.output.front())] +
                                  "' needs a depth image, and none was given");
    }
    if (depth.type() != CV_32FC1 || depth.size() != image.size())
      throw std::invalid_argument(
          "FilterBank: the depth image must be single-channel float (CV_32F) of the colour "
          "image's size " +
          std::to_string(image.cols) + " x " + std::to_string(image.rows) + ", got type " +
          std::to_string(depth.type()) + " of " + std::to_string(depth.cols) + " x " +
          std::to_string(depth.rows));
  }
  std::unique_lock<std::mutex> lock(workspace_->busy, std::try_to_lock);
  cv::Mat own;
  cv::Mat& part_result = lock.owns_lock() ? workspace_->part : own;
  for (const Part& part : parts_) {
    cv::Mat plane;
    switch (part.channel) {
      case Channel::kSaturation:
        plane = saturation(image);
        break;
      case Channel::kValue:
        plane = value(image);
        break;
      case Channel::kHeight:
        plane = table_height(depth);
        break;
      case Channel::kObject: {
        value(image);  // the same check of the image as the value channel's
        segment_object(image, depth).convertTo(plane, CV_32F);
        break;
      }
    }
    part.bank->compute_plane(plane, part_result);
    if (&part == &parts_.front())
      result.create(part_result.rows, part_result.cols, CV_32FC(size()));
    const int nf = size(), nj = part_result.channels();
    // A feature set's channels are consecutive runs of features: one copy per pixel then.
    const bool run = part.output.back() - part.output.front() == nj - 1;
#pragma omp parallel for schedule(static)
    for (int y = 0; y < result.rows; ++y) {
      const float* from = part_result.ptr<float>(y);
      float* to = result.ptr<float>(y);
      for (int x = 0; x < result.cols; ++x) {
        const float* f = from + static_cast<std::size_t>(x) * nj;
        float* t = to + static_cast<std::size_t>(x) * nf;
        if (run) {
          std::copy_n(f, nj, t + part.output.front());
          continue;
        }
        for (int j = 0; j < nj; ++j) t[part.output[static_cast<std::size_t>(j)]] = f[j];
      }
    }
  }
}

void FilterBank::compute_plane(const cv::Mat& sat, cv::Mat& result) const {
  const int rows = sat.rows, cols = sat.cols;
  const cv::Rect roi = options_.roi.area() > 0 ? options_.roi : cv::Rect(0, 0, cols, rows);
  if ((roi & cv::Rect(0, 0, cols, rows)) != roi)
    throw std::invalid_argument("FilterBank: the region of interest lies outside the image");
  if (options_.large_scale == LargeScaleMethod::kRecursive) {
    compute_recursive(sat, roi, result);
    return;
  }
  const int stride = options_.stride;
  const int out_rows = (roi.height + stride - 1) / stride;
  const int out_cols = (roi.width + stride - 1) / stride;
  const int nf = size();
  const int chunk = kChunkVecs * kFloatLanes;
  // Horizontal results are computed at every column of the region (in whole chunks) and kept
  // at the output columns; planes are padded to whole chunks for the vertical passes.
  const int full_cols = round_up(roi.width, chunk);
  const int padded_cols = round_up(out_cols, chunk);
  const int pad = plan_->max_radius;

  std::unique_lock<std::mutex> lock(workspace_->busy, std::try_to_lock);
  std::vector<cv::Mat> own;
  std::vector<cv::Mat>& horizontal = lock.owns_lock() ? workspace_->horizontal : own;
  horizontal.resize(plan_->kernels.size());
  for (const Batch& batch : plan_->horizontal)
    for (int i = 0; i < kBatch; ++i)
      if (batch.slot[i] >= 0)
        horizontal[static_cast<std::size_t>(batch.slot[i])].create(rows, padded_cols, CV_32F);

  internal::ParallelStop stop;  // interrupt.hpp: polled between image rows
#pragma omp parallel
  {
    // Horizontal passes. Each image row is first extended by reflection (BORDER_REFLECT_101,
    // along each axis in turn, which is the 2-D rule for separable kernels), far enough for the
    // longest kernel and the last whole chunk.
    std::vector<float> padded(static_cast<std::size_t>(cols + 2 * pad + full_cols));
    std::vector<const float*> source(static_cast<std::size_t>(2 * pad + 1));
    std::vector<float> full(stride == 1 ? 0 : static_cast<std::size_t>(kBatch) * full_cols);
    VecF acc[kBatch][kChunkVecs];
#pragma omp for schedule(static)
    for (int y = 0; y < rows; ++y) {
      if (stop.skip()) continue;
      const float* in = sat.ptr<float>(y);
      for (int i = -pad; i < cols + pad + full_cols; ++i)
        padded[static_cast<std::size_t>(i + pad)] =
            in[cv::borderInterpolate(i, cols, cv::BORDER_REFLECT_101)];
      const float* origin = padded.data() + pad + roi.x;
      for (const Batch& batch : plan_->horizontal) {
        for (int o = -batch.radius; o <= batch.radius; ++o)
          source[static_cast<std::size_t>(o + batch.radius)] = origin + o;
        for (int x0 = 0; x0 < full_cols; x0 += chunk) {
          run_batch(batch, source.data(), x0, acc);
          for (int i = 0; i < kBatch; ++i) {
            if (batch.slot[i] < 0) continue;
            float* to = stride == 1
                            ? horizontal[static_cast<std::size_t>(batch.slot[i])].ptr<float>(y)
                            : full.data() + static_cast<std::size_t>(i) * full_cols;
            store(to + x0, acc[i], false);
          }
        }
        if (stride == 1) continue;
        for (int i = 0; i < kBatch; ++i) {  // keep every stride-th column
          if (batch.slot[i] < 0) continue;
          float* to = horizontal[static_cast<std::size_t>(batch.slot[i])].ptr<float>(y);
          const float* from = full.data() + static_cast<std::size_t>(i) * full_cols;
          for (int ox = 0; ox < out_cols; ++ox) to[ox] = from[ox * stride];
          std::fill(to + out_cols, to + padded_cols, 0.0f);
        }
      }
    }
  }

  // Vertical passes, output row by output row: for each horizontal plane, its terms in
  // batches, added into each feature's line of a planar buffer that is then interleaved into
  // the result.
  stop.throw_if_stopped();
  result.create(out_rows, out_cols, CV_32FC(nf));
  const std::size_t width = static_cast<std::size_t>(padded_cols);
#pragma omp parallel
  {
    std::vector<float> planes(static_cast<std::size_t>(nf) * width);
    std::vector<const float*> source(static_cast<std::size_t>(2 * pad + 1));
    VecF acc[kBatch][kChunkVecs];
#pragma omp for schedule(static)
    for (int oy = 0; oy < out_rows; ++oy) {
      if (stop.skip()) continue;
      const int y = roi.y + oy * stride;
      std::fill(planes.begin(), planes.end(), 0.0f);
      for (std::size_t k = 0; k < plan_->vertical.size(); ++k) {
        for (const Batch& batch : plan_->vertical[k]) {
          for (int o = -batch.radius; o <= batch.radius; ++o)
            source[static_cast<std::size_t>(o + batch.radius)] = horizontal[k].ptr<float>(
                cv::borderInterpolate(y + o, rows, cv::BORDER_REFLECT_101));
          for (int x0 = 0; x0 < padded_cols; x0 += chunk) {
            run_batch(batch, source.data(), x0, acc);
            for (int i = 0; i < kBatch; ++i)
              if (batch.slot[i] >= 0)
                store(planes.data() + static_cast<std::size_t>(batch.slot[i]) * width + x0, acc[i],
                      true);
          }
        }
      }
      interleave(planes.data(), width, nf, out_cols, result.ptr<float>(oy));
    }
  }
  stop.throw_if_stopped();
}

}  // namespace smoothbeta::vision
