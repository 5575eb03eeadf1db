// Image pools (image_pool.hpp): against the full bank followed by FeatureScaler::apply and
// column selection, done here by hand; the candidate <-> pixel mapping both ways; bad models.
#include "smoothbeta/vision/image_pool.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <stdexcept>

#include "smoothbeta/limits.hpp"
#include "scoped_limits.hpp"

namespace smoothbeta::vision {
namespace {

cv::Mat random_image(int rows, int cols, unsigned seed) {
  cv::Mat bgr(rows, cols, CV_8UC3);
  cv::RNG(seed).fill(bgr, cv::RNG::UNIFORM, 0, 256);
  return bgr;
}

// A model over `names` with the given precisions (a handful of random trials: the pool does
// not read them).
SmoothedBeta model_of(const std::vector<std::string>& names, const VectorXd& precision) {
  const Index d = static_cast<Index>(names.size());
  RowMatrix x = RowMatrix::Zero(3, d);
  x(1, 0) = 1.0;
  x(2, 0) = -1.0;
  SmoothedBeta model(x, VectorXd::Constant(3, 1.0), VectorXd::Constant(3, 2.0), precision);
  model.set_feature_names(names);
  return model;
}

struct Case {
  int stride;
  cv::Rect roi;
  LargeScaleMethod method;
};

TEST(ImagePool, EqualsTheFullBankScaledAndSelected) {
  const cv::Mat image = random_image(47, 59, 1);
  const std::vector<std::string> all = FilterBank().names();
  std::mt19937 rng(3);
  const Case cases[] = {{1, {}, LargeScaleMethod::kExact},
                        {2, cv::Rect(3, 5, 40, 33), LargeScaleMethod::kExact},
                        {3, {}, LargeScaleMethod::kRecursive}};
  for (const Case& c : cases) {
    FilterBankOptions bo;
    bo.stride = c.stride;
    bo.roi = c.roi;
    bo.large_scale = c.method;
    // The independent route: every feature, standardised, then the model's columns.
    cv::Mat full = FilterBank(bo).compute(image);
    const FeatureScaler scaler = FeatureScaler::fit(full, all);
    scaler.apply(full);

    std::vector<std::string> names = all;
    std::shuffle(names.begin(), names.end(), rng);
    names.resize(20);
    VectorXd w = VectorXd::Zero(20);
    for (int k = 0; k < 20; k += 3) w(k) = 0.5 + k;  // 7 active, the others off
    const SmoothedBeta model = model_of(names, w);
    ImagePoolOptions options;
    options.bank = bo;
    const ImagePool by_scaler(model, scaler, options);
    const ImagePool by_standardization(names, w, scaler.standardization(names), options);
    ASSERT_EQ(by_scaler.active().size(), 7u);
    const PixelPool pool = by_scaler.compute(image);
    const PixelPool same = by_standardization.compute(image);
    ASSERT_EQ(pool.grid_rows, full.rows);
    ASSERT_EQ(pool.grid_cols, full.cols);
    ASSERT_EQ(pool.size(), static_cast<Index>(full.total()));
    ASSERT_EQ(pool.features.cols(), 20);
    EXPECT_TRUE(pool.features == same.features);
    for (Index i = 0; i < pool.size(); ++i) {
      const int gy = static_cast<int>(i / full.cols), gx = static_cast<int>(i % full.cols);
      for (Index k = 0; k < 20; ++k) {
        const auto f = std::find(all.begin(), all.end(), names[static_cast<std::size_t>(k)]);
        const double want =
            w(k) > 0 ? static_cast<double>(full.ptr<float>(gy)[gx * 151 + (f - all.begin())]) : 0.0;
        ASSERT_EQ(pool.features(i, k), want) << names[static_cast<std::size_t>(k)] << " row " << i;
      }
    }
  }
}

TEST(ImagePool, WithoutStandardisationTakesRawResponses) {
  const cv::Mat image = random_image(30, 41, 2);
  const std::vector<std::string> names{"log_s3", "sobel_a72", "gauss_s0"};
  VectorXd w(3);
  w << 1.0, 0.0, 2.0;
  const PixelPool pool = ImagePool(names, w, Standardization{}).compute(image);
  FilterBankOptions o;
  o.features = {"log_s3", "gauss_s0"};
  const cv::Mat raw = FilterBank(o).compute(image);
  for (Index i = 0; i < pool.size(); ++i) {
    const int y = static_cast<int>(i / 41), x = static_cast<int>(i % 41);
    ASSERT_EQ(pool.features(i, 0), raw.ptr<float>(y)[x * 2]);
    ASSERT_EQ(pool.features(i, 1), 0.0);
    ASSERT_EQ(pool.features(i, 2), raw.ptr<float>(y)[x * 2 + 1]);
  }
}

TEST(ImagePool, CandidatesAndPixelsMapBothWays) {
  ImagePoolOptions options;
  options.bank.stride = 3;
  options.bank.roi = cv::Rect(4, 7, 20, 11);
  VectorXd w(1);
  w << 1.0;
  const PixelPool pool = ImagePool({"gauss_s1"}, w, {}, options).compute(random_image(25, 30, 3));
  ASSERT_EQ(pool.grid_rows, 4);  // rows 7, 10, 13, 16
  ASSERT_EQ(pool.grid_cols, 7);  // columns 4, 7, ..., 22
  EXPECT_EQ(pool.pixel(0), (Pixel{7, 4}));
  EXPECT_EQ(pool.pixel(8), (Pixel{10, 7}));
  EXPECT_EQ(pool.pixel(27), (Pixel{16, 22}));
  for (Index i = 0; i < pool.size(); ++i) EXPECT_EQ(pool.candidate(pool.pixel(i)), i);
  int on_grid = 0;
  for (int r = 0; r < 25; ++r)
    for (int c = 0; c < 30; ++c) {
      const Index i = pool.candidate(Pixel{r, c});
      if (i < 0) continue;
      ++on_grid;
      EXPECT_EQ(pool.pixel(i), (Pixel{r, c}));
    }
  EXPECT_EQ(on_grid, 28);
  EXPECT_EQ(pool.candidate(Pixel{8, 4}), -1);   // between sampled rows
  EXPECT_EQ(pool.candidate(Pixel{19, 4}), -1);  // below the region
  EXPECT_EQ(pool.candidate(Pixel{7, 1}), -1);   // left of it
  EXPECT_THROW(pool.pixel(28), std::invalid_argument);
  EXPECT_THROW(pool.pixel(-1), std::invalid_argument);
}

TEST(ImagePool, NoActiveFeatureGivesZeros) {
  const PixelPool pool =
      ImagePool({"gauss_s0", "log_s1"}, VectorXd::Zero(2), {}).compute(random_image(9, 8, 4));
  EXPECT_EQ(pool.size(), 72);
  EXPECT_TRUE(pool.features.isZero(0.0));
}

TEST(ImagePool, RefusesAPoolPastTheMemoryLimit) {
  // 9 x 8 candidates x 2 features x 8 bytes = 1152 bytes; no feature active, so only the pool's
  // own matrix counts.
  const ImagePool pool({"gauss_s0", "log_s1"}, VectorXd::Zero(2), {});
  InputLimits limits;
  limits.max_image_bytes = 1152;
  {
    const smoothbeta::testing::ScopedInputLimits at_limit(limits);
    EXPECT_NO_THROW(pool.compute(random_image(9, 8, 4)));
  }
  limits.max_image_bytes = 1151;
  const smoothbeta::testing::ScopedInputLimits below(limits);
  EXPECT_THROW(pool.compute(random_image(9, 8, 4)), LimitError);
}

TEST(ImagePool, RejectsBadModelsAndImages) {
  VectorXd w(3);
  w << 1.0, 0.0, 1.0;
  try {
    ImagePool({"u", "gauss_s0", "v"}, w, {});
    FAIL() << "accepted features that are not the bank's";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'u', 'v'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ImagePool({"gauss_s0"}, w, {}), std::invalid_argument);  // 3 precisions, 1 name
  Standardization s;
  s.mean = VectorXd::Zero(2);
  s.sd = VectorXd::Ones(2);
  EXPECT_THROW(ImagePool({"gauss_s0", "log_s0", "log_s1"}, w, s), std::invalid_argument);
  const FeatureScaler scaler({"gauss_s0"}, {0.0}, {1.0});
  EXPECT_THROW(ImagePool(model_of({"gauss_s0", "log_s0", "log_s1"}, w), scaler),
               std::invalid_argument);  // the scaler lacks two of the model's features
  ImagePoolOptions o;
  o.bank.features = {"gauss_s0"};
  EXPECT_THROW(ImagePool({"gauss_s0"}, VectorXd::Ones(1), {}, o), std::invalid_argument);
  o = {};
  o.bank.roi = cv::Rect(0, 0, 50, 50);
  const ImagePool pool({"gauss_s0"}, VectorXd::Ones(1), {}, o);
  EXPECT_THROW(pool.compute(random_image(20, 20, 5)), std::invalid_argument);
  EXPECT_THROW(pool.compute(cv::Mat()), std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta::vision
