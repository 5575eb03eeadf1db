// The image path of the command line: the header check against the pixel limit, then the
// decoders, as `features --image` and `score --image` run them (apps/cli_image_read.cpp: every
// format OpenCV reads, a truncated JPEG refused), and the libpng reader of smoothbeta-image.
#include "../apps/cli_image.hpp"
#include "fuzz_util.hpp"
#include "smoothbeta/vision/image_header.hpp"
#include "smoothbeta/vision/png.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace smoothbeta;
  static const bool limited = (fuzz::use_small_limits(), true);
  (void)limited;
  const std::string path = fuzz::write_input("image", data, size);
  fuzz::expect_own_errors([&] {
    const cv::Mat image = cli::read_image(path);
    if (image.type() != CV_8UC3 || image.empty()) __builtin_trap();
  });
  fuzz::expect_own_errors([&] {
    if (!vision::png_is_plain(path)) return;
    const cv::Mat image = vision::read_png(path);
    if (image.type() != CV_8UC3 || image.empty()) __builtin_trap();
  });
  return 0;
}
