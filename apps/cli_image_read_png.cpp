// read_image for smoothbeta-image (cli_heavy.hpp): plain PNG through libpng (vision/png.hpp),
// without OpenCV's image codecs and their 140 libraries; any other image, and a PNG of a kind
// only OpenCV converts (16-bit samples, a transparent colour), is smoothbeta-full's, which runs
// the command again from the start.
#include <string>

#include "cli_image.hpp"
#include "full_binary.hpp"
#include "smoothbeta/vision/png.hpp"

namespace smoothbeta::cli {

cv::Mat read_image(const std::string& path) {
  check_image_file(path);
  if (!vision::png_is_plain(path)) run_full_binary();
  return vision::read_png(path);
}

// Depth comes as TIFF or .npy, both smoothbeta-full's (the TIFF needs OpenCV's codecs).
cv::Mat read_depth_image(const std::string&, const cv::Mat&, const std::string&) {
  run_full_binary();
}

}  // namespace smoothbeta::cli
