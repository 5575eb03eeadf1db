// Standardisation statistics learned on one image, stored, reused on another.
#include "smoothbeta/vision/feature_scaler.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "smoothbeta/error.hpp"
#include "test_util.hpp"

namespace smoothbeta::vision {
namespace {

cv::Mat random_features(int rows, int cols, int channels, unsigned seed) {
  cv::Mat f(rows, cols, CV_32FC(channels));
  float* p = f.ptr<float>();
  cv::RNG rng(seed);
  for (std::size_t i = 0; i < f.total() * static_cast<std::size_t>(channels); ++i)
    p[i] = static_cast<float>(rng.uniform(-3.0, 7.0) * (1 + i % channels));
  return f;
}

TEST(FeatureScaler, StandardisesWithStatisticsItLearned) {
  const cv::Mat train = random_features(20, 30, 5, 1);
  const FeatureScaler scaler = FeatureScaler::fit(train, {"a", "b", "c", "d", "e"});
  // Independent statistics, channel by channel.
  for (int c = 0; c < 5; ++c) {
    double s = 0, q = 0;
    for (std::size_t i = 0; i < train.total(); ++i) s += train.ptr<float>()[i * 5 + c];
    const double mean = s / static_cast<double>(train.total());
    for (std::size_t i = 0; i < train.total(); ++i)
      q += std::pow(train.ptr<float>()[i * 5 + c] - mean, 2);
    EXPECT_NEAR(scaler.mean()[static_cast<std::size_t>(c)], mean, 1e-9 * std::abs(mean) + 1e-12);
    EXPECT_NEAR(scaler.sd()[static_cast<std::size_t>(c)], std::sqrt(q / train.total()), 1e-7);
  }
  cv::Mat copy = train.clone();
  scaler.apply(copy);
  const FeatureScaler after = FeatureScaler::fit(copy, scaler.names());
  for (int c = 0; c < 5; ++c) {
    EXPECT_NEAR(after.mean()[static_cast<std::size_t>(c)], 0.0, 1e-5);
    EXPECT_NEAR(after.sd()[static_cast<std::size_t>(c)], 1.0, 1e-5);
  }
}

TEST(FeatureScaler, SavedStatisticsScaleAnotherImageTheSameWay) {
  const FeatureScaler scaler = FeatureScaler::fit(random_features(10, 10, 3, 2), {"x", "y", "z"});
  const std::string path = testing::temp_dir("scaler") + "/scaling.csv";
  scaler.save(path);
  const FeatureScaler loaded = FeatureScaler::load(path);
  EXPECT_EQ(loaded.names(), scaler.names());
  EXPECT_EQ(loaded.mean(), scaler.mean());
  EXPECT_EQ(loaded.sd(), scaler.sd());
  cv::Mat a = random_features(7, 9, 3, 3), b = a.clone();
  scaler.apply(a);
  loaded.apply(b);
  EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0);
}

TEST(FeatureScaler, RejectsBadInput) {
  const FeatureScaler scaler = FeatureScaler::fit(random_features(4, 4, 3, 4), {"x", "y", "z"});
  cv::Mat wrong = random_features(4, 4, 2, 5);
  EXPECT_THROW(scaler.apply(wrong), std::invalid_argument);
  EXPECT_THROW(FeatureScaler::fit(random_features(4, 4, 3, 6), {"x"}), std::invalid_argument);
  const std::string path = testing::temp_dir("scaler-bad") + "/bad.csv";
  std::ofstream(path) << "x,y\n1,2\n";
  EXPECT_THROW(FeatureScaler::load(path), FileError);
  std::ofstream(path) << "x,y\n1,2\n1,-1\n";
  EXPECT_THROW(FeatureScaler::load(path), FileError);
}

}  // namespace
}  // namespace smoothbeta::vision
