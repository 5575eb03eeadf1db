// The descriptor bank (Sec. 5.2, Fig. 4): impulse responses against kernels written out here
// from their formulas, responses against direct 2-D filtering, symmetries and orientations.
#include "smoothbeta/vision/filter_bank.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>

#include "smoothbeta/limits.hpp"
#include "scoped_limits.hpp"

namespace smoothbeta::vision {
namespace {

constexpr double kPi = boost::math::double_constants::pi;

cv::Mat random_saturation(int rows, int cols, unsigned seed) {
  cv::Mat s(rows, cols, CV_32F);
  cv::RNG rng(seed);
  rng.fill(s, cv::RNG::UNIFORM, 0.0, 1.0);
  return s;
}

cv::Mat channel(const cv::Mat& features, int c) {
  cv::Mat out;
  cv::extractChannel(features, out, c);
  return out;
}

int index_of(const FilterBank& bank, const std::string& name) {
  const auto& names = bank.names();
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) throw std::runtime_error("no feature " + name);
  return static_cast<int>(it - names.begin());
}

// 1-D kernels straight from the formulas of docs/FEATURES.md, as functions of the offset.
std::vector<double> gauss1d(double sigma, int r) {
  std::vector<double> g;
  double sum = 0;
  for (int i = -r; i <= r; ++i) sum += std::exp(-i * i / (2 * sigma * sigma));
  for (int i = -r; i <= r; ++i) g.push_back(std::exp(-i * i / (2 * sigma * sigma)) / sum);
  return g;
}

std::vector<double> second1d(double sigma, int r) {
  const std::vector<double> g = gauss1d(sigma, r);
  std::vector<double> d;
  double sum = 0;
  for (int i = -r; i <= r; ++i) {
    d.push_back((i * i / (sigma * sigma) - 1) / (sigma * sigma) *
                g[static_cast<std::size_t>(i + r)]);
    sum += d.back();
  }
  for (std::size_t i = 0; i < d.size(); ++i) d[i] -= sum * g[i];
  return d;
}

int radius(double sigma) { return static_cast<int>(std::ceil(4.0 * sigma)); }

// The expected kernel of some features, built independently of the bank (centre at (R, R)).
cv::Mat expected_kernel(const std::string& name, int R) {
  cv::Mat k = cv::Mat::zeros(2 * R + 1, 2 * R + 1, CV_64F);
  auto outer = [&](const std::vector<double>& v, const std::vector<double>& h, double w) {
    const int rv = static_cast<int>(v.size() / 2), rh = static_cast<int>(h.size() / 2);
    for (int a = -rv; a <= rv; ++a)
      for (int b = -rh; b <= rh; ++b)
        k.at<double>(R + a, R + b) +=
            w * v[static_cast<std::size_t>(a + rv)] * h[static_cast<std::size_t>(b + rh)];
  };
  const double s2 = 2.0, s5 = 4 * std::sqrt(2.0), s1 = std::sqrt(2.0), s4 = 4.0;
  if (name == "gauss_s2") outer(gauss1d(s2, radius(s2)), gauss1d(s2, radius(s2)), 1);
  if (name == "half_top_s2") {
    std::vector<double> v = gauss1d(s2, radius(s2));
    double sum = 0;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (static_cast<int>(i) > radius(s2)) v[i] = 0;  // rows below the centre
      sum += v[i];
    }
    for (double& x : v) x /= sum;
    outer(v, gauss1d(s2, radius(s2)), 1);
  }
  if (name == "log_s1") {
    outer(gauss1d(s1, radius(s1)), second1d(s1, radius(s1)), s1 * s1);
    outer(second1d(s1, radius(s1)), gauss1d(s1, radius(s1)), s1 * s1);
  }
  if (name == "agauss_s5_k0") {  // skew 1/8: vertical sigma = sigma / sqrt(8)
    const double sy = s5 / std::sqrt(8.0);
    outer(gauss1d(sy, radius(sy)), gauss1d(s5, radius(s5)), 1);
  }
  if (name == "alog_s4_k5") {  // skew 8
    const double sy = s4 * std::sqrt(8.0);
    outer(gauss1d(sy, radius(sy)), second1d(s4, radius(s4)), s4 * s4);
    outer(second1d(sy, radius(sy)), gauss1d(s4, radius(s4)), s4 * s4);
  }
  if (name == "sobel_a36") {
    const double c = std::cos(36 * kPi / 180), s = std::sin(36 * kPi / 180);
    outer({1, 2, 1}, {-1, 0, 1}, c);
    outer({-1, 0, 1}, {1, 2, 1}, s);
  }
  if (name == "laplacian_h2") {
    outer({1}, {0.25, 0, -0.5, 0, 0.25}, 1);
    outer({0.25, 0, -0.5, 0, 0.25}, {1}, 1);
  }
  return k;
}

TEST(FilterBank, HasTheBankOfFigure4) {
  const FilterBank bank;
  ASSERT_EQ(bank.size(), 151);
  const std::set<std::string> unique(bank.names().begin(), bank.names().end());
  EXPECT_EQ(unique.size(), 151u);
  std::map<std::string, int> families;
  for (const std::string& n : bank.names()) ++families[n.substr(0, n.find('_'))];
  EXPECT_EQ(families["gauss"], 8);
  EXPECT_EQ(families["half"], 32);
  EXPECT_EQ(families["log"], 8);
  EXPECT_EQ(families["agauss"], 48);
  EXPECT_EQ(families["alog"], 48);
  EXPECT_EQ(families["sobel"], 5);
  EXPECT_EQ(families["laplacian"], 2);
}

TEST(FilterBank, ImpulseResponsesAreTheDocumentedKernels) {
  // An impulse far from the borders (no kernel reaches a border from the pixels checked, so
  // reflection cannot fold the impulse back): the response around it is the kernel, mirrored.
  const FilterBank bank;
  const int size = 521, c = 260;
  cv::Mat impulse = cv::Mat::zeros(size, size, CV_32F);
  impulse.at<float>(c, c) = 1.0f;
  const cv::Mat responses = bank.compute(impulse);
  for (int f = 0; f < bank.size(); ++f) {
    const cv::Mat k = bank.kernel(f);
    const int r = k.rows / 2;
    ASSERT_LE(2 * r, c) << bank.names()[static_cast<std::size_t>(f)];
    const cv::Mat resp = channel(responses, f);
    double worst = 0, scale = 0;
    for (int v = -r; v <= r; ++v)
      for (int u = -r; u <= r; ++u) {
        scale = std::max(scale, std::abs(k.at<double>(r + v, r + u)));
        worst =
            std::max(worst, std::abs(resp.at<float>(c - v, c - u) - k.at<double>(r + v, r + u)));
      }
    EXPECT_LT(worst, 1e-6 * scale + 1e-9)
        << bank.names()[static_cast<std::size_t>(f)] << " worst " << worst << " scale " << scale;
  }
  // And the kernels themselves against the formulas, for one feature of every family.
  for (const std::string name : {"gauss_s2", "half_top_s2", "log_s1", "agauss_s5_k0", "alog_s4_k5",
                                 "sobel_a36", "laplacian_h2"}) {
    const cv::Mat k = bank.kernel(index_of(bank, name));
    const cv::Mat e = expected_kernel(name, k.rows / 2);
    EXPECT_LT(cv::norm(k, e, cv::NORM_INF), 1e-12) << name;
  }
}

TEST(FilterBank, ResponsesEqualDirectFiltering) {
  const FilterBank bank;
  const cv::Mat s = random_saturation(300, 290, 1);
  const cv::Mat responses = bank.compute(s);
  for (int f = 0; f < bank.size(); ++f) {
    cv::Mat direct, s64;
    s.convertTo(s64, CV_64F);
    cv::filter2D(s64, direct, CV_64F, bank.kernel(f), cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
    cv::Mat fast;
    channel(responses, f).convertTo(fast, CV_64F);
    double lo, hi;
    cv::minMaxLoc(direct, &lo, &hi);
    EXPECT_LT(cv::norm(fast, direct, cv::NORM_INF), 1e-4 * (hi - lo))
        << bank.names()[static_cast<std::size_t>(f)];
  }
}

TEST(FilterBank, FlipsSwapTheHalfPlanes) {
  const FilterBank bank;
  const cv::Mat s = random_saturation(120, 100, 2);
  cv::Mat up, side;
  cv::flip(s, up, 0);
  cv::flip(s, side, 1);
  const cv::Mat r = bank.compute(s), ru = bank.compute(up), rs = bank.compute(side);
  for (int i = 0; i < 8; ++i) {
    const std::string tag = "_s" + std::to_string(i);
    cv::Mat a;
    cv::flip(channel(r, index_of(bank, "half_bottom" + tag)), a, 0);
    EXPECT_LT(cv::norm(a, channel(ru, index_of(bank, "half_top" + tag)), cv::NORM_INF), 1e-5);
    cv::flip(channel(r, index_of(bank, "half_right" + tag)), a, 1);
    EXPECT_LT(cv::norm(a, channel(rs, index_of(bank, "half_left" + tag)), cv::NORM_INF), 1e-5);
  }
}

TEST(FilterBank, SobelRespondsMostAtTheNearestOrientation) {
  const FilterBank bank;
  for (double edge : {10.0, 40.0, 100.0, 150.0, 170.0}) {
    // A step across the line through the centre whose normal points at `edge` degrees.
    const double a = edge * kPi / 180;
    cv::Mat s(64, 64, CV_32F);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x)
        s.at<float>(y, x) = (x - 31.5) * std::cos(a) + (y - 31.5) * std::sin(a) > 0 ? 1.0f : 0.0f;
    const cv::Mat r = bank.compute(s);
    // Energy of each response away from the border: for a straight edge it peaks where the
    // filter's direction is the edge's normal (mod 180 degrees).
    const cv::Rect inside(3, 3, 58, 58);
    double best = -1;
    std::string best_name;
    for (double angle : {0.0, 36.0, 72.0, 108.0, 144.0}) {
      std::ostringstream name;
      name << "sobel_a" << angle;
      const cv::Mat resp = channel(r, index_of(bank, name.str()))(inside);
      const double energy = resp.dot(resp);
      if (energy > best) {
        best = energy;
        best_name = name.str();
      }
    }
    const double nearest = std::round(std::fmod(edge, 180.0) / 36.0) * 36.0;
    std::ostringstream want;
    want << "sobel_a" << std::fmod(nearest, 180.0);
    EXPECT_EQ(best_name, want.str()) << "edge normal at " << edge << " degrees";
  }
}

TEST(FilterBank, SaturationIsOpenCvHsv) {
  cv::Mat bgr(37, 53, CV_8UC3);
  cv::RNG(3).fill(bgr, cv::RNG::UNIFORM, 0, 256);
  cv::Mat hsv, s;
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  cv::extractChannel(hsv, s, 1);
  s.convertTo(s, CV_32F, 1.0 / 255.0);
  EXPECT_EQ(cv::norm(FilterBank::saturation(bgr), s, cv::NORM_INF), 0.0);
  EXPECT_EQ(FilterBank().compute(bgr).rows, 37);
}

TEST(FilterBank, StrideAndRegionSampleTheFullResult) {
  const cv::Mat s = random_saturation(90, 70, 4);
  const cv::Mat full = FilterBank().compute(s);
  FilterBankOptions o;
  o.stride = 3;
  o.roi = cv::Rect(5, 7, 40, 50);
  const cv::Mat part = FilterBank(o).compute(s);
  ASSERT_EQ(part.rows, 17);
  ASSERT_EQ(part.cols, 14);
  ASSERT_EQ(part.channels(), 151);
  for (int oy = 0; oy < part.rows; ++oy)
    for (int ox = 0; ox < part.cols; ++ox)
      for (int f = 0; f < 151; ++f)
        ASSERT_EQ(part.ptr<float>(oy)[ox * 151 + f],
                  full.ptr<float>(7 + 3 * oy)[(5 + 3 * ox) * 151 + f]);
}

// The memory limit (limits.hpp) is checked before anything is allocated, with the figure
// memory_for gives, which covers at least the responses themselves.
TEST(FilterBank, RefusesAnImageWhoseFilteringPassesTheMemoryLimit) {
  const cv::Mat s = random_saturation(60, 80, 5);
  for (const LargeScaleMethod method : {LargeScaleMethod::kExact, LargeScaleMethod::kRecursive}) {
    FilterBankOptions o;
    o.large_scale = method;
    const FilterBank bank(o);
    const std::uint64_t needed = bank.memory_for(s.rows, s.cols);
    const cv::Mat responses = bank.compute(s);
    EXPECT_GE(needed, responses.total() * responses.elemSize());
    o.stride = 4;
    EXPECT_LT(FilterBank(o).memory_for(s.rows, s.cols), needed);  // a stride needs less
    InputLimits limits;
    limits.max_image_bytes = needed;
    {
      const smoothbeta::testing::ScopedInputLimits at_limit(limits);
      EXPECT_NO_THROW(bank.compute(s));
    }
    limits.max_image_bytes = needed - 1;
    const smoothbeta::testing::ScopedInputLimits below(limits);
    try {
      bank.compute(s);
      ADD_FAILURE() << "filtered past the memory limit";
    } catch (const LimitError& e) {
      EXPECT_NE(std::string(e.what()).find("80 x 60 image"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("--max-image-memory"), std::string::npos) << e.what();
    }
  }
}

// A subset of the features (FilterBankOptions::features) runs only their passes; each of its
// channels must be the full bank's same channel bit for bit, in the order asked, for both
// large-scale methods, with and without stride and region of interest.
TEST(FilterBank, SubsetEqualsTheFullBanksChannels) {
  const cv::Mat s = random_saturation(61, 83, 6);
  const std::vector<std::string> all = FilterBank().names();
  std::mt19937 rng(7);
  struct Layout {
    int stride;
    cv::Rect roi;
  };
  const Layout layouts[] = {{1, {}}, {2, {}}, {3, cv::Rect(4, 9, 50, 40)}, {1, cv::Rect(0, 3, 83, 17)}};
  int compared = 0;
  for (const LargeScaleMethod method : {LargeScaleMethod::kExact, LargeScaleMethod::kRecursive})
    for (const Layout& layout : layouts) {
      FilterBankOptions o;
      o.large_scale = method;
      o.stride = layout.stride;
      o.roi = layout.roi;
      const FilterBank full_bank(o);
      const cv::Mat full = full_bank.compute(s);
      for (int trial = 0; trial < 4; ++trial) {
        // Random size (1 to 30, or all 151 shuffled) and a random order.
        std::vector<std::string> names = all;
        std::shuffle(names.begin(), names.end(), rng);
        if (trial < 3) names.resize(1 + rng() % 30);
        o.features = names;
        const FilterBank bank(o);
        ASSERT_EQ(bank.names(), names);
        ASSERT_EQ(bank.all_names(), all);
        const cv::Mat part = bank.compute(s);
        ASSERT_EQ(part.rows, full.rows);
        ASSERT_EQ(part.cols, full.cols);
        ASSERT_EQ(part.channels(), static_cast<int>(names.size()));
        const int nf = part.channels();
        for (int c = 0; c < nf; ++c) {
          const int f = index_of(full_bank, names[static_cast<std::size_t>(c)]);
          for (int y = 0; y < part.rows; ++y)
            for (int x = 0; x < part.cols; ++x)
              ASSERT_EQ(part.ptr<float>(y)[x * nf + c], full.ptr<float>(y)[x * 151 + f])
                  << names[static_cast<std::size_t>(c)] << " at (" << y << ", " << x
                  << "), stride " << layout.stride << ", method " << static_cast<int>(method);
          ++compared;
        }
        // The kernels follow the channels too.
        EXPECT_EQ(cv::norm(bank.kernel(0), full_bank.kernel(index_of(full_bank, names[0])),
                           cv::NORM_INF),
                  0.0);
      }
    }
  EXPECT_GT(compared, 8 * 151);
}

TEST(FilterBank, SubsetRejectsUnknownAndRepeatedNames) {
  FilterBankOptions o;
  o.features = {"gauss_s0", "no_such", "log_s2", "also_not"};
  try {
    FilterBank bank(o);
    FAIL() << "accepted unknown names";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'no_such', 'also_not'"), std::string::npos) << what;
    EXPECT_EQ(what.find("gauss_s0"), std::string::npos) << what;
  }
  o.features = {"gauss_s0", "log_s2", "gauss_s0"};
  try {
    FilterBank bank(o);
    FAIL() << "accepted a repeated name";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("more than once: 'gauss_s0'"), std::string::npos)
        << e.what();
  }
}

TEST(FilterBank, RejectsBadInput) {
  FilterBankOptions o;
  o.stride = 0;
  EXPECT_THROW(FilterBank{o}, std::invalid_argument);
  o = {};
  o.scales = {1.0, -2.0};
  EXPECT_THROW(FilterBank{o}, std::invalid_argument);
  o = {};
  o.roi = cv::Rect(10, 10, 100, 100);
  EXPECT_THROW(FilterBank(o).compute(random_saturation(50, 50, 5)), std::invalid_argument);
  EXPECT_THROW(FilterBank().compute(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(FilterBank().compute(cv::Mat(5, 5, CV_16UC1)), std::invalid_argument);
  EXPECT_THROW(FilterBank().kernel(151), std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta::vision
