// smoothbeta features: an image -> the descriptor bank's responses at every (stride-th) pixel,
// as an .npy array (H', W', 151) that numpy.load reads directly (paper Sec. 5.2).
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <stdexcept>
#include <vector>

#include "cli_common.hpp"
#include "cli_image.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/vision/feature_scaler.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::cli {
namespace {

void run(const FeaturesArgs& args) {
  vision::FilterBankOptions options;
  options.stride = static_cast<int>(parse_integer_option("--stride", args.stride, kStrideBounds));
  if (args.roi_given) options.roi = parse_roi(args.roi);
  const bool describe = !args.image.empty() || !args.out.empty();
  if (!describe && !args.names)
    throw std::invalid_argument("--image and --out are required (unless --names is given)");
  if (describe) {
    if (args.image.empty()) throw std::invalid_argument("--image is required with --out");
    if (args.out.empty()) throw std::invalid_argument("--out is required with --image");
    check_output_path("--out", args.out,
                      {{"--image", args.image},
                       {"--standardize", args.standardize},
                       {"--fit-standardize", args.fit_standardize}});
  }
  if (!args.standardize.empty() && !args.fit_standardize.empty())
    throw std::invalid_argument("--standardize and --fit-standardize exclude each other");
  if (!describe && (!args.standardize.empty() || !args.fit_standardize.empty()))
    throw std::invalid_argument("--standardize and --fit-standardize need --image and --out");
  if (!args.fit_standardize.empty()) {
    check_output_path("--fit-standardize", args.fit_standardize, {{"--image", args.image}});
    check_distinct_outputs({"--out", args.out}, {"--fit-standardize", args.fit_standardize});
  }
  const vision::FilterBank bank(options);
  // Read before any work, so that a bad file costs nothing.
  std::optional<vision::FeatureScaler> scaler;
  if (!args.standardize.empty()) {
    scaler = vision::FeatureScaler::load(args.standardize);
    if (scaler->names() != bank.names())
      throw FileError(args.standardize, "its features are not those of the bank (" +
                                            std::to_string(scaler->names().size()) + " names)");
  }

  // The features are computed and written before anything is printed, so a failure leaves
  // neither an output file nor partial output.
  cv::Mat features;
  if (describe) {
    const cv::Mat image = read_image(args.image);
    if (args.roi_given) check_roi(options.roi, args.roi, image, args.image);
    features = bank.compute(image);
    // write_npy takes the bytes as they are: make sure they are what the header will say.
    if (features.depth() != CV_32F || features.channels() != bank.size())
      throw std::logic_error("FilterBank::compute returned an unexpected matrix type");
    if (!features.isContinuous()) features = features.clone();
    // The features and the standardisation learned here change together or not at all: a
    // failure writing either leaves both files as they were (AtomicFiles).
    if (!args.fit_standardize.empty()) scaler = vision::FeatureScaler::fit(features, bank.names());
    if (scaler) scaler->apply(features);
    AtomicFiles outputs;
    outputs.add(args.out,
                npy_bytes(features.ptr<float>(), {static_cast<std::size_t>(features.rows),
                                                  static_cast<std::size_t>(features.cols),
                                                  static_cast<std::size_t>(features.channels())}));
    if (!args.fit_standardize.empty()) outputs.add(args.fit_standardize, scaler->csv());
    outputs.commit();
  }
  if (args.names)
    for (const std::string& name : bank.names()) std::cout << name << "\n";
  if (describe)
    std::cout << "wrote " << features.rows << " x " << features.cols << " x " << features.channels()
              << " features of " << args.image << " to " << args.out << "\n";
}

}  // namespace

CLI::App* add_features_command(CLI::App& app, FeaturesArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "features", "Visual descriptors (151 filter responses) at every pixel of an image");
  cmd->footer(
      "The output is an .npy array of float32 with shape (H', W', 151), H' = ceil(H / stride) "
      "and W' = ceil(W / stride) of the region of interest: numpy.load(FEATS)[r, c] is the "
      "descriptor of pixel (x + c * stride, y + r * stride), (x, y) the corner of --roi. The "
      "filters see the whole image around the region, not the region alone. --names prints "
      "the 151 feature names in that order, one per line; --image and --out are then "
      "optional.");
  cmd->add_option("--image", args.image, "image to describe (any format OpenCV reads)")
      ->type_name("IMG");
  cmd->add_option("--out", args.out, ".npy file to write")->type_name("FEATS.npy");
  cmd->add_option("--stride", args.stride, "keep every K-th row and column" + kStrideBounds.help())
      ->capture_default_str()
      ->type_name("K");
  cmd->add_option("--roi", args.roi, "region of interest (default: the whole image)")
      ->type_name("x,y,w,h")
      ->each([&args](const std::string&) { args.roi_given = true; });
  cmd->add_flag("--names", args.names, "print the feature names, one per line");
  cmd->add_option("--standardize", args.standardize,
                  "standardise each feature with the mean and sd saved in this file")
      ->type_name("SCALING.csv");
  cmd->add_option("--fit-standardize", args.fit_standardize,
                  "learn each feature's mean and sd on this image, save them to this file "
                  "(for --standardize on other images) and standardise")
      ->type_name("SCALING.csv");
  return cmd;
}

void run_features(const FeaturesArgs& args) {
  try {
    run(args);
  } catch (const cv::Exception& e) {
    throw std::runtime_error(opencv_message(e, args.image));
  }
}

}  // namespace smoothbeta::cli
