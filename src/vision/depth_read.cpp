// Reading depth files (depth.hpp: read_depth), apart from the rest of depth.cpp because it
// needs OpenCV's image codecs for TIFF.
#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>

#include "smoothbeta/error.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/vision/depth.hpp"
#include "smoothbeta/vision/image_read.hpp"

namespace smoothbeta::vision {
namespace {

constexpr float kMissing = std::numeric_limits<float>::quiet_NaN();
bool is_depth(float value) { return value > 0.0f && std::isfinite(value); }

// Depth cameras write NaN, 0 or infinity where they saw nothing: one convention, NaN.
void mark_missing(cv::Mat& depth) {
  depth.forEach<float>([](float& value, const int*) {
    if (!is_depth(value)) value = kMissing;
  });
}

bool ends_with_npy(const std::string& path) {
  if (path.size() < 4) return false;
  std::string tail = path.substr(path.size() - 4);
  for (char& c : tail) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return tail == ".npy";
}

cv::Mat read_npy_depth(const std::string& path) {
  const NpyArray array = read_npy(path);
  if (array.shape.size() != 2)
    throw FileError(path, "a depth image must be a 2-D array; this one has " +
                              std::to_string(array.shape.size()) + " dimensions");
  if (array.values.empty())
    throw FileError(path, "the depth image holds no pixels (" + std::to_string(array.shape[0]) +
                              " x " + std::to_string(array.shape[1]) + ")");
  if (std::max(array.shape[0], array.shape[1]) > static_cast<std::size_t>(INT_MAX))
    throw FileError(path, "a side of " + std::to_string(std::max(array.shape[0], array.shape[1])) +
                              " pixels is more than an image can hold");
  const cv::Mat values(static_cast<int>(array.shape[0]), static_cast<int>(array.shape[1]), CV_64F,
                       const_cast<double*>(array.values.data()));
  cv::Mat depth;
  values.convertTo(depth, CV_32F);
  return depth;
}

cv::Mat read_image_depth(const std::string& path) {
  cv::Mat image = imread_within_limits(path, cv::IMREAD_UNCHANGED);
  if (image.empty()) throw FileError(path, "cannot be read as an image (missing or damaged?)");
  if (image.channels() != 1)
    throw FileError(
        path, "a depth image has one channel; this one has " + std::to_string(image.channels()));
  if (image.depth() != CV_32F && image.depth() != CV_64F)
    throw FileError(path, "a depth image holds float32 or float64 values; this one holds " +
                              cv::typeToString(image.type()));
  if (image.depth() == CV_64F) image.convertTo(image, CV_32F);
  return image;
}

}  // namespace

cv::Mat read_depth(const std::string& path) {
  cv::Mat depth = ends_with_npy(path) ? read_npy_depth(path) : read_image_depth(path);
  if (depth.empty()) throw FileError(path, "the depth image holds no pixels");
  mark_missing(depth);
  return depth;
}

}  // namespace smoothbeta::vision
