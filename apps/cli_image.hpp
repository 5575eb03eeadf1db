// The command line's images: reading them (with the decoders' complaints on one line), the
// --roi syntax, and an image turned into a pool for a model (vision/image_pool.hpp), shared by
// features, predict, score, select and fit. smoothbeta-image and smoothbeta-full link this
// (cli_heavy.hpp); what the light program needs of images (the options, their syntax) is in
// cli_pool.hpp.
#pragma once

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <string>

#include "cli_common.hpp"
#include "cli_pool.hpp"
#include "smoothbeta/model_file.hpp"
#include "smoothbeta/vision/image_pool.hpp"

namespace smoothbeta::cli {

using vision::Pixel;

// "x,y,w,h": four integers, corner >= 0, size >= 1 (std::invalid_argument naming --roi).
cv::Rect parse_roi(const std::string& text);
// The region must lie inside the image; otherwise say which side sticks out.
void check_roi(const cv::Rect& roi, const std::string& text, const cv::Mat& image,
               const std::string& path);
// FileError if the path is a folder or cannot be opened for reading.
void check_image_file(const std::string& path);
// An 8-bit BGR image; FileError saying whether the file is missing, unreadable, of an unknown
// format or damaged. Each program has its own: smoothbeta-full decodes every format OpenCV's
// codecs read (cli_image_read.cpp); smoothbeta-image decodes plain PNG with libpng and hands
// the command over to smoothbeta-full for any other image (cli_image_read_png.cpp), so a
// command must read its images before it writes anything.
cv::Mat read_image(const std::string& path);
// A depth image (vision::read_depth) of the colour image `image`'s size, read from `path`
// (`what` names the option or column in errors).
cv::Mat read_depth_image(const std::string& path, const cv::Mat& image, const std::string& what);
// A cv::Exception as one line naming the image.
std::string opencv_message(const cv::Exception& e, const std::string& path);

// The pool options of --stride and --roi, checked before any file is read.
vision::ImagePoolOptions image_pool_options(const ImageArgs& args);

// An image as the pool of a model: its standardisation from --standardize if given, else the
// model file's, else none (raw responses: the model was fitted on raw features).
// `image` and `depth`, if given, receive the image and the --depth image read (empty without).
vision::PixelPool image_pool(const ImageArgs& args, const vision::ImagePoolOptions& options,
                             const SmoothedBeta& model, const ModelMetadata& metadata,
                             cv::Mat* image = nullptr, cv::Mat* depth = nullptr);

}  // namespace smoothbeta::cli
