// The pixel limit held while OpenCV decodes (image_read.hpp): on its allocations, and through
// cv::imread on formats whose headers image_header.hpp does not read, against the images
// cv::imread itself gives without a limit.
#include "smoothbeta/vision/image_read.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <thread>
#include <vector>

#include "scoped_limits.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/limits.hpp"
#include "smoothbeta/vision/image_header.hpp"
#include "test_util.hpp"

namespace smoothbeta::vision {
namespace {

TEST(PixelLimitScope, RefusesAMatrixAboveTheLimitBeforeAllocatingIt) {
  {
    const PixelLimitScope at(50 * 100);
    EXPECT_NO_THROW(cv::Mat(100, 50, CV_8UC3));  // channels do not count
  }
  const PixelLimitScope below(50 * 100 - 1);
  try {
    cv::Mat m(100, 50, CV_8UC3);
    FAIL() << "a 5000-pixel matrix passed a limit of 4999";
  } catch (const LimitError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("declares 50 x 100 pixels"), std::string::npos) << message;
    EXPECT_NE(message.find("limit of 4999 pixels"), std::string::npos) << message;
    EXPECT_NE(message.find("--max-pixels"), std::string::npos) << message;
  }
  // Memory the caller owns is not allocated, so not limited.
  std::vector<unsigned char> bytes(100 * 50);
  EXPECT_NO_THROW(cv::Mat(100, 50, CV_8UC1, bytes.data()));
  // n-dimensional matrices count all their elements. (Through create: a constructor that
  // throws leaves OpenCV's n-dimensional size arrays to no destructor.)
  const int sizes[3] = {10, 20, 30};
  cv::Mat cube;
  EXPECT_THROW(cube.create(3, sizes, CV_8UC1), LimitError);
}

TEST(PixelLimitScope, LetsThroughOneRowNoLargerThanTheFile) {
  const PixelLimitScope limit(10, 100);
  EXPECT_NO_THROW(cv::Mat(1, 100, CV_8UC1));           // a decoder's copy of the file
  EXPECT_THROW(cv::Mat(1, 101, CV_8UC1), LimitError);  // more than the file
  EXPECT_THROW(cv::Mat(1, 50, CV_8UC3), LimitError);   // 150 bytes
  EXPECT_THROW(cv::Mat(2, 50, CV_8UC1), LimitError);   // two rows: an image
  EXPECT_NO_THROW(cv::Mat(2, 5, CV_8UC1));
}

TEST(PixelLimitScope, HoldsOnlyOnItsThreadAndOnlyWhileItLives) {
  {
    const PixelLimitScope outer(10);
    EXPECT_THROW(cv::Mat(4, 4, CV_8UC1), LimitError);
    {
      const PixelLimitScope inner(1000);
      EXPECT_NO_THROW(cv::Mat(4, 4, CV_8UC1));
    }
    EXPECT_THROW(cv::Mat(4, 4, CV_8UC1), LimitError);  // the outer limit again
    bool other_thread_allocated = false;
    std::thread([&] {
      cv::Mat m(100, 100, CV_8UC1);
      other_thread_allocated = !m.empty();
    }).join();
    EXPECT_TRUE(other_thread_allocated);
  }
  EXPECT_NO_THROW(cv::Mat(100, 100, CV_8UC1));
  EXPECT_THROW(PixelLimitScope(0), std::invalid_argument);
}

// Formats OpenCV reads whose headers declared_size does not: only the limit on the decoder's
// allocations can refuse them. Each is written by OpenCV and read back at the limit (the same
// pixels cv::imread gives) and one pixel below it (refused, naming the file).
TEST(ImreadWithinLimits, HoldsFormatsWithoutAHeaderCheckToThePixelLimit) {
  const std::string dir = smoothbeta::testing::temp_dir("image_read");
  cv::Mat colour(37, 53, CV_8UC3);
  cv::randu(colour, 0, 256);
  for (const std::string ext : {".tif", ".ras", ".pam", ".webp"}) {
    const std::string path = dir + "/image" + ext;
    ASSERT_TRUE(cv::imwrite(path, colour, {cv::IMWRITE_WEBP_QUALITY, 101})) << ext;
    ASSERT_FALSE(declared_size(path).has_value()) << ext;
    const cv::Mat theirs = cv::imread(path, cv::IMREAD_COLOR);
    ASSERT_FALSE(theirs.empty()) << ext;
    {
      const smoothbeta::testing::ScopedInputLimits at_limit(
          InputLimits{InputLimits{}.max_file_bytes, 53 * 37, InputLimits{}.max_image_bytes});
      const cv::Mat ours = imread_within_limits(path, cv::IMREAD_COLOR);
      ASSERT_EQ(ours.size(), theirs.size()) << ext;
      EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0.0) << ext;
    }
    const smoothbeta::testing::ScopedInputLimits below(
        InputLimits{InputLimits{}.max_file_bytes, 53 * 37 - 1, InputLimits{}.max_image_bytes});
    try {
      (void)imread_within_limits(path, cv::IMREAD_COLOR);
      ADD_FAILURE() << ext << ": decoded above the limit";
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), path);
      const std::string message = e.what();
      EXPECT_NE(message.find("53 x 37 pixels"), std::string::npos) << ext << ": " << message;
      EXPECT_NE(message.find("limit of 1960 pixels"), std::string::npos) << ext << ": " << message;
    }
  }
}

// What fuzz_image found: 19 bytes of PPM whose header OpenCV reads as 9999 x 99999 pixels (a
// number ends at any byte that is not a digit), which made cv::imread ask for 3 GB.
TEST(ImreadWithinLimits, RefusesThePpmThatAskedForThreeGigabytes) {
  const std::string dir = smoothbeta::testing::temp_dir("image_read");
  const std::string path = dir + "/bomb.ppm";
  std::ofstream(path, std::ios::binary) << std::string(
      "P6\n9999@99999\x19"
      "6)\x19"
      "6)",
      19);
  const smoothbeta::testing::ScopedInputLimits small(
      InputLimits{InputLimits{}.max_file_bytes, 1u << 22, InputLimits{}.max_image_bytes});
  try {
    (void)imread_within_limits(path, cv::IMREAD_COLOR);
    FAIL() << "decoded";
  } catch (const FileError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("declares 9999 x 99999 pixels"), std::string::npos) << message;
  }
  // And the decoding alone, without the header check, is refused the same way.
  const PixelLimitScope limit(1u << 22);
  EXPECT_THROW((void)cv::imread(path, cv::IMREAD_COLOR), LimitError);
}

// What fuzz_image found next: a damaged DICOM file on which GDCM, beneath OpenCV, fails an
// assertion and aborts the process (tests/data/damaged.dcm). It is refused unread.
TEST(ImreadWithinLimits, RefusesDicomBeforeAnyDecoderSeesIt) {
  const std::string path = std::string(SMOOTHBETA_TEST_DATA) + "/damaged.dcm";
  try {
    (void)imread_within_limits(path, cv::IMREAD_COLOR);
    FAIL() << "decoded";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_NE(std::string(e.what()).find("a DICOM file"), std::string::npos) << e.what();
  }
}

TEST(ImreadWithinLimits, MissingFilesAndUnknownFormatsAsBefore) {
  // A missing file, as the header check reports it.
  const std::string dir = smoothbeta::testing::temp_dir("image_read");
  EXPECT_THROW((void)imread_within_limits(dir + "/missing.png", cv::IMREAD_COLOR), FileError);
  // Text OpenCV has no decoder for: cv::imread's empty image.
  const std::string text = dir + "/t.txt";
  std::ofstream(text) << "hello\n";
  EXPECT_TRUE(imread_within_limits(text, cv::IMREAD_COLOR).empty());
}

}  // namespace
}  // namespace smoothbeta::vision
