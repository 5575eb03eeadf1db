// Feature sets beyond the paper's saturation channel: a feature of another channel is the
// paper's filter on that channel's plane, exactly; depth is asked for by name; the statistics
// of several images combine as those of all their pixels.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

#include "smoothbeta/vision/depth.hpp"
#include "smoothbeta/vision/feature_scaler.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::vision {
namespace {

cv::Mat random_bgr(int rows, int cols, unsigned seed) {
  cv::Mat image(rows, cols, CV_8UC3);
  std::mt19937 rng(seed);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      for (int c = 0; c < 3; ++c)
        image.at<cv::Vec3b>(y, x)[c] = static_cast<unsigned char>(rng() % 256);
  cv::GaussianBlur(image, image, cv::Size(5, 5), 1.5);  // some structure at every scale
  return image;
}

// A table seen from above: depth 1 m falling toward the bottom rows, a box 4 cm high.
cv::Mat table_depth(int rows, int cols) {
  cv::Mat depth(rows, cols, CV_32F);
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      const bool box = y > rows / 3 && y < rows / 2 && x > cols / 3 && x < cols / 2;
      depth.at<float>(y, x) = static_cast<float>(1.2 - 0.3 * y / rows - (box ? 0.04 : 0.0));
    }
  return depth;
}

TEST(FilterBankChannels, AFeatureOfAChannelIsThePaperFilterOnItsPlane) {
  const cv::Mat image = random_bgr(60, 80, 3);
  const cv::Mat depth = table_depth(60, 80);
  FilterBankOptions o;
  o.features = {"log_s3", "value:log_s3", "height:gauss_s2", "object:agauss_s4_k1", "gauss_s0"};
  const FilterBank bank(o);
  ASSERT_EQ(bank.names(), o.features);
  EXPECT_TRUE(bank.needs_depth());
  const cv::Mat got = bank.compute_with_depth(image, depth);
  ASSERT_EQ(got.channels(), 5);

  FilterBankOptions one;
  one.features = {"log_s3", "gauss_s2", "agauss_s4_k1", "gauss_s0"};
  const FilterBank paper(one);
  cv::Mat object;
  segment_object(image, depth).convertTo(object, CV_32F);
  const cv::Mat on_saturation = paper.compute(FilterBank::saturation(image));
  const cv::Mat on_value = paper.compute(FilterBank::value(image));
  const cv::Mat on_height = paper.compute(table_height(depth));
  const cv::Mat on_object = paper.compute(object);
  // (output channel, plane's responses, channel there)
  const struct {
    int out;
    const cv::Mat* from;
    int channel;
  } expected[] = {{0, &on_saturation, 0},
                  {1, &on_value, 0},
                  {2, &on_height, 1},
                  {3, &on_object, 2},
                  {4, &on_saturation, 3}};
  for (const auto& e : expected)
    for (int y = 0; y < got.rows; ++y)
      for (int x = 0; x < got.cols; ++x)
        ASSERT_EQ(got.ptr<float>(y)[x * 5 + e.out],
                  e.from->ptr<float>(y)[x * e.from->channels() + e.channel])
            << bank.names()[static_cast<std::size_t>(e.out)] << " at (" << y << ", " << x << ")";
}

TEST(FilterBankChannels, TheRgbdSetIsThePaperBankOnThreeChannels) {
  FilterBankOptions o;
  o.feature_set = "rgbd";
  const FilterBank bank(o);
  const FilterBank paper;
  ASSERT_EQ(bank.size(), 3 * paper.size());
  for (int f = 0; f < paper.size(); ++f) {
    EXPECT_EQ(bank.names()[static_cast<std::size_t>(f)],
              paper.names()[static_cast<std::size_t>(f)]);
    EXPECT_EQ(bank.names()[static_cast<std::size_t>(paper.size() + f)],
              "value:" + paper.names()[static_cast<std::size_t>(f)]);
    EXPECT_EQ(bank.names()[static_cast<std::size_t>(2 * paper.size() + f)],
              "height:" + paper.names()[static_cast<std::size_t>(f)]);
  }
  EXPECT_EQ(bank.all_names(), bank.names());
  EXPECT_FALSE(paper.needs_depth());
  EXPECT_EQ(every_feature_name({}).size(), 4u * paper.names().size());
}

TEST(FilterBankChannels, DepthIsAskedForByTheFeatureThatNeedsIt) {
  FilterBankOptions o;
  o.features = {"gauss_s0", "height:log_s2"};
  const FilterBank bank(o);
  const cv::Mat image = random_bgr(20, 30, 1);
  try {
    bank.compute(image);
    FAIL() << "no error without depth";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'height:log_s2' needs a depth image"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(bank.compute_with_depth(image, cv::Mat(10, 30, CV_32F, cv::Scalar(1.0))),
               std::invalid_argument);  // another size
  o.features = {"value:nope"};
  EXPECT_THROW(FilterBank{o}, std::invalid_argument);
  o.features = {"value:gauss_s0", "value:gauss_s0"};
  EXPECT_THROW(FilterBank{o}, std::invalid_argument);
  o.features.clear();
  o.feature_set = "rgb";
  EXPECT_THROW(FilterBank{o}, std::invalid_argument);
  o.feature_set = "paper";
  o.features = every_feature_name({});  // 604: more than one OpenCV matrix holds
  EXPECT_THROW(FilterBank{o}, std::invalid_argument);
}

TEST(FeatureStatistics, ThoseOfTwoImagesAddUpToThoseOfBoth) {
  const cv::Mat a = FilterBank().compute(random_bgr(12, 16, 5));
  const cv::Mat b = FilterBank().compute(random_bgr(9, 16, 6));
  FeatureStatistics sa, sb, both;
  sa.add(a);
  sb.add(b);
  sa.add(sb);
  cv::Mat stacked;
  cv::vconcat(a, b, stacked);
  both.add(stacked);
  const std::vector<std::string> names = FilterBank().names();
  const Standardization x = sa.scaler(names).standardization(names);
  const Standardization y = both.scaler(names).standardization(names);
  for (Index k = 0; k < x.mean.size(); ++k) {
    EXPECT_NEAR(x.mean(k), y.mean(k), 1e-12 * (1.0 + std::abs(y.mean(k))));
    EXPECT_NEAR(x.sd(k), y.sd(k), 1e-9 * (1.0 + y.sd(k)));
  }
}

}  // namespace
}  // namespace smoothbeta::vision
