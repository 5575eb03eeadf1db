// The descriptor bank of Sec. 5.2 / Fig. 4. Every filter is a sum of separable terms,
// kernel(v, u) = sum_t weight_t * vertical_t(v) * horizontal_t(u), so a response is computed as
// horizontal 1-D passes (one per distinct horizontal kernel, shared by all the filters that use
// it) followed by one vertical 1-D pass per term. docs/FEATURES.md writes every kernel out.
#include "smoothbeta/vision/filter_bank.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <map>
#include <mutex>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "../fast_exp.hpp"  // the target's vector width

namespace smoothbeta::vision {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The vector type of the vertical passes: a GCC/Clang vector extension of floats as wide as the
// target's registers (src/fast_exp.hpp). A batch of kBatch terms times kChunkVecs vectors of
// columns are accumulated in registers: 21 of AVX-512's 32 (7 terms: the large groups have 14),
// 7 of AVX2's or SSE's 16. Measured on the project's machine; the choice changes no result.
constexpr int kFloatLanes = internal::kVecBytes / 4;
typedef float VecF __attribute__((vector_size(internal::kVecBytes)));
constexpr int kBatch = 7;  // the switch over active slots in compute() handles 1 to 7
constexpr int kChunkVecs = internal::kVecBytes == 64 ? 3 : 1;

// A centred 1-D kernel of length 2 radius + 1; index i is offset i - radius.
struct Kernel1D {
  int radius = 0;
  std::vector<double> taps;
};

struct Term {
  int horizontal;  // index into the bank's 1-D kernels
  int vertical;
  double weight;
};

struct Feature {
  std::string name;
  std::vector<Term> terms;
};

int radius_for(double sigma, double truncation) {
  return std::max(1, static_cast<int>(std::ceil(truncation * sigma)));
}

// Sampled Gaussian normalised to sum 1.
Kernel1D gaussian(double sigma, double truncation) {
  Kernel1D k;
  k.radius = radius_for(sigma, truncation);
  double sum = 0.0;
  for (int i = -k.radius; i <= k.radius; ++i) {
    k.taps.push_back(std::exp(-0.5 * i * i / (sigma * sigma)));
    sum += k.taps.back();
  }
  for (double& t : k.taps) t /= sum;
  return k;
}

// Second derivative of the sampled Gaussian, (u^2/sigma^4 - 1/sigma^2) g(u) with g as above,
// made to sum to exactly 0 by subtracting its sum times g (so a flat image gives 0).
Kernel1D gaussian_second(double sigma, double truncation) {
  const Kernel1D g = gaussian(sigma, truncation);
  Kernel1D k = g;
  double sum = 0.0;
  for (int i = -k.radius; i <= k.radius; ++i) {
    double& t = k.taps[static_cast<std::size_t>(i + k.radius)];
    t *= (i * i / (sigma * sigma) - 1.0) / (sigma * sigma);
    sum += t;
  }
  for (std::size_t i = 0; i < k.taps.size(); ++i) k.taps[i] -= sum * g.taps[i];
  return k;
}

// The Gaussian on offsets <= 0 (first = true) or >= 0, the centre included, renormalised.
Kernel1D half_gaussian(double sigma, double truncation, bool first) {
  Kernel1D k = gaussian(sigma, truncation);
  double sum = 0.0;
  for (int i = -k.radius; i <= k.radius; ++i) {
    double& t = k.taps[static_cast<std::size_t>(i + k.radius)];
    if ((first && i > 0) || (!first && i < 0)) t = 0.0;
    sum += t;
  }
  for (double& t : k.taps) t /= sum;
  return k;
}

Kernel1D fixed(std::vector<double> taps) {
  Kernel1D k;
  k.radius = static_cast<int>(taps.size() / 2);
  k.taps = std::move(taps);
  return k;
}

// (f(-h) - 2 f(0) + f(h)) / h^2.
Kernel1D second_difference(int h) {
  std::vector<double> taps(static_cast<std::size_t>(2 * h + 1), 0.0);
  taps.front() = taps.back() = 1.0 / (h * h);
  taps[static_cast<std::size_t>(h)] = -2.0 / (h * h);
  return fixed(std::move(taps));
}

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

void FilterBankOptions::validate() const {
  auto positive = [](const std::vector<double>& values, const char* name) {
    if (values.empty())
      throw std::invalid_argument(std::string("FilterBankOptions::") + name + " is empty");
    for (double v : values)
      if (!(v > 0.0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("FilterBankOptions::") + name + ": " + number(v) +
                                    " is not a positive number");
  };
  positive(scales, "scales");
  positive(skews, "skews");
  for (double a : sobel_angles_deg)
    if (!std::isfinite(a))
      throw std::invalid_argument("FilterBankOptions::sobel_angles_deg must be finite");
  for (int h : laplacian_spacings)
    if (h < 1) throw std::invalid_argument("FilterBankOptions::laplacian_spacings must be >= 1");
  if (!(truncation >= 1.0) || !std::isfinite(truncation))
    throw std::invalid_argument("FilterBankOptions::truncation must be >= 1");
  if (stride < 1)
    throw std::invalid_argument("FilterBankOptions::stride must be >= 1, got " +
                                std::to_string(stride));
  if (roi.width < 0 || roi.height < 0)
    throw std::invalid_argument("FilterBankOptions::roi has a negative size");
}

// The bank's definition: its 1-D kernels and features. Kept out of the header so that the
// layout can change without touching users.
struct FilterBank::Plan {
  std::vector<Kernel1D> kernels;
  std::vector<Feature> features;
  int max_radius = 0;
  std::map<std::string, int> index;  // kernel key -> position in `kernels`

  int add(const std::string& key, const std::function<Kernel1D()>& make) {
    const auto found = index.find(key);
    if (found != index.end()) return found->second;
    kernels.push_back(make());
    max_radius = std::max(max_radius, kernels.back().radius);
    return index[key] = static_cast<int>(kernels.size()) - 1;
  }
};

FilterBank::FilterBank(FilterBankOptions options) : options_(std::move(options)) {
  options_.validate();
  auto plan = std::make_shared<Plan>();
  const double trunc = options_.truncation;
  auto gauss = [&](double sigma) {
    return plan->add("g" + number(sigma), [&] { return gaussian(sigma, trunc); });
  };
  auto second = [&](double sigma) {
    return plan->add("g2_" + number(sigma), [&] { return gaussian_second(sigma, trunc); });
  };
  auto half = [&](double sigma, bool first) {
    return plan->add((first ? "hl" : "hr") + number(sigma),
                     [&] { return half_gaussian(sigma, trunc, first); });
  };
  const int delta = plan->add("delta", [] { return fixed({1.0}); });
  auto add = [&](std::string name, std::vector<Term> terms) {
    plan->features.push_back(Feature{std::move(name), std::move(terms)});
  };
  const auto& scales = options_.scales;
  for (std::size_t i = 0; i < scales.size(); ++i)
    add("gauss_s" + std::to_string(i), {{gauss(scales[i]), gauss(scales[i]), 1.0}});
  // Half-planes in image coordinates (rows grow downwards): "top" keeps the rows above the
  // pixel (vertical offsets <= 0), "left" the columns to its left.
  for (std::size_t i = 0; i < scales.size(); ++i) {
    const double s = scales[i];
    const std::string tag = "_s" + std::to_string(i);
    add("half_top" + tag, {{gauss(s), half(s, true), 1.0}});
    add("half_bottom" + tag, {{gauss(s), half(s, false), 1.0}});
    add("half_left" + tag, {{half(s, true), gauss(s), 1.0}});
    add("half_right" + tag, {{half(s, false), gauss(s), 1.0}});
  }
  // Scale-normalised: sigma^2 times the Laplacian, so responses are comparable across scales.
  for (std::size_t i = 0; i < scales.size(); ++i) {
    const double s = scales[i];
    add("log_s" + std::to_string(i), {{second(s), gauss(s), s * s}, {gauss(s), second(s), s * s}});
  }
  for (std::size_t i = 0; i < scales.size(); ++i)
    for (std::size_t j = 0; j < options_.skews.size(); ++j) {
      const double sx = scales[i], sy = scales[i] * std::sqrt(options_.skews[j]);
      add("agauss_s" + std::to_string(i) + "_k" + std::to_string(j), {{gauss(sx), gauss(sy), 1.0}});
    }
  for (std::size_t i = 0; i < scales.size(); ++i)
    for (std::size_t j = 0; j < options_.skews.size(); ++j) {
      const double sx = scales[i], sy = scales[i] * std::sqrt(options_.skews[j]);
      add("alog_s" + std::to_string(i) + "_k" + std::to_string(j),
          {{second(sx), gauss(sy), sx * sx}, {gauss(sx), second(sy), sx * sx}});
    }
  // Steered Sobel: cos(a) d/dx + sin(a) d/dy, x to the right and y downwards.
  const int diff = plan->add("sobel_d", [] { return fixed({-1.0, 0.0, 1.0}); });
  const int smooth = plan->add("sobel_s", [] { return fixed({1.0, 2.0, 1.0}); });
  for (double a : options_.sobel_angles_deg) {
    const double rad = a * kPi / 180.0;
    add("sobel_a" + number(a), {{diff, smooth, std::cos(rad)}, {smooth, diff, std::sin(rad)}});
  }
  for (int h : options_.laplacian_spacings) {
    const int d2 = plan->add("d2_" + std::to_string(h), [h] { return second_difference(h); });
    add("laplacian_h" + std::to_string(h), {{d2, delta, 1.0}, {delta, d2, 1.0}});
  }
  for (const Feature& f : plan->features) names_.push_back(f.name);
  plan_ = std::move(plan);
  workspace_ = std::make_shared<Workspace>();
}

cv::Mat FilterBank::saturation(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("FilterBank: the image is empty");
  if (image.type() == CV_32FC1) return image.clone();
  if (image.type() != CV_8UC3)
    throw std::invalid_argument(
        "FilterBank: expected an 8-bit 3-channel BGR image or a 1-channel float saturation "
        "image, got OpenCV type " +
        std::to_string(image.type()));
  cv::Mat hsv;
  cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
  cv::Mat s;
  cv::extractChannel(hsv, s, 1);
  cv::Mat out;
  s.convertTo(out, CV_32F, 1.0 / 255.0);
  return out;
}

cv::Mat FilterBank::kernel(int feature) const {
  if (feature < 0 || feature >= size())
    throw std::invalid_argument("FilterBank::kernel: no feature " + std::to_string(feature));
  const Feature& f = plan_->features[static_cast<std::size_t>(feature)];
  int r = 0;
  for (const Term& t : f.terms)
    r = std::max({r, plan_->kernels[static_cast<std::size_t>(t.horizontal)].radius,
                  plan_->kernels[static_cast<std::size_t>(t.vertical)].radius});
  cv::Mat k = cv::Mat::zeros(2 * r + 1, 2 * r + 1, CV_64F);
  for (const Term& t : f.terms) {
    const Kernel1D& h = plan_->kernels[static_cast<std::size_t>(t.horizontal)];
    const Kernel1D& v = plan_->kernels[static_cast<std::size_t>(t.vertical)];
    for (int dv = -v.radius; dv <= v.radius; ++dv)
      for (int du = -h.radius; du <= h.radius; ++du)
        k.at<double>(r + dv, r + du) += t.weight * v.taps[static_cast<std::size_t>(dv + v.radius)] *
                                        h.taps[static_cast<std::size_t>(du + h.radius)];
  }
  return k;
}

cv::Mat FilterBank::contact_sheet(int cell) const {
  if (cell < 8) throw std::invalid_argument("FilterBank::contact_sheet: cell must be >= 8");
  const int columns = 13, label = 14;
  const int grid_rows = (size() + columns - 1) / columns;
  cv::Mat sheet(grid_rows * (cell + label), columns * cell, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int f = 0; f < size(); ++f) {
    const cv::Mat k = kernel(f);
    double lo, hi;
    cv::minMaxLoc(k, &lo, &hi);
    const double scale = std::max(std::abs(lo), std::abs(hi));
    cv::Mat grey;
    k.convertTo(grey, CV_8U, scale > 0 ? 127.0 / scale : 0.0, 128.0);
    cv::Mat resized;
    // Small stencils stay crisp, large kernels are averaged down.
    cv::resize(grey, resized, cv::Size(cell - 4, cell - 4), 0, 0,
               k.rows < cell ? cv::INTER_NEAREST : cv::INTER_AREA);
    cv::Mat bgr;
    cv::cvtColor(resized, bgr, cv::COLOR_GRAY2BGR);
    const int x = (f % columns) * cell, y = (f / columns) * (cell + label);
    bgr.copyTo(sheet(cv::Rect(x + 2, y + 2, cell - 4, cell - 4)));
    cv::putText(sheet, names_[static_cast<std::size_t>(f)], cv::Point(x + 2, y + cell + 9),
                cv::FONT_HERSHEY_PLAIN, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return sheet;
}

namespace {

// The non-zero taps of a 1-D kernel, with the symmetric ones paired: a Gaussian tap at +i and
// -i has one weight, so w (a + b) costs one multiplication for two taps.
struct Taps {
  struct Pair {
    int a, b;
    float w;
  };
  struct Single {
    int a;
    float w;
  };
  std::vector<Pair> pairs;
  std::vector<Single> singles;
};

Taps make_taps(const Kernel1D& k) {
  Taps out;
  auto at = [&](int i) {
    return static_cast<float>(k.taps[static_cast<std::size_t>(i + k.radius)]);
  };
  if (at(0) != 0.0f) out.singles.push_back({0, at(0)});
  for (int i = 1; i <= k.radius; ++i) {
    if (at(i) == at(-i)) {
      if (at(i) != 0.0f) out.pairs.push_back({-i, i, at(i)});
    } else {
      if (at(-i) != 0.0f) out.singles.push_back({-i, at(-i)});
      if (at(i) != 0.0f) out.singles.push_back({i, at(i)});
    }
  }
  return out;
}

// out[j] += sum over taps of weight * source(offset)[j * step], j < n. Taps are taken four at
// a time so that each pass over `out` (kept in L1) does eight multiply-adds, not one. Step is a
// template parameter so that the common unit step compiles to plain vector loads.
template <int kStep, class Source>
void accumulate_steps(float* __restrict out, int n, int step, const Taps& taps, Source source) {
  const int st = kStep > 0 ? kStep : step;
  std::size_t t = 0;
  for (; t + 4 <= taps.pairs.size(); t += 4) {
    const Taps::Pair* p = &taps.pairs[t];
    const float *a0 = source(p[0].a), *b0 = source(p[0].b), *a1 = source(p[1].a),
                *b1 = source(p[1].b), *a2 = source(p[2].a), *b2 = source(p[2].b),
                *a3 = source(p[3].a), *b3 = source(p[3].b);
    const float w0 = p[0].w, w1 = p[1].w, w2 = p[2].w, w3 = p[3].w;
    for (int j = 0; j < n; ++j) {
      const int i = j * st;
      out[j] +=
          w0 * (a0[i] + b0[i]) + w1 * (a1[i] + b1[i]) + w2 * (a2[i] + b2[i]) + w3 * (a3[i] + b3[i]);
    }
  }
  for (; t < taps.pairs.size(); ++t) {
    const float *a = source(taps.pairs[t].a), *b = source(taps.pairs[t].b);
    const float w = taps.pairs[t].w;
    for (int j = 0; j < n; ++j) out[j] += w * (a[j * st] + b[j * st]);
  }
  for (const Taps::Single& s1 : taps.singles) {
    const float* a = source(s1.a);
    for (int j = 0; j < n; ++j) out[j] += s1.w * a[j * st];
  }
}

// Transposes 8 x 8 floats held in 8 vectors (r[a][b] -> r[b][a]) with three rounds of
// shuffles: pairs of elements, pairs of pairs, halves.
typedef float V8 __attribute__((vector_size(32)));
typedef int I8 __attribute__((vector_size(32)));
SMOOTHBETA_INLINE void transpose8(V8 (&r)[8]) {
  const I8 lo = {0, 8, 1, 9, 4, 12, 5, 13}, hi = {2, 10, 3, 11, 6, 14, 7, 15};
  const I8 lo2 = {0, 1, 8, 9, 4, 5, 12, 13}, hi2 = {2, 3, 10, 11, 6, 7, 14, 15};
  const I8 lo4 = {0, 1, 2, 3, 8, 9, 10, 11}, hi4 = {4, 5, 6, 7, 12, 13, 14, 15};
  V8 t[8], u[8];
  for (int k = 0; k < 4; ++k) {
    t[2 * k] = __builtin_shuffle(r[2 * k], r[2 * k + 1], lo);
    t[2 * k + 1] = __builtin_shuffle(r[2 * k], r[2 * k + 1], hi);
  }
  for (int k = 0; k < 2; ++k) {
    u[4 * k] = __builtin_shuffle(t[4 * k], t[4 * k + 2], lo2);
    u[4 * k + 1] = __builtin_shuffle(t[4 * k], t[4 * k + 2], hi2);
    u[4 * k + 2] = __builtin_shuffle(t[4 * k + 1], t[4 * k + 3], lo2);
    u[4 * k + 3] = __builtin_shuffle(t[4 * k + 1], t[4 * k + 3], hi2);
  }
  for (int k = 0; k < 4; ++k) {
    r[k] = __builtin_shuffle(u[k], u[k + 4], lo4);
    r[k + 4] = __builtin_shuffle(u[k], u[k + 4], hi4);
  }
}

// out[x * nf + f] = planes[f * width + x]: one output row from planar to interleaved, in 8 x 8
// blocks transposed in registers (element by element this was a fifth of the bank's time).
void interleave(const float* planes, std::size_t width, int nf, int cols, float* out) {
  int x0 = 0;
  for (; x0 + 8 <= cols; x0 += 8) {
    int f = 0;
    for (; f + 8 <= nf; f += 8) {
      V8 r[8];
      for (int a = 0; a < 8; ++a)
        std::memcpy(&r[a], planes + static_cast<std::size_t>(f + a) * width + x0, sizeof r[a]);
      transpose8(r);
      for (int b = 0; b < 8; ++b)
        std::memcpy(out + static_cast<std::size_t>(x0 + b) * nf + f, &r[b], sizeof r[b]);
    }
    for (; f < nf; ++f)
      for (int b = 0; b < 8; ++b)
        out[static_cast<std::size_t>(x0 + b) * nf + f] =
            planes[static_cast<std::size_t>(f) * width + static_cast<std::size_t>(x0 + b)];
  }
  for (; x0 < cols; ++x0)
    for (int f = 0; f < nf; ++f)
      out[static_cast<std::size_t>(x0) * nf + f] =
          planes[static_cast<std::size_t>(f) * width + static_cast<std::size_t>(x0)];
}

// acc[i] += c[v * kBatch + i] * row v, for the first N slots and rows v < n, columns [x0, x0 +
// kChunkVecs vectors): one load of each row chunk serves N multiply-adds.
template <int N>
SMOOTHBETA_INLINE void accumulate_rows(VecF (&acc)[kBatch][kChunkVecs], const float* const* rows,
                                       const float* c, int n, int x0) {
  for (int v = 0; v < n; ++v, c += kBatch) {
    VecF r[kChunkVecs];
    for (int j = 0; j < kChunkVecs; ++j)
      std::memcpy(&r[j], rows[v] + x0 + j * kFloatLanes, sizeof r[j]);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < kChunkVecs; ++j) acc[i][j] += c[i] * r[j];
  }
}

template <class Source>
void accumulate(float* out, int n, int step, const Taps& taps, Source source) {
  if (step == 1)
    accumulate_steps<1>(out, n, 1, taps, source);
  else
    accumulate_steps<0>(out, n, step, taps, source);
}

}  // namespace

struct FilterBank::Workspace {
  std::mutex busy;
  std::vector<cv::Mat> horizontal;
};

cv::Mat FilterBank::compute(const cv::Mat& image) const {
  cv::Mat features;
  compute(image, features);
  return features;
}

void FilterBank::compute(const cv::Mat& image, cv::Mat& result) const {
  const cv::Mat sat = saturation(image);
  const int rows = sat.rows, cols = sat.cols;
  const cv::Rect roi = options_.roi.area() > 0 ? options_.roi : cv::Rect(0, 0, cols, rows);
  if ((roi & cv::Rect(0, 0, cols, rows)) != roi)
    throw std::invalid_argument("FilterBank: the region of interest lies outside the image");
  const int stride = options_.stride;
  const int out_rows = (roi.height + stride - 1) / stride;
  const int out_cols = (roi.width + stride - 1) / stride;
  const std::size_t nk = plan_->kernels.size();
  const int nf = size();

  std::vector<Taps> taps(nk);
  std::vector<char> horizontal_used(nk, 0);
  for (std::size_t k = 0; k < nk; ++k) taps[k] = make_taps(plan_->kernels[k]);
  for (const Feature& f : plan_->features)
    for (const Term& t : f.terms) horizontal_used[static_cast<std::size_t>(t.horizontal)] = 1;

  // Horizontal passes, one per distinct horizontal kernel, for every image row but only at the
  // output columns. Each row is first extended by reflection (BORDER_REFLECT_101; along each
  // axis in turn, which is the 2-D rule for separable kernels), so the tap loops need no
  // index arithmetic and vectorise along the row.
  const int pad = plan_->max_radius;
  // The intermediate planes are reused from the last call when nobody else is using them
  // (fresh pages cost more than the filtering on some machines); a concurrent call gets its own.
  std::unique_lock<std::mutex> lock(workspace_->busy, std::try_to_lock);
  std::vector<cv::Mat> own;
  std::vector<cv::Mat>& horizontal = lock.owns_lock() ? workspace_->horizontal : own;
  horizontal.resize(nk);
  // Rows padded with zeros to whole chunks of vectors for the vertical passes.
  const int chunk = kChunkVecs * kFloatLanes;
  const int padded_cols = (out_cols + chunk - 1) / chunk * chunk;
  for (std::size_t k = 0; k < nk; ++k)
    if (horizontal_used[k]) horizontal[k].create(rows, padded_cols, CV_32F);
#pragma omp parallel
  {
    std::vector<float> padded(static_cast<std::size_t>(cols + 2 * pad));
#pragma omp for schedule(static)
    for (int y = 0; y < rows; ++y) {
      const float* in = sat.ptr<float>(y);
      for (int i = -pad; i < cols + pad; ++i)
        padded[static_cast<std::size_t>(i + pad)] =
            in[cv::borderInterpolate(i, cols, cv::BORDER_REFLECT_101)];
      for (std::size_t k = 0; k < nk; ++k) {
        if (!horizontal_used[k]) continue;
        float* out = horizontal[k].ptr<float>(y);
        std::fill(out, out + padded_cols, 0.0f);
        const float* origin = padded.data() + pad + roi.x;
        accumulate(out, out_cols, stride, taps[k],
                   [origin](int offset) { return origin + offset; });
      }
    }
  }

  // Vertical passes, output row by output row. The terms are grouped by the horizontal plane
  // they read (a plane feeds up to 14 terms: the Gaussian, the 6 skews, the Laplacians), in
  // batches of kBatch terms; for each batch and each chunk of kChunkVecs vectors of columns, the
  // plane rows are streamed once and every term of the batch accumulates in registers, so each
  // row chunk loaded serves kBatch multiply-adds. Terms shorter than their batch's longest have
  // zero coefficients at the extra offsets. Every output is a sum over source rows in increasing
  // order, whatever the thread count or vector width. Each feature's line goes to a planar
  // buffer, then into the result, where each pixel's nf values are contiguous.
  struct Batch {
    int features[kBatch];  // -1 for an unused slot
    int radius;
    std::vector<float> c;  // c[(v + radius) * kBatch + i]: weight x vertical tap of slot i
    // Offsets [first, last] (from -radius) at which exactly `active` slots have taps: slots are
    // longest first, so the active ones are always the first `active`, and the zeros of the
    // shorter terms are skipped.
    struct Segment {
      int first, last, active;
    };
    std::vector<Segment> segments;
  };
  std::vector<std::vector<Batch>> batches(nk);
  {
    std::vector<std::vector<std::pair<int, const Term*>>> by_plane(nk);
    for (int f = 0; f < nf; ++f)
      for (const Term& t : plan_->features[static_cast<std::size_t>(f)].terms)
        by_plane[static_cast<std::size_t>(t.horizontal)].emplace_back(f, &t);
    for (std::size_t k = 0; k < nk; ++k) {
      auto& terms = by_plane[k];
      auto radius_of = [&](const std::pair<int, const Term*>& t) {
        return plan_->kernels[static_cast<std::size_t>(t.second->vertical)].radius;
      };
      // Longest first, so that a batch's terms have similar lengths.
      std::stable_sort(terms.begin(), terms.end(),
                       [&](const auto& a, const auto& b) { return radius_of(a) > radius_of(b); });
      for (std::size_t b0 = 0; b0 < terms.size(); b0 += kBatch) {
        Batch batch;
        batch.radius = radius_of(terms[b0]);
        batch.c.assign(static_cast<std::size_t>((2 * batch.radius + 1) * kBatch), 0.0f);
        for (int i = 0; i < kBatch; ++i) {
          batch.features[i] = -1;
          if (b0 + static_cast<std::size_t>(i) >= terms.size()) continue;
          const auto& [f, term] = terms[b0 + static_cast<std::size_t>(i)];
          const Kernel1D& v = plan_->kernels[static_cast<std::size_t>(term->vertical)];
          batch.features[i] = f;
          for (int o = -v.radius; o <= v.radius; ++o)
            batch.c[static_cast<std::size_t>((o + batch.radius) * kBatch + i)] =
                static_cast<float>(term->weight * v.taps[static_cast<std::size_t>(o + v.radius)]);
        }
        // Slot radii, longest first; -1 for unused slots.
        int radius[kBatch];
        for (int i = 0; i < kBatch; ++i)
          radius[i] = batch.features[i] < 0
                          ? -1
                          : plan_
                                ->kernels[static_cast<std::size_t>(
                                    terms[b0 + static_cast<std::size_t>(i)].second->vertical)]
                                .radius;
        for (int v = -batch.radius; v <= batch.radius;) {
          int active = 0;
          while (active < kBatch && radius[active] >= std::abs(v)) ++active;
          int last = v;
          auto count_at = [&](int o) {
            int a = 0;
            while (a < kBatch && radius[a] >= std::abs(o)) ++a;
            return a;
          };
          while (last + 1 <= batch.radius && count_at(last + 1) == active) ++last;
          batch.segments.push_back({v, last, active});
          v = last + 1;
        }
        batches[k].push_back(std::move(batch));
      }
    }
  }

  result.create(out_rows, out_cols, CV_32FC(nf));
  const std::size_t width = static_cast<std::size_t>(padded_cols);
#pragma omp parallel
  {
    std::vector<float> planes(static_cast<std::size_t>(nf) * width);
    std::vector<const float*> source(static_cast<std::size_t>(2 * pad + 1));
#pragma omp for schedule(static)
    for (int oy = 0; oy < out_rows; ++oy) {
      const int y = roi.y + oy * stride;
      std::fill(planes.begin(), planes.end(), 0.0f);
      for (std::size_t k = 0; k < nk; ++k) {
        for (const Batch& batch : batches[k]) {
          const int R = batch.radius;
          for (int v = -R; v <= R; ++v)
            source[static_cast<std::size_t>(v + R)] = horizontal[k].ptr<float>(
                cv::borderInterpolate(y + v, rows, cv::BORDER_REFLECT_101));
          for (int x0 = 0; x0 < padded_cols; x0 += kChunkVecs * kFloatLanes) {
            VecF acc[kBatch][kChunkVecs] = {};
            for (const Batch::Segment& seg : batch.segments) {
              const float* const* rows_from = source.data() + (seg.first + R);
              const float* c = batch.c.data() + static_cast<std::size_t>(seg.first + R) * kBatch;
              const int n = seg.last - seg.first + 1;
              switch (seg.active) {
                case 7:
                  accumulate_rows<7>(acc, rows_from, c, n, x0);
                  break;
                case 6:
                  accumulate_rows<6>(acc, rows_from, c, n, x0);
                  break;
                case 5:
                  accumulate_rows<5>(acc, rows_from, c, n, x0);
                  break;
                case 4:
                  accumulate_rows<4>(acc, rows_from, c, n, x0);
                  break;
                case 3:
                  accumulate_rows<3>(acc, rows_from, c, n, x0);
                  break;
                case 2:
                  accumulate_rows<2>(acc, rows_from, c, n, x0);
                  break;
                default:
                  accumulate_rows<1>(acc, rows_from, c, n, x0);
                  break;
              }
            }
            for (int i = 0; i < kBatch; ++i) {
              if (batch.features[i] < 0) continue;
              float* line =
                  planes.data() + static_cast<std::size_t>(batch.features[i]) * width + x0;
              for (int j = 0; j < kChunkVecs; ++j) {
                VecF l;
                std::memcpy(&l, line + j * kFloatLanes, sizeof l);
                l += acc[i][j];
                std::memcpy(line + j * kFloatLanes, &l, sizeof l);
              }
            }
          }
        }
      }
      interleave(planes.data(), width, nf, out_cols, result.ptr<float>(oy));
    }
  }
}

}  // namespace smoothbeta::vision
