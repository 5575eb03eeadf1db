// read_image for smoothbeta-full: every format OpenCV's image codecs read (cli_image.hpp).
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "cli_image.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/vision/depth.hpp"
#include "smoothbeta/vision/image_read.hpp"

namespace smoothbeta::cli {
namespace {

// Decoders (libpng, libjpeg) print their complaints straight to the standard error, which
// would break the one-line error main() promises. While an image is decoded the standard error
// goes to a temporary file; finish() puts it back and returns what was written. Best effort:
// if the redirection cannot be set up, nothing is captured.
class StderrCapture {
 public:
  StderrCapture() {
    std::fflush(stderr);
    file_ = std::tmpfile();
    if (file_ == nullptr) return;
    saved_ = ::dup(STDERR_FILENO);
    if (saved_ >= 0 && ::dup2(::fileno(file_), STDERR_FILENO) >= 0) return;
    if (saved_ >= 0) ::close(saved_);
    saved_ = -1;
  }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;
  ~StderrCapture() { finish(); }

  std::string finish() {
    std::string text;
    if (saved_ >= 0) {
      std::fflush(stderr);
      ::dup2(saved_, STDERR_FILENO);
      ::close(saved_);
      saved_ = -1;
      std::rewind(file_);
      char chunk[4096];
      for (std::size_t got; (got = std::fread(chunk, 1, sizeof chunk, file_)) > 0;)
        text.append(chunk, got);
    }
    if (file_ != nullptr) std::fclose(file_);
    file_ = nullptr;
    return text;
  }

 private:
  std::FILE* file_ = nullptr;
  int saved_ = -1;
};

// The decoder's lines, joined into one.
std::string one_line(const std::string& text) {
  std::string out;
  std::size_t start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(start, end - start);
    if (line.find_first_not_of(" \t\r") != std::string::npos)
      out += (out.empty() ? "" : "; ") + line;
    start = end + 1;
  }
  return out;
}

}  // namespace

// cv::imread answers every failure with an empty image; look first, so the message can say
// whether the file is missing, unreadable, of an unknown format, or damaged.
cv::Mat read_image(const std::string& path) {
  check_image_file(path);
  if (!cv::haveImageReader(path))
    throw FileError(path, "not an image format OpenCV can read (PNG, JPEG, TIFF, BMP, ...)");
  StderrCapture capture;
  // The declared size against the pixel limit, then the decoding under it (image_read.hpp).
  const cv::Mat image = vision::imread_within_limits(path, cv::IMREAD_COLOR);
  const std::string complaints = capture.finish();
  if (image.empty()) {
    const std::string reason = one_line(complaints);
    throw FileError(path, "cannot decode the image (" +
                              (reason.empty() ? std::string("damaged or truncated?") : reason) +
                              ")");
  }
  // libjpeg takes a file that ends early, or data it cannot make sense of, as a warning and
  // fills the rest of the image with grey: features of a partly made-up image. These are
  // libjpeg's own warning texts (jerror.h: JWRN_JPEG_EOF, JWRN_HIT_MARKER, JWRN_EXTRANEOUS_DATA,
  // JWRN_MUST_RESYNC, ...); libpng's "damaged" cases are errors already.
  for (const char* damage : {"Premature end of JPEG file", "Corrupt JPEG data"})
    if (complaints.find(damage) != std::string::npos)
      throw FileError(path, "the image is damaged or truncated (" + one_line(complaints) + ")");
  std::cerr << complaints;  // warnings of a successful decode, e.g. about colour profiles
  return image;
}

cv::Mat read_depth_image(const std::string& path, const cv::Mat& image, const std::string& what) {
  check_image_file(path);
  const cv::Mat depth = vision::read_depth(path);
  if (depth.size() != image.size())
    throw FileError(path, what + ": the depth image is " + std::to_string(depth.cols) + " x " +
                              std::to_string(depth.rows) + " pixels, its colour image " +
                              std::to_string(image.cols) + " x " + std::to_string(image.rows));
  return depth;
}

}  // namespace smoothbeta::cli
