// The size an image file declares, read from its header without decoding it, so that an image
// whose header promises more pixels than the input limit allows (a "decompression bomb": a
// small file that decodes to gigabytes) is refused before a byte of it is decoded.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace smoothbeta::vision {

struct DeclaredSize {
  std::uint64_t width = 0;
  std::uint64_t height = 0;
};

// The width and height in the header of a PNG, JPEG, BMP or PNM (PBM, PGM, PPM) file; nothing
// for another format, or a header too damaged to say (the decoder then reports the damage).
// FileError if the file cannot be opened.
std::optional<DeclaredSize> declared_size(const std::string& path);

// Whether width x height passes `limit` (the product need not fit in 64 bits).
bool exceeds_pixel_limit(DeclaredSize size, std::uint64_t limit);
// "the image declares W x H pixels, more than the limit of N pixels (...; --max-pixels)": what
// every refusal by the pixel limit says.
std::string pixel_limit_message(DeclaredSize size, std::uint64_t limit);

// FileError naming the file, the size and the limit if width x height passes
// input_limits().max_image_pixels (limits.hpp).
void check_image_pixels(const std::string& path, DeclaredSize size);

// Both: the declared size, where the format is known, against the limit.
void check_declared_size(const std::string& path);

}  // namespace smoothbeta::vision
