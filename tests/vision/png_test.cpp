// The PNG reader against OpenCV's own decoder (cv::imread with IMREAD_COLOR), on files of every
// kind it decodes, written here by libpng itself (palettes, low bit depths, interlacing and
// grey with alpha are kinds cv::imwrite cannot write), and its refusals.
#include "smoothbeta/vision/png.hpp"

#include <gtest/gtest.h>
#include <png.h>

#include <cstdio>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "smoothbeta/error.hpp"
#include "test_util.hpp"

namespace smoothbeta::vision {
namespace {

struct Kind {
  const char* name;
  int colour;  // PNG_COLOR_TYPE_*
  int depth;
  bool interlaced = false;
  bool transparency = false;  // a tRNS chunk (palette entries' alpha, or one grey/RGB colour)
};

int channels(int colour) {
  switch (colour) {
    case PNG_COLOR_TYPE_GRAY:
    case PNG_COLOR_TYPE_PALETTE:
      return 1;
    case PNG_COLOR_TYPE_GRAY_ALPHA:
      return 2;
    case PNG_COLOR_TYPE_RGB:
      return 3;
    default:
      return 4;
  }
}

// Writes a width x height PNG of the kind with random samples (fixed seed).
void write_png(const std::string& path, const Kind& kind, int width, int height) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  ASSERT_NE(file, nullptr);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) FAIL() << "libpng could not write " << path;
  png_init_io(png, file);
  png_set_IHDR(png, info, width, height, kind.depth, kind.colour,
               kind.interlaced ? PNG_INTERLACE_ADAM7 : PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  std::mt19937 rng(7);
  std::vector<png_color> palette(static_cast<std::size_t>(1) << std::min(kind.depth, 8));
  std::vector<png_byte> alpha(palette.size());
  if (kind.colour == PNG_COLOR_TYPE_PALETTE) {
    for (std::size_t i = 0; i < palette.size(); ++i) {
      palette[i] = png_color{static_cast<png_byte>(rng()), static_cast<png_byte>(rng()),
                             static_cast<png_byte>(rng())};
      alpha[i] = static_cast<png_byte>(rng());
    }
    png_set_PLTE(png, info, palette.data(), static_cast<int>(palette.size()));
    if (kind.transparency)
      png_set_tRNS(png, info, alpha.data(), static_cast<int>(alpha.size()), nullptr);
  } else if (kind.transparency) {
    png_color_16 colour{};
    colour.gray = colour.red = 3;
    png_set_tRNS(png, info, nullptr, 0, &colour);
  }
  png_write_info(png, info);
  const std::size_t row_bytes =
      (static_cast<std::size_t>(width) * channels(kind.colour) * kind.depth + 7) / 8;
  std::vector<std::vector<png_byte>> rows(static_cast<std::size_t>(height),
                                          std::vector<png_byte>(row_bytes));
  std::vector<png_bytep> pointers;
  for (auto& row : rows) {
    for (auto& b : row) b = static_cast<png_byte>(rng());
    pointers.push_back(row.data());
  }
  png_write_image(png, pointers.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(file);
}

std::string write_kind(const Kind& kind, int width = 37, int height = 23) {
  const std::string path = testing::temp_dir("png") + "/" + kind.name + ".png";
  write_png(path, kind, width, height);
  return path;
}

TEST(Png, SamePixelsAsOpenCv) {
  const std::vector<Kind> kinds = {
      {"rgb8", PNG_COLOR_TYPE_RGB, 8},
      {"rgb8_interlaced", PNG_COLOR_TYPE_RGB, 8, true},
      {"rgba8", PNG_COLOR_TYPE_RGB_ALPHA, 8},
      {"grey8", PNG_COLOR_TYPE_GRAY, 8},
      {"grey_alpha8", PNG_COLOR_TYPE_GRAY_ALPHA, 8},
      {"grey1", PNG_COLOR_TYPE_GRAY, 1},
      {"grey2_interlaced", PNG_COLOR_TYPE_GRAY, 2, true},
      {"grey4", PNG_COLOR_TYPE_GRAY, 4},
      {"palette8", PNG_COLOR_TYPE_PALETTE, 8},
      {"palette4_transparent", PNG_COLOR_TYPE_PALETTE, 4, false, true},
      {"palette1", PNG_COLOR_TYPE_PALETTE, 1},
  };
  for (const Kind& kind : kinds) {
    SCOPED_TRACE(kind.name);
    const std::string path = write_kind(kind);
    EXPECT_TRUE(is_png_file(path));
    EXPECT_TRUE(png_is_plain(path));
    const cv::Mat ours = read_png(path);
    const cv::Mat theirs = cv::imread(path, cv::IMREAD_COLOR);
    ASSERT_FALSE(theirs.empty());
    ASSERT_EQ(ours.type(), CV_8UC3);
    ASSERT_EQ(ours.size(), theirs.size());
    EXPECT_EQ(cv::norm(ours, theirs, cv::NORM_INF), 0.0);
  }
}

TEST(Png, LeavesOtherKindsToOpenCv) {
  for (const Kind& kind :
       {Kind{"rgb16", PNG_COLOR_TYPE_RGB, 16}, Kind{"grey16", PNG_COLOR_TYPE_GRAY, 16},
        Kind{"rgb8_transparent", PNG_COLOR_TYPE_RGB, 8, false, true},
        Kind{"grey8_transparent", PNG_COLOR_TYPE_GRAY, 8, false, true}}) {
    SCOPED_TRACE(kind.name);
    const std::string path = write_kind(kind);
    EXPECT_TRUE(is_png_file(path));
    EXPECT_FALSE(png_is_plain(path));
    EXPECT_THROW(read_png(path), FileError);
  }
}

TEST(Png, SaysWhatIsWrongWithAFile) {
  const std::string dir = testing::temp_dir("png_bad");
  const auto message = [](const std::string& path) {
    try {
      read_png(path);
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), path);
      return std::string(e.what());
    }
    ADD_FAILURE() << "no error for " << path;
    return std::string();
  };
  EXPECT_NE(message(dir + "/missing.png").find("cannot open"), std::string::npos);
  EXPECT_FALSE(is_png_file(dir + "/missing.png"));

  const std::string text = dir + "/text.png";
  std::ofstream(text) << "not an image at all\n";
  EXPECT_FALSE(is_png_file(text));
  EXPECT_FALSE(png_is_plain(text));
  EXPECT_NE(message(text).find("not a PNG"), std::string::npos);

  // Cut a valid file at several points: every cut is an error, never a partial image.
  const std::string whole = write_kind({"whole", PNG_COLOR_TYPE_RGB, 8}, 64, 48);
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (std::size_t keep :
       {std::size_t{8}, std::size_t{20}, std::size_t{40}, bytes.size() / 2, bytes.size() - 13}) {
    SCOPED_TRACE(keep);
    const std::string cut = dir + "/cut.png";
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(keep));
    EXPECT_NE(message(cut).find("cannot decode"), std::string::npos);
  }
}

}  // namespace
}  // namespace smoothbeta::vision
