// LargeScaleMethod::kRecursive: the bank with its large Gaussian-family kernels as recursive
// filters (recursive_gaussian.hpp), whose cost per pixel does not depend on sigma. The exact
// path produces its output row by row (a row of 151 planes fits in cache, the whole image's do
// not), while a recursion needs whole lines; filter_bank_plan.hpp (RecursivePlan) says how the
// terms are split so that every recursion runs along a whole image row or column.
#include <omp.h>

#include <algorithm>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>
#include <vector>

#include "../interrupt_poll.hpp"
#include "filter_bank_passes.hpp"
#include "filter_bank_plan.hpp"
#include "recursive_gaussian.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::vision {
namespace {

using detail::Batch;
using detail::kBatch;
using detail::kChunkVecs;
using detail::kFloatLanes;
using detail::RecursivePlan;
using detail::round_up;
using detail::VecF;

// out[i + pad] = row[i] for i in [-pad, end), reflected (BORDER_REFLECT_101) outside [0, cols).
void extend_row(const float* row, int cols, int pad, int end, float* out) {
  for (int i = -pad; i < 0; ++i)
    out[i + pad] = row[cv::borderInterpolate(i, cols, cv::BORDER_REFLECT_101)];
  std::copy(row, row + std::min(cols, end), out + pad);
  for (int i = cols; i < end; ++i)
    out[i + pad] = row[cv::borderInterpolate(i, cols, cv::BORDER_REFLECT_101)];
}

// lanes[x * L + l] = rows[l][x], x < cols, for the L = filter_lanes_width() rows: 8 x 8 blocks
// through register transposes where the width allows.
void to_lanes(const float* const* rows, int cols, float* lanes) {
  constexpr int L = kFloatLanes;
  int x0 = 0;
  if (L % 8 == 0)
    for (; x0 + 8 <= cols; x0 += 8)
      for (int b = 0; b < L; b += 8) {
        detail::V8 r[8];
        for (int a = 0; a < 8; ++a) std::memcpy(&r[a], rows[b + a] + x0, sizeof r[a]);
        detail::transpose8(r);
        for (int c = 0; c < 8; ++c)
          std::memcpy(lanes + static_cast<std::size_t>((x0 + c) * L + b), &r[c], sizeof r[c]);
      }
  for (; x0 < cols; ++x0)
    for (int l = 0; l < L; ++l) lanes[static_cast<std::size_t>(x0 * L + l)] = rows[l][x0];
}

// FIR batches along one extended row (origin: the first output column), into line[slot] at
// the output columns (every stride-th), added to it or not; `full` holds kBatch rows of
// full_cols when stride > 1.
// line[feature of lane l][ox] += weight of lane l * lanes[(x0 + ox * stride) * L + l].
void from_lanes(const std::vector<RecursivePlan::Lane>& group, const float* lanes, int x0,
                int stride, int out_cols, float* const* line) {
  constexpr int L = kFloatLanes;
  const int used = static_cast<int>(group.size());
  int ox0 = 0;
  if (L % 8 == 0 && stride == 1)
    for (; ox0 + 8 <= out_cols; ox0 += 8)
      for (int b = 0; b < used; b += 8) {
        detail::V8 r[8];
        for (int c = 0; c < 8; ++c)
          std::memcpy(&r[c], lanes + static_cast<std::size_t>((x0 + ox0 + c) * L + b), sizeof r[c]);
        detail::transpose8(r);  // r[a]: lane b + a at columns ox0..ox0 + 7
        for (int a = 0; a < 8 && b + a < used; ++a) {
          const RecursivePlan::Lane& lane = group[static_cast<std::size_t>(b + a)];
          float* to = line[lane.feature] + ox0;
          detail::V8 v;
          std::memcpy(&v, to, sizeof v);
          v += static_cast<float>(lane.weight) * r[a];
          std::memcpy(to, &v, sizeof v);
        }
      }
  for (int l = 0; l < used; ++l) {
    const RecursivePlan::Lane& lane = group[static_cast<std::size_t>(l)];
    const float w = static_cast<float>(lane.weight);
    float* to = line[lane.feature];
    for (int ox = ox0; ox < out_cols; ++ox)
      to[ox] += w * lanes[static_cast<std::size_t>((x0 + ox * stride) * L + l)];
  }
}

void fir_rows(const std::vector<Batch>& batches, const float* origin, int full_cols, int stride,
              int out_cols, float* const* line, bool add, float* full,
              std::vector<const float*>& source) {
  const int chunk = kChunkVecs * kFloatLanes;
  VecF acc[kBatch][kChunkVecs];
  for (const Batch& batch : batches) {
    for (int o = -batch.radius; o <= batch.radius; ++o)
      source[static_cast<std::size_t>(o + batch.radius)] = origin + o;
    for (int x0 = 0; x0 < full_cols; x0 += chunk) {
      detail::run_batch(batch, source.data(), x0, acc);
      for (int i = 0; i < kBatch; ++i) {
        if (batch.slot[i] < 0) continue;
        if (stride == 1)
          detail::store(line[batch.slot[i]] + x0, acc[i], add);
        else
          detail::store(full + static_cast<std::size_t>(i) * full_cols + x0, acc[i], false);
      }
    }
    if (stride == 1) continue;
    for (int i = 0; i < kBatch; ++i) {  // keep every stride-th column
      if (batch.slot[i] < 0) continue;
      float* to = line[batch.slot[i]];
      const float* from = full + static_cast<std::size_t>(i) * full_cols;
      for (int ox = 0; ox < out_cols; ++ox) to[ox] = (add ? to[ox] : 0.0f) + from[ox * stride];
    }
  }
}

}  // namespace

void FilterBank::Plan::make_recursive(double min_sigma) {
  RecursivePlan& rp = recursive;
  rp = {};
  auto is_recursive = [&](int k) {
    const detail::Kernel1D& kernel = kernels[static_cast<std::size_t>(k)];
    return kernel.gaussian && kernel.sigma >= min_sigma;
  };
  std::map<int, int> filter_of, row_plane, column_plane;  // kernel -> index
  auto filter = [&](int k) {
    const auto found = filter_of.find(k);
    if (found != filter_of.end()) return found->second;
    const detail::Kernel1D& kernel = kernels[static_cast<std::size_t>(k)];
    rp.filters.push_back(detail::make_recursive_kernel(kernel.shape, kernel.sigma));
    return filter_of[k] = static_cast<int>(rp.filters.size()) - 1;
  };
  auto plane = [&](std::map<int, int>& planes, int k, std::vector<int>& kernel_of) {
    const auto found = planes.find(k);
    if (found != planes.end()) return found->second;
    kernel_of.push_back(k);
    return planes[k] = static_cast<int>(kernel_of.size()) - 1;
  };
  std::vector<int> column_kernel;
  std::vector<std::vector<detail::BatchItem>> row_terms, column_terms;
  std::vector<RecursivePlan::Lane> lanes;
  for (std::size_t f = 0; f < features.size(); ++f)
    for (const detail::Term& t : features[f].terms) {
      const int feature = static_cast<int>(f);
      const int h = t.horizontal, v = t.vertical;
      const int h_radius = kernels[static_cast<std::size_t>(h)].radius;
      if (!is_recursive(v)) {  // horizontal first, as in the exact path
        const int p = plane(row_plane, h, rp.row_kernel);
        row_terms.resize(rp.row_kernel.size());
        row_terms[static_cast<std::size_t>(p)].push_back({feature, v, t.weight});
        rp.column_pad = std::max(rp.column_pad, kernels[static_cast<std::size_t>(v)].radius);
        if (!is_recursive(h)) rp.row_pad = std::max(rp.row_pad, h_radius);
        continue;
      }
      const int p = plane(column_plane, v, column_kernel);
      column_terms.resize(column_kernel.size());
      if (is_recursive(h)) {
        lanes.push_back({p, feature, filter(h), t.weight});
      } else {
        column_terms[static_cast<std::size_t>(p)].push_back({feature, h, t.weight});
        rp.row_pad = std::max(rp.row_pad, h_radius);
      }
    }
  std::vector<detail::BatchItem> row_fir;
  for (std::size_t p = 0; p < rp.row_kernel.size(); ++p) {
    const int k = rp.row_kernel[p];
    rp.row_filter.push_back(is_recursive(k) ? filter(k) : -1);
    if (!is_recursive(k)) row_fir.push_back({static_cast<int>(p), k, 1.0});
    rp.row_terms.push_back(detail::make_batches(row_terms[p], kernels));
  }
  rp.row_fir = detail::make_batches(row_fir, kernels);
  for (std::size_t p = 0; p < column_kernel.size(); ++p) {
    rp.column_filter.push_back(filter(column_kernel[p]));
    rp.column_terms.push_back(detail::make_batches(column_terms[p], kernels));
  }
  // Lanes of one kind together (lanes_compatible): by number of sections, then by where the
  // backward part starts (1, or 0 for the half-Gaussians after the pixel; none counts as 1).
  auto kind = [&](const RecursivePlan::Lane& lane) {
    const detail::RecursiveKernel& k = rp.filters[static_cast<std::size_t>(lane.filter)];
    return 2 * static_cast<int>(std::max(k.before.size(), k.after.size())) +
           (k.after.empty() ? 1 : k.after_start);
  };
  std::stable_sort(lanes.begin(), lanes.end(),
                   [&](const auto& a, const auto& b) { return kind(a) < kind(b); });
  const std::size_t width = static_cast<std::size_t>(detail::filter_lanes_width());
  for (std::size_t i = 0; i < lanes.size();) {
    std::size_t end = i + 1;
    while (end < lanes.size() && end - i < width && kind(lanes[end]) == kind(lanes[i])) ++end;
    rp.groups.emplace_back(lanes.begin() + static_cast<std::ptrdiff_t>(i),
                           lanes.begin() + static_cast<std::ptrdiff_t>(end));
    i = end;
  }
}

void FilterBank::compute_recursive(const cv::Mat& sat, const cv::Rect& roi, cv::Mat& result) const {
  const RecursivePlan& rp = plan_->recursive;
  const int rows = sat.rows, cols = sat.cols, stride = options_.stride;
  const int out_rows = (roi.height + stride - 1) / stride;
  const int out_cols = (roi.width + stride - 1) / stride;
  const int nf = size(), chunk = kChunkVecs * kFloatLanes, L = kFloatLanes;
  const int full_cols = round_up(roi.width, chunk);
  const int padded_cols = round_up(out_cols, chunk);
  const int image_cols = round_up(cols, chunk);  // the vertical planes cover the whole width
  const int pad = rp.row_pad;
  const int row_end = roi.x + full_cols + pad;  // the extended rows reach this far
  const std::size_t width = static_cast<std::size_t>(padded_cols);

  std::unique_lock<std::mutex> lock(workspace_->busy, std::try_to_lock);
  std::vector<cv::Mat> own_rows, own_columns;
  cv::Mat own_image;
  std::vector<cv::Mat>& row_planes = lock.owns_lock() ? workspace_->horizontal : own_rows;
  std::vector<cv::Mat>& column_planes = lock.owns_lock() ? workspace_->vertical : own_columns;
  cv::Mat& image = lock.owns_lock() ? workspace_->image : own_image;
  std::vector<Workspace::Scratch> own_scratch;
  std::vector<Workspace::Scratch>& scratch = lock.owns_lock() ? workspace_->scratch : own_scratch;
  scratch.resize(static_cast<std::size_t>(omp_get_max_threads()));
  auto buffer = [](std::vector<float>& v, std::size_t n) {
    v.resize(std::max(v.size(), n));
    return v.data();
  };
  row_planes.resize(rp.row_kernel.size());
  for (cv::Mat& p : row_planes) p.create(rows, padded_cols, CV_32F);
  column_planes.resize(rp.column_filter.size());
  for (cv::Mat& p : column_planes) p.create(rows, image_cols, CV_32F);
  image.create(rows, image_cols, CV_32F);  // whole vectors, columns past cols are 0
  for (int y = 0; y < rows; ++y) {
    std::copy(sat.ptr<float>(y), sat.ptr<float>(y) + cols, image.ptr<float>(y));
    std::fill(image.ptr<float>(y) + cols, image.ptr<float>(y) + image_cols, 0.0f);
  }

  // Shared passes on the image: the FIR horizontal planes row by row; the recursive ones L
  // image rows at a time, one per lane; the vertical planes down whole columns in strips.
  std::vector<int> recursive_rows;
  for (std::size_t p = 0; p < rp.row_filter.size(); ++p)
    if (rp.row_filter[p] >= 0) recursive_rows.push_back(static_cast<int>(p));
  const int blocks = (rows + L - 1) / L;
  const int strip = 4 * kFloatLanes, strips = (image_cols + strip - 1) / strip;
  const int row_tasks = static_cast<int>(recursive_rows.size()) * blocks;
  const int tasks = row_tasks + static_cast<int>(column_planes.size()) * strips;
  internal::ParallelStop stop;  // interrupt.hpp: polled between rows and tasks
#pragma omp parallel
  {
    Workspace::Scratch& sc = scratch[static_cast<std::size_t>(omp_get_thread_num())];
    float* padded = buffer(sc.padded, static_cast<std::size_t>(row_end + pad + 1));
    float* full = buffer(sc.full, static_cast<std::size_t>(kBatch) * full_cols);
    float* in = buffer(sc.in, static_cast<std::size_t>(cols) * L);
    float* out = buffer(sc.out, static_cast<std::size_t>(cols) * L);
    std::vector<const float*> source(
        static_cast<std::size_t>(2 * std::max(pad, rp.column_pad) + 1));
    std::vector<float*> lines(row_planes.size());
#pragma omp for schedule(static) nowait
    for (int y = 0; y < rows; ++y) {
      if (rp.row_fir.empty() || stop.skip()) continue;
      extend_row(sat.ptr<float>(y), cols, pad, row_end, padded);
      for (std::size_t p = 0; p < row_planes.size(); ++p) lines[p] = row_planes[p].ptr<float>(y);
      fir_rows(rp.row_fir, padded + pad + roi.x, full_cols, stride, out_cols, lines.data(), false,
               full, source);
      for (const Batch& batch : rp.row_fir)  // the padding past the output columns
        for (int i = 0; i < kBatch; ++i)
          if (batch.slot[i] >= 0)
            std::fill(lines[static_cast<std::size_t>(batch.slot[i])] + out_cols,
                      lines[static_cast<std::size_t>(batch.slot[i])] + padded_cols, 0.0f);
    }
#pragma omp for schedule(dynamic)
    for (int task = 0; task < tasks; ++task) {
      if (stop.skip()) continue;
      if (task < row_tasks) {  // L image rows along x, one per lane
        const int p = recursive_rows[static_cast<std::size_t>(task / blocks)];
        const int y0 = (task % blocks) * L;
        const float* src[kFloatLanes];
        for (int l = 0; l < L; ++l) src[l] = sat.ptr<float>(std::min(y0 + l, rows - 1));
        to_lanes(src, cols, in);
        const detail::RecursiveKernel* k[kFloatLanes];
        std::fill(k, k + L, &rp.filters[static_cast<std::size_t>(rp.row_filter[p])]);
        detail::filter_lanes(k, in, out, cols);
        for (int l = 0; l < L && y0 + l < rows; ++l) {
          float* to = row_planes[static_cast<std::size_t>(p)].ptr<float>(y0 + l);
          for (int ox = 0; ox < out_cols; ++ox)
            to[ox] = out[static_cast<std::size_t>((roi.x + ox * stride) * L + l)];
          std::fill(to + out_cols, to + padded_cols, 0.0f);
        }
      } else {  // a strip of columns of a vertical plane
        const int p = (task - row_tasks) / strips, x0 = ((task - row_tasks) % strips) * strip;
        cv::Mat& plane = column_planes[static_cast<std::size_t>(p)];
        detail::filter_columns(rp.filters[static_cast<std::size_t>(rp.column_filter[p])],
                               image.ptr<float>() + x0, image.step1(), rows,
                               std::min(strip, image_cols - x0), plane.ptr<float>() + x0,
                               plane.step1());
      }
    }
  }

  // Per output row: the vertical FIR terms of the horizontal planes, and the horizontal terms
  // of the vertical planes, added into each feature's line, then interleaved into the result.
  stop.throw_if_stopped();
  result.create(out_rows, out_cols, CV_32FC(nf));
#pragma omp parallel
  {
    Workspace::Scratch& sc = scratch[static_cast<std::size_t>(omp_get_thread_num())];
    float* lines = buffer(sc.lines, static_cast<std::size_t>(nf) * width);
    float* padded = buffer(sc.padded, static_cast<std::size_t>(row_end + pad + 1));
    float* full = buffer(sc.full, static_cast<std::size_t>(kBatch) * full_cols);
    float* in = buffer(sc.in, static_cast<std::size_t>(cols) * L);
    float* out = buffer(sc.out, static_cast<std::size_t>(cols) * L);
    std::vector<float*> line(static_cast<std::size_t>(nf));
    for (int f = 0; f < nf; ++f) line[static_cast<std::size_t>(f)] = lines + f * width;
    std::vector<const float*> source(
        static_cast<std::size_t>(2 * std::max(pad, rp.column_pad) + 1));
    VecF acc[kBatch][kChunkVecs];
#pragma omp for schedule(static)
    for (int oy = 0; oy < out_rows; ++oy) {
      if (stop.skip()) continue;
      const int y = roi.y + oy * stride;
      std::fill(lines, lines + static_cast<std::size_t>(nf) * width, 0.0f);
      for (std::size_t p = 0; p < row_planes.size(); ++p)
        for (const Batch& batch : rp.row_terms[p]) {
          for (int o = -batch.radius; o <= batch.radius; ++o)
            source[static_cast<std::size_t>(o + batch.radius)] = row_planes[p].ptr<float>(
                cv::borderInterpolate(y + o, rows, cv::BORDER_REFLECT_101));
          for (int x0 = 0; x0 < padded_cols; x0 += chunk) {
            detail::run_batch(batch, source.data(), x0, acc);
            for (int i = 0; i < kBatch; ++i)
              if (batch.slot[i] >= 0)
                detail::store(lines + static_cast<std::size_t>(batch.slot[i]) * width + x0, acc[i],
                              true);
          }
        }
      for (std::size_t p = 0; p < column_planes.size(); ++p) {
        if (rp.column_terms[p].empty()) continue;
        extend_row(column_planes[p].ptr<float>(y), cols, pad, row_end, padded);
        fir_rows(rp.column_terms[p], padded + pad + roi.x, full_cols, stride, out_cols, line.data(),
                 true, full, source);
      }
      for (const std::vector<RecursivePlan::Lane>& group : rp.groups) {  // a term per lane
        const int used = static_cast<int>(group.size());
        const float* src[kFloatLanes];
        const detail::RecursiveKernel* k[kFloatLanes];
        for (int l = 0; l < L; ++l) {
          const RecursivePlan::Lane& lane = group[static_cast<std::size_t>(std::min(l, used - 1))];
          src[l] = column_planes[static_cast<std::size_t>(lane.plane)].ptr<float>(y);
          k[l] = l < used ? &rp.filters[static_cast<std::size_t>(lane.filter)] : nullptr;
        }
        to_lanes(src, cols, in);
        detail::filter_lanes(k, in, out, cols);
        from_lanes(group, out, roi.x, stride, out_cols, line.data());
      }
      detail::interleave(lines, width, nf, out_cols, result.ptr<float>(oy));
    }
  }
  stop.throw_if_stopped();
}

}  // namespace smoothbeta::vision
