// Image sizes from headers (image_header.hpp). Only the first bytes of a file are read: a
// PNG's IHDR chunk, a BMP's info header, a PNM's text header, and a JPEG's markers up to its
// first frame header (SOFn), skipping the segments before it by their lengths.
#include "smoothbeta/vision/image_header.hpp"

#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <vector>

#include "smoothbeta/error.hpp"
#include "smoothbeta/limits.hpp"

namespace smoothbeta::vision {
namespace {

std::uint64_t big_endian(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v = v << 8 | p[i];
  return v;
}

std::uint64_t little_endian(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = v << 8 | p[i];
  return v;
}

std::optional<DeclaredSize> png_size(const std::vector<unsigned char>& h) {
  // Signature (8), then the IHDR chunk: length (4), "IHDR", width (4), height (4).
  if (h.size() < 24 || std::memcmp(h.data() + 12, "IHDR", 4) != 0) return std::nullopt;
  return DeclaredSize{big_endian(h.data() + 16, 4), big_endian(h.data() + 20, 4)};
}

std::optional<DeclaredSize> bmp_size(const std::vector<unsigned char>& h) {
  // File header (14), then the info header: its size (4), width and height (4 each, signed;
  // a negative height means top-down rows). The 12-byte OS/2 header has 2-byte sizes.
  if (h.size() < 26) return std::nullopt;
  const std::uint64_t info = little_endian(h.data() + 14, 4);
  if (info == 12)
    return DeclaredSize{little_endian(h.data() + 18, 2), little_endian(h.data() + 20, 2)};
  const auto as_signed = [](std::uint64_t v) {
    return static_cast<std::int32_t>(static_cast<std::uint32_t>(v));
  };
  const std::int64_t w = as_signed(little_endian(h.data() + 18, 4));
  const std::int64_t ht = as_signed(little_endian(h.data() + 22, 4));
  return DeclaredSize{static_cast<std::uint64_t>(w < 0 ? -w : w),
                      static_cast<std::uint64_t>(ht < 0 ? -ht : ht)};
}

std::optional<DeclaredSize> pnm_size(const std::vector<unsigned char>& h) {
  // "P1" to "P6", then width and height as decimal text. Read as OpenCV's PxM decoder reads
  // them (grfmt_pxm.cpp, ReadNumber), since it is OpenCV that allocates what they say: before a
  // number, whitespace and '#' comments (to a CR or LF) are skipped; a number ends at the first
  // byte that is not a digit, whatever it is, and that byte is consumed. "P6\n9999@99999" is
  // 9999 x 99999 pixels to OpenCV (found by fuzz_image), so it must be to this check too.
  std::size_t i = 2;
  std::uint64_t values[2] = {0, 0};
  for (std::uint64_t& value : values) {
    for (;;) {
      while (i < h.size() && std::isspace(h[i])) ++i;
      if (i < h.size() && h[i] == '#') {
        while (i < h.size() && h[i] != '\n' && h[i] != '\r') ++i;
        ++i;  // the CR or LF that ends the comment
        continue;
      }
      break;
    }
    if (i >= h.size() || !std::isdigit(h[i])) return std::nullopt;
    for (; i < h.size() && std::isdigit(h[i]); ++i) {
      if (value > (UINT64_MAX - 9) / 10) return std::nullopt;
      value = value * 10 + (h[i] - '0');
    }
    ++i;  // the byte that ended the number
  }
  return DeclaredSize{values[0], values[1]};
}

// The frame header of a JPEG: markers FF xx, each segment after SOI with a 2-byte length.
std::optional<DeclaredSize> jpeg_size(std::ifstream& in) {
  in.clear();
  in.seekg(2);
  for (int segments = 0; segments < 10000; ++segments) {
    int byte = in.get();
    if (byte != 0xff) return std::nullopt;
    while (byte == 0xff) byte = in.get();  // fill bytes
    if (byte == EOF) return std::nullopt;
    const int marker = byte;
    if (marker == 0xd8 || (marker >= 0xd0 && marker <= 0xd7) || marker == 0x01) continue;
    if (marker == 0xd9 || marker == 0xda) return std::nullopt;  // end, or scan data: no frame
    unsigned char length_bytes[2];
    if (!in.read(reinterpret_cast<char*>(length_bytes), 2)) return std::nullopt;
    const std::uint64_t length = big_endian(length_bytes, 2);
    if (length < 2) return std::nullopt;
    // SOF0-SOF15 except DHT (C4), JPG (C8) and DAC (CC): precision (1), height (2), width (2).
    if (marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc) {
      unsigned char frame[5];
      if (length < 7 || !in.read(reinterpret_cast<char*>(frame), 5)) return std::nullopt;
      return DeclaredSize{big_endian(frame + 3, 2), big_endian(frame + 1, 2)};
    }
    in.seekg(static_cast<std::streamoff>(length - 2), std::ios::cur);
    if (!in) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace

std::optional<DeclaredSize> declared_size(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, std::string("cannot open: ") + std::strerror(errno));
  std::vector<unsigned char> head(512);
  in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<std::size_t>(in.gcount()));
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (head.size() >= 8 && std::memcmp(head.data(), kPng, 8) == 0) return png_size(head);
  if (head.size() >= 3 && head[0] == 0xff && head[1] == 0xd8 && head[2] == 0xff)
    return jpeg_size(in);
  if (head.size() >= 2 && head[0] == 'B' && head[1] == 'M') return bmp_size(head);
  if (head.size() >= 3 && head[0] == 'P' && head[1] >= '1' && head[1] <= '6' &&
      std::isspace(head[2]))
    return pnm_size(head);
  return std::nullopt;
}

bool exceeds_pixel_limit(DeclaredSize size, std::uint64_t limit) {
  // width x height may not fit in 64 bits; compare without forming it.
  return size.width != 0 && size.height > limit / size.width;
}

std::string pixel_limit_message(DeclaredSize size, std::uint64_t limit) {
  return "the image declares " + std::to_string(size.width) + " x " + std::to_string(size.height) +
         " pixels, more than the limit of " + std::to_string(limit) +
         " pixels (InputLimits::max_image_pixels; --max-pixels)";
}

void check_image_pixels(const std::string& path, DeclaredSize size) {
  const std::uint64_t limit = input_limits().max_image_pixels;
  if (exceeds_pixel_limit(size, limit)) throw FileError(path, pixel_limit_message(size, limit));
}

void check_declared_size(const std::string& path) {
  if (const std::optional<DeclaredSize> size = declared_size(path)) check_image_pixels(path, *size);
}

}  // namespace smoothbeta::vision
