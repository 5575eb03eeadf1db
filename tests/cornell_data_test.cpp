// The Cornell reader, rectangle geometry, block folds and batch trials. The fixture is five
// images of the real dataset (tests/data/cornell); expected values come from a plain parse of
// its text files, from rectangles built here from their centre and axes, or from hand counts.
#include "cornell_data.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>

#include "grasp_baselines.hpp"  // its strict_hit(CandidateTruth, Index) must not clash with ours
#include "smoothbeta/error.hpp"
#include "test_util.hpp"

namespace smoothbeta::experiments {
namespace {

const std::string kFixture = std::string(SMOOTHBETA_TEST_DATA) + "/cornell";
const std::vector<int> kIds = {100, 101, 110, 111, 132};
constexpr int kWidth = 640, kHeight = 480;

std::string file_of(int id, const std::string& suffix) {
  std::ostringstream name;
  name << kFixture << "/pcd" << std::setw(4) << std::setfill('0') << id << suffix;
  return name.str();
}

// Rectangles in a cpos/cneg file counted the simple way: every 4 lines are one rectangle,
// dropped if the text "nan" appears in any of them.
struct Counted {
  int kept = 0, with_nan = 0;
};
Counted count_rectangles(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) lines.push_back(line);
  EXPECT_EQ(lines.size() % 4, 0u) << path;
  Counted c;
  for (std::size_t i = 0; i + 3 < lines.size(); i += 4) {
    std::string group = lines[i] + lines[i + 1] + lines[i + 2] + lines[i + 3];
    std::transform(group.begin(), group.end(), group.begin(), ::tolower);
    ++(group.find("nan") == std::string::npos ? c.kept : c.with_nan);
  }
  return c;
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// A rectangle with centre c, half-length a along direction u (unit) and b along u turned by
// +90 degrees in image coordinates; corners listed so that corner0 -> corner1 runs along v.
GraspRectangle rectangle(cv::Point2d c, cv::Point2d u, double a, double b) {
  const cv::Point2d v(-u.y, u.x);
  return {{c - a * u - b * v, c - a * u + b * v, c + a * u + b * v, c + a * u - b * v}};
}

TEST(CornellData, ReadsTheFixtureAsItsTextFilesCount) {
  const std::vector<CornellImage> images = read_cornell_folder(kFixture);
  ASSERT_EQ(images.size(), kIds.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    const CornellImage& image = images[i];
    SCOPED_TRACE(image.id);
    EXPECT_EQ(image.id, kIds[i]);
    EXPECT_EQ(image.colour_path, file_of(image.id, "r.png"));
    EXPECT_EQ(image.depth_path, file_of(image.id, "d.tiff"));
    const Counted pos = count_rectangles(file_of(image.id, "cpos.txt"));
    const Counted neg = count_rectangles(file_of(image.id, "cneg.txt"));
    EXPECT_EQ(static_cast<int>(image.positive.size()), pos.kept);
    EXPECT_EQ(static_cast<int>(image.negative.size()), neg.kept);
    EXPECT_EQ(image.skipped, pos.with_nan + neg.with_nan);
  }
  // pcd0132cpos.txt: rectangles 3 and 4 of 5 have NaN corners (its README says two).
  EXPECT_EQ(images[4].skipped, 2);
  EXPECT_EQ(images[4].positive.size(), 3u);
  // The first two lines of pcd0100cpos.txt, column then row.
  EXPECT_EQ(images[0].positive[0].corners[0], cv::Point2d(253, 319.7));
  EXPECT_EQ(images[0].positive[0].corners[1], cv::Point2d(309, 324));

  const std::vector<CornellImage> some = read_cornell_folder(kFixture, 101, 111);
  ASSERT_EQ(some.size(), 3u);
  EXPECT_EQ(some[0].id, 101);
  EXPECT_EQ(some[2].id, 111);
}

TEST(CornellData, MissingOrEmptyRectangleFilesMeanNone) {
  const std::string dir = testing::temp_dir("cornell-empty");
  write(dir + "/pcd0007r.png", "");
  write(dir + "/pcd0007d.tiff", "");
  write(dir + "/pcd0007cpos.txt", "\n");
  write(dir + "/pcd0003r.png", "");
  write(dir + "/pcd0003d.tiff", "");
  write(dir + "/pcd0003cneg.txt", "1 2\n3 4\nNaN 5\n7 8\n");
  write(dir + "/notes.txt", "not an image");
  const std::vector<CornellImage> images = read_cornell_folder(dir);
  ASSERT_EQ(images.size(), 2u);
  EXPECT_EQ(images[0].id, 3);
  EXPECT_EQ(images[0].skipped, 1);
  EXPECT_EQ(images[1].id, 7);
  for (const CornellImage& image : images) {
    EXPECT_TRUE(image.positive.empty());
    EXPECT_TRUE(image.negative.empty());
  }
  write(dir + "/pcd0009r.png", "");  // no depth image
  EXPECT_THROW(read_cornell_folder(dir), FileError);
}

TEST(CornellData, MalformedRectangleFilesNameFileAndLine) {
  const std::string corners = "1 2\n3 4\n5 6\n7 8\n";
  const struct {
    std::string text;
    std::size_t line;
  } cases[] = {
      {"1 2\n3 4\n5 6\n", 1},            // three corners: the rectangle starting at line 1
      {corners + "1 2\n3 4\n5 6\n", 5},  // the same after a whole rectangle
      {"1 2\n1 2 3\n5 6\n7 8\n", 2},    {"1 2\n3 4\nabc 4\n7 8\n", 3},
      {"1 2\n3 4\n5 6\n7 inf\n", 4},    {"1 2\n3 4\n5 6\n7 -inf\n", 4},
      {"1 2\n3 4\n5 6\n7\n", 4},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string dir = testing::temp_dir("cornell-bad");
    write(dir + "/pcd0001r.png", "");
    write(dir + "/pcd0001d.tiff", "");
    write(dir + "/pcd0001cneg.txt", corners);
    write(dir + "/pcd0001cpos.txt", c.text);
    try {
      read_cornell_folder(dir);
      ADD_FAILURE() << "expected FileError";
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), dir + "/pcd0001cpos.txt");
      EXPECT_EQ(e.line(), c.line) << e.what();
    }
  }
}

TEST(CornellData, RectangleGeometry) {
  const GraspRectangle square{{cv::Point2d(0, 0), {1, 0}, {1, 1}, {0, 1}}};
  GraspRectangle reversed = square;
  std::reverse(reversed.corners.begin(), reversed.corners.end());
  for (const GraspRectangle& r : {square, reversed}) {
    EXPECT_TRUE(r.contains({0.5, 0.5}));
    EXPECT_TRUE(r.contains({1.0, 0.5}));  // on an edge
    EXPECT_TRUE(r.contains({0.0, 0.0}));  // a corner
    EXPECT_FALSE(r.contains({1.001, 0.5}));
    EXPECT_FALSE(r.contains({0.5, -0.001}));
    EXPECT_FALSE(r.contains({2.0, 2.0}));
  }
  EXPECT_EQ(square.centre(), cv::Point2d(0.5, 0.5));

  // Rotated by 30 degrees: inside exactly when both coordinates along its axes are within the
  // half-lengths, checked on a grid over its bounding box, away from the edges.
  const double t = 30.0 * M_PI / 180.0;
  const cv::Point2d c(10, 20), u(std::cos(t), std::sin(t)), v(-u.y, u.x);
  const GraspRectangle rotated = rectangle(c, u, 4.0, 2.0);
  EXPECT_NEAR(rotated.centre().x, 10.0, 1e-12);
  EXPECT_NEAR(rotated.centre().y, 20.0, 1e-12);
  int inside = 0;
  for (double x = 5.0; x <= 15.0; x += 0.25)
    for (double y = 15.0; y <= 25.0; y += 0.25) {
      const cv::Point2d p(x, y);
      const double a = std::abs((p - c).dot(u)), b = std::abs((p - c).dot(v));
      if (std::abs(a - 4.0) < 1e-6 || std::abs(b - 2.0) < 1e-6) continue;
      EXPECT_EQ(rotated.contains(p), a < 4.0 && b < 2.0) << x << " " << y;
      inside += a < 4.0 && b < 2.0;
    }
  EXPECT_GT(inside, 100);
  EXPECT_TRUE(rotated.contains(c + 4.0 * u));            // the middle of an edge
  EXPECT_TRUE(rotated.contains(c + 4.0 * u + 2.0 * v));  // a corner

  // Plate edge vertical: the gripper closes along x.
  EXPECT_NEAR(GraspRectangle({{cv::Point2d(0, 0), {0, 10}, {20, 10}, {20, 0}}}).angle_deg(), 0.0,
              1e-12);
  EXPECT_NEAR(GraspRectangle({{cv::Point2d(0, 10), {0, 0}, {20, 0}, {20, 10}}}).angle_deg(), 0.0,
              1e-12);
  // Plate edge horizontal: closes along y.
  EXPECT_NEAR(GraspRectangle({{cv::Point2d(0, 0), {20, 0}, {20, 10}, {0, 10}}}).angle_deg(), 90.0,
              1e-12);
  // Closing 30 degrees counter-clockwise on screen, where rows grow downward: the direction
  // (cos 30, -sin 30) in image coordinates, the plate edge perpendicular to it.
  const cv::Point2d close(std::cos(t), -std::sin(t));
  for (double side : {1.0, -1.0}) {
    const cv::Point2d plate = side * cv::Point2d(-close.y, close.x) * 10.0;
    const cv::Point2d p0(100, 100), p1 = p0 + plate;
    const GraspRectangle r{{p0, p1, p1 + 30.0 * close, p0 + 30.0 * close}};
    EXPECT_NEAR(r.angle_deg(), 30.0, 1e-9);
  }
}

TEST(CornellData, StrictHit) {
  CornellImage image;
  image.positive.push_back({{cv::Point2d(0, 0), {10, 0}, {10, 10}, {0, 10}}});
  image.negative.push_back({{cv::Point2d(5, 5), {15, 5}, {15, 15}, {5, 15}}});
  EXPECT_TRUE(strict_hit(image, {2, 2}));
  EXPECT_FALSE(strict_hit(image, {7, 7}));    // in the negative too
  EXPECT_FALSE(strict_hit(image, {12, 12}));  // only in the negative
  EXPECT_FALSE(strict_hit(image, {20, 20}));
  image.negative.clear();
  EXPECT_TRUE(strict_hit(image, {7, 7}));
}

TEST(CornellData, BlockFolds) {
  // 50 images, 10 blocks of 5, 5 folds: fold f holds blocks f and f + 5.
  const std::vector<int> folds = block_folds(50, 5, 10);
  for (int i = 0; i < 50; ++i) EXPECT_EQ(folds[i], (i / 5) % 5) << i;

  // 23 images in 7 blocks (sizes 3 or 4) and 3 folds. Neighbouring blocks go to other folds,
  // so the runs of one fold are the blocks.
  const std::vector<int> f = block_folds(23, 3, 7);
  ASSERT_EQ(f.size(), 23u);
  std::vector<int> run_size{1}, run_fold{f[0]};
  for (std::size_t i = 1; i < f.size(); ++i) {
    if (f[i] == f[i - 1]) {
      ++run_size.back();
    } else {
      run_size.push_back(1);
      run_fold.push_back(f[i]);
    }
  }
  ASSERT_EQ(run_size.size(), 7u);
  std::map<int, int> fold_size;
  for (std::size_t b = 0; b < 7; ++b) {
    EXPECT_TRUE(run_size[b] == 3 || run_size[b] == 4) << b;
    EXPECT_EQ(run_fold[b], static_cast<int>(b % 3));
    fold_size[run_fold[b]] += run_size[b];
  }
  EXPECT_EQ(fold_size[0] + fold_size[1] + fold_size[2], 23);
  EXPECT_GE(fold_size[0], 9);  // three blocks
  EXPECT_LE(fold_size[0], 12);
  for (int k : {1, 2}) {  // two blocks
    EXPECT_GE(fold_size[k], 6);
    EXPECT_LE(fold_size[k], 8);
  }

  EXPECT_EQ(block_folds(4, 2, 4), (std::vector<int>{0, 1, 0, 1}));
  EXPECT_THROW(block_folds(10, 1, 5), std::invalid_argument);
  EXPECT_THROW(block_folds(10, 3, 2), std::invalid_argument);
  EXPECT_THROW(block_folds(10, 2, 11), std::invalid_argument);
}

TEST(CornellData, TrialsAtCentresAndSeededBackground) {
  const std::vector<CornellImage> images = read_cornell_folder(kFixture);
  ASSERT_EQ(images.size(), 5u);
  ASSERT_EQ(cv::imread(images[0].colour_path).size(), cv::Size(kWidth, kHeight));
  const int background = 20;
  const double min_distance = 25.0;
  const std::vector<CornellTrial> trials =
      cornell_trials(images, background, min_distance, 7, kWidth, kHeight);

  std::size_t next = 0;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const CornellImage& image = images[i];
    SCOPED_TRACE(image.id);
    std::vector<cv::Point2d> centres;
    for (const auto* list : {&image.positive, &image.negative})
      for (const GraspRectangle& r : *list) {
        const auto& k = r.corners;
        centres.emplace_back((k[0].x + k[1].x + k[2].x + k[3].x) / 4,
                             (k[0].y + k[1].y + k[2].y + k[3].y) / 4);
      }
    for (std::size_t k = 0; k < centres.size(); ++k, ++next) {
      ASSERT_LT(next, trials.size());
      const CornellTrial& t = trials[next];
      EXPECT_EQ(t.image, static_cast<int>(i));
      EXPECT_NEAR(t.pixel.x, centres[k].x, 1e-9);
      EXPECT_NEAR(t.pixel.y, centres[k].y, 1e-9);
      EXPECT_EQ(t.success, k < image.positive.size());
      EXPECT_FALSE(t.background);
    }
    std::set<std::pair<double, double>> distinct;
    for (int k = 0; k < background; ++k, ++next) {
      ASSERT_LT(next, trials.size());
      const CornellTrial& t = trials[next];
      EXPECT_EQ(t.image, static_cast<int>(i));
      EXPECT_TRUE(t.background);
      EXPECT_FALSE(t.success);
      EXPECT_EQ(t.pixel.x, std::floor(t.pixel.x));
      EXPECT_EQ(t.pixel.y, std::floor(t.pixel.y));
      EXPECT_GE(t.pixel.x, 0);
      EXPECT_LT(t.pixel.x, kWidth);
      EXPECT_GE(t.pixel.y, 0);
      EXPECT_LT(t.pixel.y, kHeight);
      for (const cv::Point2d& c : centres)
        EXPECT_GE(std::hypot(t.pixel.x - c.x, t.pixel.y - c.y), min_distance);
      distinct.insert({t.pixel.x, t.pixel.y});
    }
    EXPECT_GT(distinct.size(), 15u);
  }
  EXPECT_EQ(next, trials.size());

  // The same seed gives the same draws, another seed others.
  const auto pixels = [](const std::vector<CornellTrial>& ts, int id_index) {
    std::vector<cv::Point2d> out;
    for (const CornellTrial& t : ts)
      if (t.background && t.image == id_index) out.push_back(t.pixel);
    return out;
  };
  const std::vector<CornellTrial> again =
      cornell_trials(images, background, min_distance, 7, kWidth, kHeight);
  const std::vector<CornellTrial> other =
      cornell_trials(images, background, min_distance, 8, kWidth, kHeight);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(pixels(again, i), pixels(trials, i));
    EXPECT_NE(pixels(other, i), pixels(trials, i));
  }

  // Without image 1 (pcd0101), every other image draws the same pixels.
  std::vector<CornellImage> fewer = images;
  fewer.erase(fewer.begin() + 1);
  const std::vector<CornellTrial> without =
      cornell_trials(fewer, background, min_distance, 7, kWidth, kHeight);
  EXPECT_EQ(pixels(without, 0), pixels(trials, 0));
  for (int i = 1; i < 4; ++i) EXPECT_EQ(pixels(without, i), pixels(trials, i + 1));
}

TEST(CornellData, TrialsGiveUpWhenNoBackgroundIsFarEnough) {
  const std::vector<CornellImage> images = read_cornell_folder(kFixture, 110, 110);
  ASSERT_EQ(images.size(), 1u);
  try {
    cornell_trials(images, 1, 1000.0, 7, kWidth, kHeight);
    ADD_FAILURE() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("pcd0110r.png"), std::string::npos) << e.what();
  }
  EXPECT_THROW(cornell_trials(images, -1, 10.0, 7, kWidth, kHeight), std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta::experiments
