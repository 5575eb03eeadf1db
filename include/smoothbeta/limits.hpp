// Limits on what the library reads, so that an input without end (/dev/zero, a pipe that
// never closes) or an image that declares far more pixels than its file holds (a
// "decompression bomb") is refused with a message that says the size and the limit, instead of
// growing until the machine's memory runs out. docs/RELIABILITY.md lists where each applies.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>

namespace smoothbeta {

struct InputLimits {
  // Bytes of one input file read whole: CSV, .npy, model files, views.json, pixel lists. For a
  // regular file the size is checked before reading; a pipe or device is read up to the limit.
  std::uint64_t max_file_bytes = std::uint64_t{4} << 30;
  // Pixels (width x height) an image may declare, checked from its header before it is
  // decoded. 100 megapixels is about a 12,000 x 8,000 photograph; what filtering one needs is
  // max_image_bytes' business (docs/RELIABILITY.md gives FilterBank::memory_for's figures).
  std::uint64_t max_image_pixels = 100'000'000;
  // Bytes that one image's features may take: the filter bank's responses and the planes it
  // filters through (FilterBank::compute), and an image pool's feature matrix (points x model
  // features x 8 bytes), each checked before it is allocated.
  std::uint64_t max_image_bytes = std::uint64_t{4} << 30;

  void validate() const;  // std::invalid_argument naming the field
};

// The limits every reader of the library applies: process-wide, {} until set. Set them before
// reading (the command line does, from --max-input-bytes, --max-pixels and --max-image-memory);
// setting them while another thread reads is a data race.
const InputLimits& input_limits();
void set_input_limits(const InputLimits& limits);

// What passing a limit throws where no file is named (an image in memory): the message says
// the size, the limit and the option. Limits passed by a file are FileError.
class LimitError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// "4.0 GiB (4294967296 bytes)": a size as messages about limits give it.
std::string size_text(std::uint64_t bytes);

}  // namespace smoothbeta
