// The command line's images (cli_image.hpp): reading, regions, pools for a model.
#include "cli_image.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <vector>

#include "cli_heavy.hpp"
#include "smoothbeta/error.hpp"

namespace smoothbeta::cli {

// "x,y,w,h": exactly four integers, the corner non-negative and the size positive. Whether it
// fits in the image is checked once the image is read.
cv::Rect parse_roi(const std::string& text) {
  const std::array<int, 4> v = parse_roi_numbers(text);
  return {v[0], v[1], v[2], v[3]};
}

// The region must lie inside the image; otherwise say which side sticks out.
void check_roi(const cv::Rect& roi, const std::string& text, const cv::Mat& image,
               const std::string& path) {
  const std::string where = "--roi " + text + " does not fit in " + path + " (" +
                            std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                            " pixels): ";
  // In 64 bits: x + w may overflow an int.
  if (static_cast<std::int64_t>(roi.x) + roi.width > image.cols)
    throw std::invalid_argument(
        where + "x + w = " + std::to_string(static_cast<std::int64_t>(roi.x) + roi.width) +
        " > width " + std::to_string(image.cols));
  if (static_cast<std::int64_t>(roi.y) + roi.height > image.rows)
    throw std::invalid_argument(
        where + "y + h = " + std::to_string(static_cast<std::int64_t>(roi.y) + roi.height) +
        " > height " + std::to_string(image.rows));
}

// cv::Exception's what() spans several lines and names OpenCV's own source file; the user
// needs the reason and the image, on the one line main() prints.
std::string opencv_message(const cv::Exception& e, const std::string& path) {
  std::string reason = e.err.empty() ? std::string(e.what()) : e.err;
  std::replace(reason.begin(), reason.end(), '\n', ' ');
  return (path.empty() ? "" : path + ": ") + "OpenCV failed" +
         (e.func.empty() ? "" : " in " + e.func) + ": " + reason;
}

vision::ImagePoolOptions image_pool_options(const ImageArgs& args) {
  check_image_options(args);
  vision::ImagePoolOptions options;
  options.bank.stride =
      static_cast<int>(parse_integer_option("--stride", args.stride, kStrideBounds));
  if (args.roi_given) options.bank.roi = parse_roi(args.roi);
  return options;
}

vision::PixelPool image_pool(const ImageArgs& args, const vision::ImagePoolOptions& options,
                             const SmoothedBeta& model, const ModelMetadata& metadata,
                             cv::Mat* image_out, cv::Mat* depth_out) {
  Standardization standardization = metadata.standardization;
  if (!args.standardize.empty()) {
    const vision::FeatureScaler scaler = vision::FeatureScaler::load(args.standardize);
    try {
      standardization = scaler.standardization(model.feature_names());
    } catch (const std::invalid_argument& e) {
      throw FileError(args.standardize, e.what());
    }
  }
  const vision::ImagePool pool(model, standardization, options);  // checks the names first
  if (pool.needs_depth() && args.depth.empty())
    throw std::invalid_argument(
        "the model reads height: or object: features, which need the "
        "image's depth: give --depth");
  const cv::Mat image = read_image(args.image);
  if (args.roi_given) check_roi(options.bank.roi, args.roi, image, args.image);
  if (image_out != nullptr) *image_out = image;
  const cv::Mat depth =
      args.depth.empty() ? cv::Mat() : read_depth_image(args.depth, image, "--depth");
  if (depth_out != nullptr) *depth_out = depth;
  try {
    return pool.compute_with_depth(image, depth);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(opencv_message(e, args.image));
  }
}

ImageRows image_pool_rows(const ImageArgs& args, const SmoothedBeta& model,
                          const ModelMetadata& metadata) {
  vision::PixelPool pool = image_pool(args, image_pool_options(args), model, metadata);
  ImageRows out;
  out.grid = ImageGrid{pool.grid_rows, pool.grid_cols, pool.stride, pool.roi.y, pool.roi.x};
  out.pool = std::move(pool.features);
  return out;
}

}  // namespace smoothbeta::cli
