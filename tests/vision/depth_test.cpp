// Depth images and the object's mask (depth.hpp), against files written by OpenCV and the npy
// writer, synthetic scenes whose surfaces and objects the test computes itself, and the
// human-drawn grasp rectangles of a Cornell image.
#include "smoothbeta/vision/depth.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "smoothbeta/error.hpp"
#include "smoothbeta/npy.hpp"
#include "test_util.hpp"

namespace smoothbeta::vision {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// The FileError `read` throws; fails the test if it throws none or another kind.
template <typename F>
std::string file_error_message(F read) {
  try {
    read();
  } catch (const FileError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no FileError";
  return {};
}

TEST(ReadDepth, ReadsAFloatTiffBitForBitAndMarksMissingValues) {
  const std::string path = testing::temp_dir("depth") + "/d.tiff";
  cv::Mat written(5, 7, CV_32F);
  std::mt19937 gen(11);
  for (int i = 0; i < 35; ++i) written.at<float>(i / 7, i % 7) = 0.5f + gen() / 4294967296.0f;
  written.at<float>(1, 2) = 0.0f;
  written.at<float>(2, 3) = -1.0f;
  written.at<float>(3, 4) = kNaN;
  written.at<float>(4, 5) = std::numeric_limits<float>::infinity();
  ASSERT_TRUE(cv::imwrite(path, written));

  const cv::Mat depth = read_depth(path);
  ASSERT_EQ(depth.type(), CV_32FC1);
  ASSERT_EQ(depth.size(), written.size());
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 7; ++c) {
      const float w = written.at<float>(r, c), d = depth.at<float>(r, c);
      if (w > 0.0f && std::isfinite(w))
        EXPECT_EQ(std::memcmp(&w, &d, sizeof w), 0) << r << ", " << c << ": " << w << " " << d;
      else
        EXPECT_TRUE(std::isnan(d)) << r << ", " << c << ": " << w << " read as " << d;
    }
}

TEST(ReadDepth, ReadsATwoDimensionalNpyOfDoublesAsFloats) {
  const std::string dir = testing::temp_dir("depth");
  const std::vector<double> values = {1.25, 0.1, 2.0 / 3.0, 0.0, 1e-3, 7.5};
  write_npy(dir + "/d.npy", values.data(), {2, 3});
  const cv::Mat depth = read_depth(dir + "/d.npy");
  ASSERT_EQ(depth.type(), CV_32FC1);
  ASSERT_EQ(depth.rows, 2);
  ASSERT_EQ(depth.cols, 3);
  for (int i = 0; i < 6; ++i) {
    const float d = depth.at<float>(i / 3, i % 3);
    if (values[i] > 0.0)
      EXPECT_EQ(d, static_cast<float>(values[i])) << i;
    else
      EXPECT_TRUE(std::isnan(d)) << i;
  }

  write_npy(dir + "/line.npy", values.data(), {6});
  EXPECT_NE(file_error_message([&] { read_depth(dir + "/line.npy"); }).find("line.npy"),
            std::string::npos);
  write_npy(dir + "/none.npy", values.data(), {0, 3});
  EXPECT_NE(file_error_message([&] { read_depth(dir + "/none.npy"); }).find("no pixels"),
            std::string::npos);
}

TEST(ReadDepth, RefusesColourIntegerAndMissingFilesNamingThem) {
  const std::string dir = testing::temp_dir("depth");
  ASSERT_TRUE(cv::imwrite(dir + "/colour.png", cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
  ASSERT_TRUE(cv::imwrite(dir + "/grey.png", cv::Mat(4, 4, CV_8UC1, cv::Scalar(9))));
  for (const std::string name : {"colour.png", "grey.png", "missing.tiff", "missing.npy"}) {
    const std::string path = dir + "/" + name;
    const std::string message = file_error_message([&] { read_depth(path); });
    EXPECT_NE(message.find(path), std::string::npos) << message;
  }
  EXPECT_NE(file_error_message([&] { read_depth(dir + "/colour.png"); }).find("has 3"),
            std::string::npos);
  EXPECT_NE(file_error_message([&] { read_depth(dir + "/grey.png"); }).find("8U"),
            std::string::npos);
}

double u_of(int c, int cols) { return static_cast<double>(c) / cols - 0.5; }
double v_of(int r, int rows) { return static_cast<double>(r) / rows - 0.5; }

// A tilted, curved table about 1.2 from the camera (v grows down the image, toward the camera).
double curved_table(int r, int c, int rows, int cols) {
  const double u = u_of(c, cols), v = v_of(r, rows);
  return 1.2 + 0.05 * u - 0.1 * v + 0.03 * u * u - 0.02 * u * v + 0.04 * v * v;
}

TEST(TableHeight, FindsABoxOnACurvedTableUnderAWall) {
  const int rows = 240, cols = 320;
  const cv::Rect box(130, 100, 60, 50), wall(0, 0, cols, 50);
  cv::Mat depth(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      depth.at<float>(r, c) = static_cast<float>(curved_table(r, c, rows, cols));
  depth(box) -= 0.05;
  depth(wall).setTo(0.6);

  const cv::Mat height = table_height(depth);
  ASSERT_EQ(height.type(), CV_32FC1);
  ASSERT_EQ(height.size(), depth.size());
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const cv::Point p(c, r);
      const double expected = wall.contains(p)  ? curved_table(r, c, rows, cols) - 0.6
                              : box.contains(p) ? 0.05
                                                : 0.0;
      ASSERT_NEAR(height.at<float>(r, c), expected, 1e-4) << "row " << r << ", col " << c;
    }
}

TEST(TableHeight, FitsATiltedPlaneThroughNoise) {
  const int rows = 240, cols = 320;
  std::mt19937 gen(7);  // its raw output is fixed by the standard
  cv::Mat depth(rows, cols, CV_32F), plane(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      plane.at<float>(r, c) = static_cast<float>(0.9 + 0.2 * u_of(c, cols) - 0.15 * v_of(r, rows));
      const double noise = (gen() / 4294967296.0 - 0.5) * 0.004;  // uniform, +-2 mm
      depth.at<float>(r, c) = static_cast<float>(plane.at<float>(r, c) + noise);
    }
  for (const int degree : {1, 2}) {
    TableOptions options;
    options.degree = degree;
    const cv::Mat height = table_height(depth, options);
    const cv::Mat error = height - (plane - depth);  // the fit's error, noise removed
    double worst = 0.0;
    cv::minMaxLoc(cv::abs(error), nullptr, &worst);
    EXPECT_LT(worst, 5e-4) << "degree " << degree;  // a quarter of the noise's amplitude
  }
}

TEST(TableHeight, IsNotPulledTowardATallBoxFillingMuchOfTheLowerHalf) {
  // A least-squares start over the lower half would settle between the box's top and the table.
  const int rows = 240, cols = 320;
  const cv::Rect box(60, 130, 200, 80);
  cv::Mat depth(rows, cols, CV_32F);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      depth.at<float>(r, c) = static_cast<float>(curved_table(r, c, rows, cols));
  depth(box) -= 0.15;
  const cv::Mat height = table_height(depth);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      ASSERT_NEAR(height.at<float>(r, c), box.contains({c, r}) ? 0.15 : 0.0, 1e-4)
          << "row " << r << ", col " << c;
}

TEST(TableHeight, GivesMissingDepthHeightZeroAndChecksItsInput) {
  cv::Mat depth(64, 64, CV_32F, cv::Scalar(1.0));
  depth.at<float>(40, 10) = kNaN;
  depth.at<float>(50, 20) = 0.0f;
  depth.at<float>(60, 30) = std::numeric_limits<float>::infinity();
  depth(cv::Rect(20, 20, 10, 10)) -= 0.1;
  const cv::Mat height = table_height(depth);
  EXPECT_EQ(height.at<float>(40, 10), 0.0f);
  EXPECT_EQ(height.at<float>(50, 20), 0.0f);
  EXPECT_EQ(height.at<float>(60, 30), 0.0f);
  EXPECT_NEAR(height.at<float>(25, 25), 0.1, 1e-5);
  EXPECT_NEAR(height.at<float>(45, 45), 0.0, 1e-5);

  EXPECT_THROW(table_height(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(table_height(cv::Mat(8, 8, CV_64F, cv::Scalar(1.0))), std::invalid_argument);
  try {
    table_height(cv::Mat(64, 64, CV_32F, cv::Scalar(kNaN)));
    FAIL() << "a depth image with no values was fitted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("0 sample points for 6 coefficients"), std::string::npos)
        << e.what();
  }
  for (const int degree : {0, 5}) {
    TableOptions options;
    options.degree = degree;
    try {
      options.validate();
      FAIL() << "degree " << degree << " passed";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("degree must be 1 to 4, not " + std::to_string(degree)),
                std::string::npos)
          << e.what();
    }
  }
  SegmentOptions segment;
  segment.max_height = segment.min_height;
  EXPECT_THROW(segment.validate(), std::invalid_argument);
}

// A synthetic view: a tilted table 1.0 from the camera, white under light that falls off
// smoothly across it; objects are drawn into it by the tests.
struct Scene {
  static constexpr int kRows = 240, kCols = 320;
  cv::Mat bgr = cv::Mat(kRows, kCols, CV_8UC3);  // not braces: cv::Mat{...} is a list of values
  cv::Mat depth = cv::Mat(kRows, kCols, CV_32F);

  Scene() {
    for (int r = 0; r < kRows; ++r)
      for (int c = 0; c < kCols; ++c) {
        const double u = u_of(c, kCols), v = v_of(r, kRows);
        const double light = 0.85 + 0.1 * u - 0.06 * v - 0.1 * u * u;
        bgr.at<cv::Vec3b>(r, c) =
            cv::Vec3b(cv::saturate_cast<uchar>(255 * light * 0.95),
                      cv::saturate_cast<uchar>(255 * light), cv::saturate_cast<uchar>(255 * light));
        depth.at<float>(r, c) = static_cast<float>(1.0 - 0.08 * v + 0.02 * u);
      }
  }
  void raise(const cv::Rect& box, double height) { depth(box) -= height; }
  void paint(const cv::Rect& box, double grey) {
    bgr(box).setTo(cv::Scalar::all(std::round(255 * grey)));
  }
};

// The mask is `box` up to the corners the 3 x 3 cross's opening cuts: nothing outside it, all
// of it but its outermost ring, and at most a few of the ring's pixels missing.
void expect_mask_is(const cv::Mat& mask, const cv::Rect& box) {
  ASSERT_EQ(mask.type(), CV_8UC1);
  int outside = 0, missing_inner = 0, missing = 0;
  const cv::Rect inner(box.x + 1, box.y + 1, box.width - 2, box.height - 2);
  for (int r = 0; r < mask.rows; ++r)
    for (int c = 0; c < mask.cols; ++c) {
      const bool set = mask.at<uchar>(r, c) == 1;
      EXPECT_TRUE(mask.at<uchar>(r, c) <= 1) << "row " << r << ", col " << c;
      if (set && !box.contains({c, r})) ++outside;
      if (!set && box.contains({c, r})) ++missing;
      if (!set && inner.contains({c, r})) ++missing_inner;
    }
  EXPECT_EQ(outside, 0);
  EXPECT_EQ(missing_inner, 0);
  EXPECT_LE(missing, 8);
}

TEST(SegmentObject, FindsARaisedBoxOfTheTablesColourByItsHeight) {
  Scene scene;
  const cv::Rect box(140, 100, 40, 30);
  scene.raise(box, 0.03);
  expect_mask_is(segment_object(scene.bgr, scene.depth), box);

  SegmentOptions colour_only;  // the box stands below min_height: colour cannot find it
  colour_only.min_height = 0.04;
  EXPECT_EQ(cv::countNonZero(segment_object(scene.bgr, scene.depth, colour_only)), 0);
}

TEST(SegmentObject, FindsAFlatDarkStripeByItsColour) {
  Scene scene;
  const cv::Rect stripe(100, 110, 120, 12);
  scene.paint(stripe, 0.2);
  expect_mask_is(segment_object(scene.bgr, scene.depth), stripe);

  SegmentOptions height_only;  // no colour is that far from another
  height_only.colour_distance = 2.0;
  EXPECT_EQ(cv::countNonZero(segment_object(scene.bgr, scene.depth, height_only)), 0);

  // Where depth is missing, colour still decides.
  scene.depth(stripe).setTo(kNaN);
  expect_mask_is(segment_object(scene.bgr, scene.depth), stripe);
}

TEST(SegmentObject, IgnoresTheFloorAndAWallWhateverTheirColour) {
  Scene scene;
  const cv::Rect box(140, 100, 40, 30), floor(10, 150, 40, 40), wall(260, 60, 40, 40);
  scene.raise(box, 0.03);
  scene.raise(floor, -0.2);  // beyond the table's edge, seen through a hole in it
  scene.paint(floor, 0.3);
  scene.raise(wall, 0.5);
  scene.paint(wall, 0.4);
  expect_mask_is(segment_object(scene.bgr, scene.depth), box);
}

TEST(SegmentObject, DropsComponentsOnTheBorderAndPrefersTheCentre) {
  Scene scene;
  const cv::Rect band(0, 100, Scene::kCols, 40);  // large and central, but touches the border
  const cv::Rect near(150, 170, 20, 20), far(20, 170, 20, 20);
  scene.raise(band, 0.03);
  scene.raise(near, 0.03);
  scene.raise(far, 0.03);
  expect_mask_is(segment_object(scene.bgr, scene.depth), near);

  SegmentOptions large_only;
  large_only.min_area = 20 * 20 + 1;
  EXPECT_EQ(cv::countNonZero(segment_object(scene.bgr, scene.depth, large_only)), 0);
}

TEST(SegmentObject, GivesAnEmptyMaskForAnEmptyTable) {
  const Scene scene;
  const cv::Mat mask = segment_object(scene.bgr, scene.depth);
  ASSERT_EQ(mask.type(), CV_8UC1);
  ASSERT_EQ(mask.size(), scene.depth.size());
  EXPECT_EQ(cv::countNonZero(mask), 0);
  EXPECT_FALSE(mask_centroid(mask).has_value());
  EXPECT_THROW(segment_object(scene.bgr(cv::Rect(0, 0, 10, 10)), scene.depth),
               std::invalid_argument);
}

TEST(SegmentObject, FallsBackToColourWhenTheDepthCannotBeFitted) {
  // Depth at three pixels only: too little for the table's surface, so colour decides, and a
  // dark stripe is still found (a rendered view seen mostly through nothing is like this).
  Scene scene;
  const cv::Rect stripe(120, 110, 60, 12);
  scene.paint(stripe, 0.1);
  cv::Mat sparse(scene.depth.size(), CV_32F, cv::Scalar(std::nanf("")));
  for (int k = 0; k < 3; ++k) sparse.at<float>(200, 100 + 8 * k) = 1.0f;
  EXPECT_THROW(table_height(sparse), std::invalid_argument);  // the public fit says why
  expect_mask_is(segment_object(scene.bgr, sparse), stripe);
  expect_mask_is(segment_object(scene.bgr, cv::Mat()), stripe);
  // An image too small to fit even the colour: no object, and no error.
  const cv::Mat tiny = scene.bgr(cv::Rect(0, 0, 6, 6)).clone();
  EXPECT_EQ(cv::countNonZero(segment_object(tiny, cv::Mat())), 0);
  EXPECT_EQ(cv::countNonZero(segment_object(tiny, scene.depth(cv::Rect(0, 0, 6, 6)).clone())), 0);
}

TEST(MaskCentroid, IsTheMeanOfTheSetPixels) {
  cv::Mat mask = cv::Mat::zeros(10, 12, CV_8U);
  mask.at<uchar>(2, 3) = 1;
  mask.at<uchar>(4, 7) = 255;
  mask.at<uchar>(9, 11) = 1;
  const auto centroid = mask_centroid(mask);
  ASSERT_TRUE(centroid.has_value());
  EXPECT_DOUBLE_EQ(centroid->x, (3 + 7 + 11) / 3.0);
  EXPECT_DOUBLE_EQ(centroid->y, (2 + 4 + 9) / 3.0);
  EXPECT_THROW(mask_centroid(cv::Mat::zeros(4, 4, CV_32F)), std::invalid_argument);
}

// The centres of the rectangles of a Cornell cpos file (4 corners of "x y" per rectangle),
// those with a NaN corner left out.
std::vector<cv::Point2d> rectangle_centres(const std::string& path) {
  std::ifstream in(path);
  std::vector<cv::Point2d> centres;
  double x = 0.0, y = 0.0;
  cv::Point2d sum;
  int corners = 0;
  bool finite = true;
  while (in >> x >> y) {
    sum += cv::Point2d(x, y);
    finite = finite && std::isfinite(x) && std::isfinite(y);
    if (++corners < 4) continue;
    if (finite) centres.push_back(sum / 4.0);
    sum = {}, corners = 0, finite = true;
  }
  return centres;
}

TEST(SegmentObject, CoversTheGraspRectanglesOfACornellImage) {
  // The shared data sit beside the checkout, not in it.
  const std::string dir = std::string(SMOOTHBETA_TEST_DATA) + "/../../../shared/data/cornell";
  if (!std::filesystem::exists(dir + "/pcd0100r.png")) GTEST_SKIP() << "no " << dir;
  const cv::Mat bgr = cv::imread(dir + "/pcd0100r.png", cv::IMREAD_COLOR);
  const cv::Mat mask = segment_object(bgr, read_depth(dir + "/pcd0100d.tiff"));
  const std::vector<cv::Point2d> centres = rectangle_centres(dir + "/pcd0100cpos.txt");
  ASSERT_EQ(centres.size(), 4u);
  int inside = 0;
  for (const cv::Point2d& centre : centres)
    inside += mask.at<uchar>(static_cast<int>(std::lround(centre.y)),
                             static_cast<int>(std::lround(centre.x)));
  EXPECT_GE(inside, 3) << cv::countNonZero(mask) << " pixels in the mask";
}

}  // namespace
}  // namespace smoothbeta::vision
