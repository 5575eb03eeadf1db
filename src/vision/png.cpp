#include "smoothbeta/vision/png.hpp"

#include <png.h>

#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "smoothbeta/error.hpp"
#include "smoothbeta/vision/image_header.hpp"

namespace smoothbeta::vision {
namespace {

constexpr std::size_t kSignature = 8;

// libpng reports errors by longjmp to the setjmp of the function that called it. Everything a
// jump must leave in a defined state lives here, outside the frames it skips: the reader is
// owned by the caller, so its destructor still runs.
struct Reader {
  explicit Reader(const std::string& path) : file(std::fopen(path.c_str(), "rb")) {
    if (file == nullptr) return;
    png =
        png_create_read_struct(PNG_LIBPNG_VER_STRING, this, &Reader::on_error, &Reader::on_warning);
    if (png != nullptr) info = png_create_info_struct(png);
  }
  ~Reader() {
    if (png != nullptr) png_destroy_read_struct(&png, info != nullptr ? &info : nullptr, nullptr);
    if (file != nullptr) std::fclose(file);
  }
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  static void on_error(png_structp png, png_const_charp message) {
    static_cast<Reader*>(png_get_error_ptr(png))->error = message;
    png_longjmp(png, 1);
  }
  // Warnings (an unknown chunk, a colour profile libpng does not like) do not stop a decode;
  // cv::imread does not stop for them either.
  static void on_warning(png_structp, png_const_charp) {}

  std::FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::string error;
  png_uint_32 width = 0, height = 0;
  int depth = 0, colour = 0;
  bool transparent_colour = false;
  std::vector<png_bytep> rows;
};

// Reads the header. Returns false on a libpng error (the reason in r.error). No object with a
// destructor may live in this frame: a longjmp out of libpng skips it.
bool read_header(Reader& r) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_init_io(r.png, r.file);
  png_read_info(r.png, r.info);
  int interlace = 0;
  png_get_IHDR(r.png, r.info, &r.width, &r.height, &r.depth, &r.colour, &interlace, nullptr,
               nullptr);
  r.transparent_colour = png_get_valid(r.png, r.info, PNG_INFO_tRNS) != 0;
  return true;
}

bool plain(const Reader& r) {
  if (r.colour == PNG_COLOR_TYPE_PALETTE) return true;
  if (r.depth == 16) return false;
  if (r.transparent_colour) return false;
  return r.depth == 8 || r.colour == PNG_COLOR_TYPE_GRAY;
}

// Decodes into `image` (already width x height, CV_8UC3). Same rule as read_header.
bool read_pixels(Reader& r, cv::Mat& image) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  if (r.colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(r.png);
  if (r.colour == PNG_COLOR_TYPE_GRAY && r.depth < 8) png_set_expand_gray_1_2_4_to_8(r.png);
  if ((r.colour & PNG_COLOR_MASK_COLOR) == 0) png_set_gray_to_rgb(r.png);
  // A palette's transparency becomes an alpha channel when expanded; drop both kinds.
  if ((r.colour & PNG_COLOR_MASK_ALPHA) != 0 || r.transparent_colour) png_set_strip_alpha(r.png);
  png_set_bgr(r.png);
  png_set_interlace_handling(r.png);
  png_read_update_info(r.png, r.info);
  if (png_get_rowbytes(r.png, r.info) != static_cast<std::size_t>(r.width) * 3) {
    r.error = "unexpected row layout after conversion to 8-bit BGR";
    return false;
  }
  for (png_uint_32 y = 0; y < r.height; ++y) r.rows[y] = image.ptr<png_byte>(static_cast<int>(y));
  png_read_image(r.png, r.rows.data());
  png_read_end(r.png, nullptr);
  return true;
}

bool has_signature(std::FILE* file) {
  unsigned char bytes[kSignature];
  const bool ok = std::fread(bytes, 1, kSignature, file) == kSignature &&
                  png_sig_cmp(bytes, 0, kSignature) == 0;
  std::rewind(file);
  return ok;
}

}  // namespace

bool is_png_file(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) return false;
  const bool ok = has_signature(file);
  std::fclose(file);
  return ok;
}

bool png_is_plain(const std::string& path) {
  Reader r(path);
  if (r.file == nullptr || r.info == nullptr || !has_signature(r.file)) return false;
  return read_header(r) && plain(r);
}

cv::Mat read_png(const std::string& path) {
  Reader r(path);
  if (r.file == nullptr) {
    const int error = errno;
    throw FileError(path, std::string("cannot open: ") + std::strerror(error));
  }
  if (r.info == nullptr) throw FileError(path, "cannot start the PNG decoder (out of memory?)");
  if (!has_signature(r.file)) throw FileError(path, "not a PNG image (no PNG signature)");
  if (!read_header(r)) throw FileError(path, "cannot decode the PNG (" + r.error + ")");
  if (!plain(r))
    throw FileError(path, "a PNG with " + std::to_string(r.depth) +
                              "-bit samples or a transparent colour, which read_png leaves to "
                              "cv::imread");
  check_image_pixels(path, {r.width, r.height});  // before a byte of the pixels is decoded
  if (r.width > static_cast<png_uint_32>(INT32_MAX / 3) ||
      r.height > static_cast<png_uint_32>(INT32_MAX))
    throw FileError(path, "a PNG of " + std::to_string(r.width) + " x " + std::to_string(r.height) +
                              " pixels is too large");
  cv::Mat image(static_cast<int>(r.height), static_cast<int>(r.width), CV_8UC3);
  r.rows.resize(r.height);
  if (!read_pixels(r, image))
    throw FileError(path, "cannot decode the PNG (" + r.error + "; damaged or truncated?)");
  return image;
}

}  // namespace smoothbeta::vision
