// Image sizes read from headers against the sizes the decoders give, and the pixel limit that
// refuses an image whose header declares too many pixels before it is decoded (issue 11,
// item 5: a 2.6 MB PNG declaring 30,000 x 30,000 pixels grew `features` to 9.5 GB).
#include "smoothbeta/vision/image_header.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "smoothbeta/error.hpp"
#include "smoothbeta/limits.hpp"
#include "smoothbeta/vision/png.hpp"
#include "scoped_limits.hpp"
#include "test_util.hpp"

namespace smoothbeta::vision {
namespace {

// A PNG whose header (written by libpng, with valid checksums) declares width x height, and
// which holds no pixels at all: what a decompression bomb looks like before its data.
std::string png_header_only(const std::string& path, png_uint_32 width, png_uint_32 height) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) ADD_FAILURE() << "libpng failed";
  png_set_user_limits(png, 0x7fffffff, 0x7fffffff);
  png_init_io(png, file);
  png_set_IHDR(png, info, width, height, 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  png_destroy_write_struct(&png, &info);
  std::fclose(file);
  return path;
}

std::string write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

TEST(DeclaredSize, AgreesWithTheDecoderForEveryKnownFormat) {
  const std::string dir = smoothbeta::testing::temp_dir("image_header");
  const cv::Mat colour(37, 53, CV_8UC3, cv::Scalar(10, 200, 30));
  const cv::Mat grey(37, 53, CV_8UC1, cv::Scalar(90));
  for (const std::string ext : {".png", ".jpg", ".bmp", ".ppm", ".pgm"}) {
    const std::string path = dir + "/image" + ext;
    ASSERT_TRUE(cv::imwrite(path, ext == ".pgm" ? grey : colour)) << ext;
    const cv::Mat decoded = cv::imread(path, cv::IMREAD_UNCHANGED);
    const std::optional<DeclaredSize> size = declared_size(path);
    ASSERT_TRUE(size.has_value()) << ext;
    EXPECT_EQ(size->width, static_cast<std::uint64_t>(decoded.cols)) << ext;
    EXPECT_EQ(size->height, static_cast<std::uint64_t>(decoded.rows)) << ext;
  }
  // A PNM header with a comment, as other programs write them.
  const std::string commented =
      write_bytes(dir + "/c.ppm", "P6\n# made by hand\n4 3\n255\n" + std::string(4 * 3 * 3, 'x'));
  ASSERT_TRUE(declared_size(commented).has_value());
  EXPECT_EQ(declared_size(commented)->width, 4u);
  EXPECT_EQ(declared_size(commented)->height, 3u);
  // Headers that are not the Netpbm standard's but that OpenCV's decoder reads, and so
  // allocates: a number ends at any byte that is not a digit, and a comment at a CR.
  for (const std::string& header : {std::string("P6\n3@2\t255\n"), std::string("P6 3 2#255\n"),
                                    std::string("P6\n#c\r3 2 255\n")}) {
    const std::string path = write_bytes(dir + "/odd.ppm", header + std::string(3 * 2 * 3, 'x'));
    const cv::Mat decoded = cv::imread(path, cv::IMREAD_UNCHANGED);
    const std::optional<DeclaredSize> size = declared_size(path);
    ASSERT_TRUE(size.has_value()) << header;
    ASSERT_EQ(decoded.size(), cv::Size(3, 2)) << header;
    EXPECT_EQ(size->width, 3u) << header;
    EXPECT_EQ(size->height, 2u) << header;
  }
  // Unknown formats and damaged headers say nothing; the decoder reports them.
  EXPECT_FALSE(declared_size(write_bytes(dir + "/t.txt", "hello")).has_value());
  EXPECT_FALSE(declared_size(write_bytes(dir + "/e.jpg", "\xff\xd8\xff")).has_value());
  EXPECT_FALSE(declared_size(write_bytes(dir + "/e.ppm", "P6 x")).has_value());
  EXPECT_THROW(declared_size(dir + "/missing.png"), FileError);
}

TEST(DeclaredSize, JpegFrameAfterOtherSegments) {
  // SOI, an APP0 segment, a comment, then SOF2 (progressive) declaring 65,535 x 40,000.
  std::string jpeg = "\xff\xd8";
  jpeg += std::string("\xff\xe0\x00\x10JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00", 18);
  jpeg += std::string("\xff\xfe\x00\x05hi\x00", 7);
  jpeg += std::string("\xff\xc2\x00\x11\x08\x9c\x40\xff\xff\x03", 10) + std::string(9, '\0');
  const std::string dir = smoothbeta::testing::temp_dir("image_header");
  const std::optional<DeclaredSize> size = declared_size(write_bytes(dir + "/p.jpg", jpeg));
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(size->width, 65535u);
  EXPECT_EQ(size->height, 40000u);
}

TEST(PixelLimit, RefusesADecompressionBombBeforeDecoding) {
  const std::string dir = smoothbeta::testing::temp_dir("image_header");
  const std::string bomb = png_header_only(dir + "/bomb.png", 30000, 30000);
  try {
    check_declared_size(bomb);
    FAIL() << "a 900-megapixel header was accepted";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), bomb);
    const std::string message = e.what();
    EXPECT_NE(message.find("30000 x 30000"), std::string::npos) << message;
    EXPECT_NE(message.find("100000000"), std::string::npos) << message;  // the default limit
    EXPECT_NE(message.find("--max-pixels"), std::string::npos) << message;
  }
  // read_png refuses it too, from the same header, before allocating the image.
  EXPECT_THROW(read_png(bomb), FileError);
  // At the limit an image is accepted; one pixel more is not.
  const std::string small = png_header_only(dir + "/small.png", 100, 50);
  const smoothbeta::testing::ScopedInputLimits at_limit(
      InputLimits{InputLimits{}.max_file_bytes, 5000, InputLimits{}.max_image_bytes});
  EXPECT_NO_THROW(check_declared_size(small));
  set_input_limits({InputLimits{}.max_file_bytes, 4999, InputLimits{}.max_image_bytes});
  EXPECT_THROW(check_declared_size(small), FileError);
  // Sizes whose product does not fit in 64 bits.
  EXPECT_THROW(check_image_pixels("x", {UINT64_MAX, UINT64_MAX}), FileError);
  EXPECT_NO_THROW(check_image_pixels("x", {0, UINT64_MAX}));
}

}  // namespace
}  // namespace smoothbeta::vision
