// The recursive Gaussian (src/vision/recursive_gaussian.hpp) against the sampled kernels it
// approximates, and the bank with LargeScaleMethod::kRecursive against direct filtering in
// double and against the exact bank. The bounds are those of docs/FEATURES.md ("Large scales"),
// each about twice the worst value measured.
#include "vision/recursive_gaussian.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::vision {
namespace {

using detail::GaussianShape;
using detail::RecursiveKernel;

const GaussianShape kShapes[] = {GaussianShape::kGaussian, GaussianShape::kSecond,
                                 GaussianShape::kHalfBefore, GaussianShape::kHalfAfter};
// The bank's scales and vertical scales: sqrt(2) steps from 1 to 32.
std::vector<double> sigmas() {
  std::vector<double> s;
  for (int i = 0; i <= 10; ++i) s.push_back(std::pow(2.0, i / 2.0));
  return s;
}

int reflect101(int i, int n) {
  while (i < 0 || i >= n) i = i < 0 ? -i : 2 * n - 2 - i;
  return i;
}

double range_of(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return *hi - *lo;
}

std::vector<double> random_line(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> x(static_cast<std::size_t>(n));
  for (double& v : x) v = u(rng);
  return x;
}

TEST(RecursiveGaussian, ImpulseResponseIsTheSampledKernel) {
  for (GaussianShape shape : kShapes)
    for (double sigma : sigmas()) {
      const RecursiveKernel k = detail::make_recursive_kernel(shape, sigma);
      const int r = static_cast<int>(std::ceil(12 * sigma));
      const std::vector<double> g = detail::sampled_kernel(shape, sigma, r);
      double err2 = 0, g2 = 0, worst = 0, peak = 0, sum = 0;
      for (int o = -r; o <= r; ++o) {
        const double e = k.tap(o) - g[static_cast<std::size_t>(o + r)];
        err2 += e * e;
        g2 += g[static_cast<std::size_t>(o + r)] * g[static_cast<std::size_t>(o + r)];
        worst = std::max(worst, std::abs(e));
        peak = std::max(peak, std::abs(g[static_cast<std::size_t>(o + r)]));
        sum += k.tap(o);
      }
      const std::string what =
          "shape " + std::to_string(static_cast<int>(shape)) + " sigma " + std::to_string(sigma);
      EXPECT_LT(worst, 1.2e-5 * peak) << what;
      EXPECT_LT(std::sqrt(err2 / g2), 1e-5) << what;
      EXPECT_NEAR(sum, shape == GaussianShape::kSecond ? 0.0 : 1.0, 1e-10) << what;
    }
}

TEST(RecursiveGaussian, RecursionIsItsImpulseResponse) {
  // An impulse far from the ends: the output around it is the kernel, mirrored.
  for (GaussianShape shape : kShapes) {
    const double sigma = 5.0;
    const RecursiveKernel k = detail::make_recursive_kernel(shape, sigma);
    const int n = 401, c = 200;
    std::vector<double> x(n, 0.0), y(n);
    x[c] = 1.0;
    detail::filter_line(k, x.data(), n, y.data());
    for (int o = -60; o <= 60; ++o) EXPECT_NEAR(y[c - o], k.tap(o), 1e-12) << o;
  }
}

TEST(RecursiveGaussian, RandomSignalsEqualDirectConvolution) {
  // Borders included: the direct sum reflects (BORDER_REFLECT_101) as often as its kernel of
  // radius 12 sigma needs, the recursion from its warm-up of 7 sigma.
  const int n = 500;
  const std::vector<double> x = random_line(n, 7);
  for (GaussianShape shape : kShapes)
    for (double sigma : sigmas()) {
      const RecursiveKernel k = detail::make_recursive_kernel(shape, sigma);
      const int r = static_cast<int>(std::ceil(12 * sigma));
      const std::vector<double> g = detail::sampled_kernel(shape, sigma, r);
      std::vector<double> fast(n), direct(n, 0.0);
      detail::filter_line(k, x.data(), n, fast.data());
      for (int i = 0; i < n; ++i)
        for (int o = -r; o <= r; ++o)
          direct[i] += g[static_cast<std::size_t>(o + r)] * x[reflect101(i + o, n)];
      double worst = 0;
      for (int i = 0; i < n; ++i) worst = std::max(worst, std::abs(fast[i] - direct[i]));
      EXPECT_LT(worst, 1e-5 * range_of(direct))
          << "shape " << static_cast<int>(shape) << " sigma " << sigma;
    }
}

TEST(RecursiveGaussian, FloatPassesEqualTheDoubleReference) {
  // filter_columns (one kernel, columns independent) and filter_lanes (a kernel per lane)
  // against filter_line in double, on random lines of the bank's image height; and lane 0,
  // the same kernel in both, bit for bit (a lane's result does not depend on its neighbours,
  // hence not on the vector width).
  const int n = 480, lanes = detail::filter_lanes_width();
  for (GaussianShape shape : kShapes)
    for (double sigma : {1.0, 4.0, 11.313708498984761, 32.0}) {
      std::vector<RecursiveKernel> kernels;
      for (int l = 0; l < lanes; ++l)  // lanes of one shape, sigma to 1.3 sigma
        kernels.push_back(detail::make_recursive_kernel(shape, sigma * (1.0 + 0.02 * l)));
      std::vector<const RecursiveKernel*> per_lane;
      for (const RecursiveKernel& k : kernels) per_lane.push_back(&k);
      std::vector<float> in(static_cast<std::size_t>(n * lanes)), columns(in.size()),
          interleaved(in.size());
      std::vector<std::vector<double>> x;
      for (int l = 0; l < lanes; ++l) {
        x.push_back(random_line(n, 100 + static_cast<unsigned>(l)));
        for (int i = 0; i < n; ++i)
          in[static_cast<std::size_t>(i * lanes + l)] = static_cast<float>(x[l][i]);
      }
      detail::filter_columns(kernels[0], in.data(), lanes, n, lanes, columns.data(), lanes);
      detail::filter_lanes(per_lane.data(), in.data(), interleaved.data(), n);
      for (int l = 0; l < lanes; ++l) {
        std::vector<double> same(n), own(n);
        detail::filter_line(kernels[0], x[l].data(), n, same.data());
        detail::filter_line(kernels[l], x[l].data(), n, own.data());
        double worst_columns = 0, worst_lanes = 0;
        for (int i = 0; i < n; ++i) {
          const std::size_t at = static_cast<std::size_t>(i * lanes + l);
          worst_columns = std::max(worst_columns, std::abs(columns[at] - same[i]));
          worst_lanes = std::max(worst_lanes, std::abs(interleaved[at] - own[i]));
        }
        if (l == 0) {  // the same kernel, other neighbours: a lane's result is its own
          for (int i = 0; i < n; ++i)
            ASSERT_EQ(columns[static_cast<std::size_t>(i * lanes)],
                      interleaved[static_cast<std::size_t>(i * lanes)]);
        }
        const std::string what = "shape " + std::to_string(static_cast<int>(shape)) + " sigma " +
                                 std::to_string(sigma) + " lane " + std::to_string(l);
        EXPECT_LT(worst_columns, 3e-5 * range_of(same)) << what;
        EXPECT_LT(worst_lanes, 8e-5 * range_of(own)) << what;
      }
    }
}

// The bank's features in double, by separable filtering with BORDER_REFLECT_101, with the
// kernels the recursive bank stands for: below the threshold (sigma 4) the FIR kernels of
// docs/FEATURES.md, truncated at 4 sigma; from it the untruncated sampled kernels (to 12 sigma).
struct Terms {
  std::vector<std::pair<std::vector<double>, std::vector<double>>> vh;  // (vertical, horizontal)
  std::vector<double> weight;
};

std::vector<double> kernel_of(GaussianShape shape, double sigma) {
  if (sigma >= 4.0)
    return detail::sampled_kernel(shape, sigma, static_cast<int>(std::ceil(12 * sigma)));
  // As the bank: s sqrt(k) = 2.0000000000000004 shares the kernel of scale 2 (radius 8).
  const int r = static_cast<int>(std::ceil(4 * sigma - 1e-9));
  std::vector<double> g;
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += std::exp(-i * i / (2 * sigma * sigma));
  for (int i = -r; i <= r; ++i) g.push_back(std::exp(-i * i / (2 * sigma * sigma)) / sum);
  std::vector<double> k = g;
  if (shape == GaussianShape::kSecond) {  // made to sum to 0 with g
    double second = 0;
    for (int i = -r; i <= r; ++i) {
      k[static_cast<std::size_t>(i + r)] *= (i * i / (sigma * sigma) - 1) / (sigma * sigma);
      second += k[static_cast<std::size_t>(i + r)];
    }
    for (std::size_t i = 0; i < k.size(); ++i) k[i] -= second * g[i];
  }
  if (shape == GaussianShape::kHalfBefore || shape == GaussianShape::kHalfAfter) {
    double half = 0;
    for (int i = -r; i <= r; ++i) {
      double& v = k[static_cast<std::size_t>(i + r)];
      if ((shape == GaussianShape::kHalfBefore && i > 0) ||
          (shape == GaussianShape::kHalfAfter && i < 0))
        v = 0;
      half += v;
    }
    for (double& v : k) v /= half;
  }
  return k;
}

// Terms of the Gaussian-family features from their names; false for the others.
bool terms_of(const std::string& name, const FilterBankOptions& o, Terms& t) {
  const auto g = GaussianShape::kGaussian, d2 = GaussianShape::kSecond;
  const auto at = [&](char c) {
    return std::stoi(name.substr(name.find(std::string("_") + c) + 2));
  };
  if (name.rfind("gauss_", 0) == 0 || name.rfind("log_", 0) == 0 || name.rfind("half_", 0) == 0) {
    const double s = o.scales[static_cast<std::size_t>(at('s'))];
    if (name[0] == 'g') t.vh = {{kernel_of(g, s), kernel_of(g, s)}};
    if (name[0] == 'l')
      t.vh = {{kernel_of(g, s), kernel_of(d2, s)}, {kernel_of(d2, s), kernel_of(g, s)}};
    if (name.rfind("half_top", 0) == 0)
      t.vh = {{kernel_of(GaussianShape::kHalfBefore, s), kernel_of(g, s)}};
    if (name.rfind("half_bottom", 0) == 0)
      t.vh = {{kernel_of(GaussianShape::kHalfAfter, s), kernel_of(g, s)}};
    if (name.rfind("half_left", 0) == 0)
      t.vh = {{kernel_of(g, s), kernel_of(GaussianShape::kHalfBefore, s)}};
    if (name.rfind("half_right", 0) == 0)
      t.vh = {{kernel_of(g, s), kernel_of(GaussianShape::kHalfAfter, s)}};
    t.weight.assign(t.vh.size(), name[0] == 'l' ? s * s : 1.0);
    return true;
  }
  if (name.rfind("agauss_", 0) == 0 || name.rfind("alog_", 0) == 0) {
    const double sx = o.scales[static_cast<std::size_t>(at('s'))];
    const double sy = sx * std::sqrt(o.skews[static_cast<std::size_t>(at('k'))]);
    if (name[1] == 'g')
      t.vh = {{kernel_of(g, sy), kernel_of(g, sx)}};
    else
      t.vh = {{kernel_of(g, sy), kernel_of(d2, sx)}, {kernel_of(d2, sy), kernel_of(g, sx)}};
    t.weight.assign(t.vh.size(), name[1] == 'g' ? 1.0 : sx * sx);
    return true;
  }
  return false;
}

cv::Mat random_image(int rows, int cols, unsigned seed) {
  cv::Mat s(rows, cols, CV_32F);
  cv::RNG rng(seed);
  rng.fill(s, cv::RNG::UNIFORM, 0.0, 1.0);
  return s;
}

FilterBankOptions recursive_options() {
  FilterBankOptions o;
  o.large_scale = LargeScaleMethod::kRecursive;
  return o;
}

double error_of(const cv::Mat& responses, int f, const cv::Mat& reference, double* range) {
  cv::Mat got;
  cv::extractChannel(responses, got, f);
  got.convertTo(got, CV_64F);
  double lo, hi;
  cv::minMaxLoc(reference, &lo, &hi);
  *range = hi - lo;
  return cv::norm(got, reference, cv::NORM_INF);
}

TEST(RecursiveBank, EqualsTheUntruncatedKernelsInDouble) {
  // Every Gaussian-family feature, borders included.
  const FilterBankOptions o = recursive_options();
  const FilterBank bank(o);
  const cv::Mat s = random_image(300, 290, 11);
  cv::Mat s64;
  s.convertTo(s64, CV_64F);
  const cv::Mat responses = bank.compute(s);
  for (int f = 0; f < bank.size(); ++f) {
    const std::string& name = bank.names()[static_cast<std::size_t>(f)];
    Terms t;
    if (!terms_of(name, o, t)) continue;
    cv::Mat reference = cv::Mat::zeros(s.size(), CV_64F);
    for (std::size_t i = 0; i < t.vh.size(); ++i) {
      cv::Mat part;
      cv::sepFilter2D(s64, part, CV_64F, cv::Mat(t.vh[i].second), cv::Mat(t.vh[i].first),
                      cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
      reference += t.weight[i] * part;
    }
    double range;
    const double err = error_of(responses, f, reference, &range);
    EXPECT_LT(err, 5e-5 * range) << name << " error " << err / range << " of the range";
  }
}

TEST(RecursiveBank, AgreesWithTheExactBank) {
  // The difference is the exact kernels' truncation at 4 sigma, largest for the second
  // derivative (docs/FEATURES.md); features without a recursive pass are the same sums.
  const FilterBank exact, recursive(recursive_options());
  const cv::Mat s = random_image(300, 290, 12);
  const cv::Mat a = exact.compute(s), b = recursive.compute(s);
  for (int f = 0; f < exact.size(); ++f) {
    const std::string& name = exact.names()[static_cast<std::size_t>(f)];
    cv::Mat reference;
    cv::extractChannel(a, reference, f);
    reference.convertTo(reference, CV_64F);
    double range;
    const double err = error_of(b, f, reference, &range);
    const cv::Mat k = exact.kernel(f);
    const bool large = k.rows >= 2 * 16 + 1 || k.cols >= 2 * 16 + 1;  // a sigma >= 4 pass
    const bool second = name.find("log") != std::string::npos;
    const double bound = !large ? 1e-5 : second ? 2.5e-3 : 3e-4;
    EXPECT_LT(err, bound * range) << name << " error " << err / range << " of the range";
  }
}

TEST(RecursiveBank, StrideRegionAndThreadsChangeNothing) {
  const cv::Mat s = random_image(90, 100, 13);
  const cv::Mat full = FilterBank(recursive_options()).compute(s);
  FilterBankOptions o = recursive_options();
  o.stride = 3;
  o.roi = cv::Rect(5, 7, 40, 50);
  const cv::Mat part = FilterBank(o).compute(s);
  ASSERT_EQ(part.rows, 17);
  ASSERT_EQ(part.cols, 14);
  for (int oy = 0; oy < part.rows; ++oy)
    for (int ox = 0; ox < part.cols; ++ox)
      for (int f = 0; f < 151; ++f)
        ASSERT_EQ(part.ptr<float>(oy)[ox * 151 + f],
                  full.ptr<float>(7 + 3 * oy)[(5 + 3 * ox) * 151 + f]);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const cv::Mat one = FilterBank(recursive_options()).compute(s);
  omp_set_num_threads(threads);
  EXPECT_EQ(cv::norm(one, full, cv::NORM_INF), 0.0);
}

TEST(RecursiveBank, FlipsSwapTheHalfPlanes) {
  // The recursion runs forwards for one half and backwards for the other, so the two agree to
  // the accuracy of the recursion, not bit for bit.
  const FilterBank bank(recursive_options());
  const cv::Mat s = random_image(120, 100, 2);
  cv::Mat up;
  cv::flip(s, up, 0);
  const cv::Mat r = bank.compute(s), ru = bank.compute(up);
  for (int i = 4; i < 8; ++i) {
    const auto& names = bank.names();
    const auto index = [&](const std::string& n) {
      return static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
    };
    cv::Mat bottom, top;
    cv::extractChannel(r, bottom, index("half_bottom_s" + std::to_string(i)));
    cv::extractChannel(ru, top, index("half_top_s" + std::to_string(i)));
    cv::flip(bottom, bottom, 0);
    double lo, hi;
    cv::minMaxLoc(top, &lo, &hi);
    EXPECT_LT(cv::norm(bottom, top, cv::NORM_INF), 2e-5 * (hi - lo)) << i;
  }
}

TEST(RecursiveBank, RejectsAThresholdBelowOne) {
  FilterBankOptions o = recursive_options();
  o.recursive_min_sigma = 0.5;
  EXPECT_THROW(FilterBank{o}, std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta::vision
