// A session (session.hpp) asked about images and told about pixels: what `smoothbeta session
// ask --image` and `session tell --image --pixel` do, for C++ programs (a robot's controller,
// examples/robot_loop.cpp). Header-only, so that it needs no library beyond smoothbeta::session
// and smoothbeta::vision, which its user links anyway.
//
// The session's features must be descriptor-bank features (FilterBank().names() gives them
// all). Their standardisation is the session's; a session without one takes it from the first
// image an ask sees: the mean and sd of each feature over every pixel of that image, as
// `features --fit-standardize` and `fit --pixels` compute them, stored in the ask's transaction.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "smoothbeta/session.hpp"
#include "smoothbeta/vision/feature_scaler.hpp"
#include "smoothbeta/vision/filter_bank.hpp"
#include "smoothbeta/vision/image_pool.hpp"

namespace smoothbeta::vision {

// Every function here takes the image's depth too (CV_32F, its size; empty: none), which the
// features of the height and object channels need (filter_bank.hpp).

// The mean and sd of each named bank feature over every pixel of `image`.
inline Standardization fit_standardization(const cv::Mat& image,
                                           const std::vector<std::string>& names,
                                           const cv::Mat& depth = cv::Mat()) {
  FilterBankOptions options;
  options.features = names;
  const cv::Mat responses = FilterBank(options).compute_with_depth(image, depth);
  return FeatureScaler::fit(responses, names).standardization(names);
}

// Every named feature at one pixel, standardised: the pool of the one-pixel region with every
// feature active. A region samples the whole image's responses, and the pool scales them with
// the arithmetic of its columns, so these agree bit for bit with the columns of an image pool
// (and with `features --standardize`). std::invalid_argument outside the image.
inline VectorXd pixel_features(const cv::Mat& image, const std::vector<std::string>& names,
                               const Standardization& standardization, Pixel pixel,
                               const cv::Mat& depth = cv::Mat()) {
  if (pixel.row < 0 || pixel.col < 0 || pixel.row >= image.rows || pixel.col >= image.cols)
    throw std::invalid_argument("pixel (" + std::to_string(pixel.row) + ", " +
                                std::to_string(pixel.col) + ") is outside the " +
                                std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                                " image");
  ImagePoolOptions options;
  options.bank.roi = cv::Rect(pixel.col, pixel.row, 1, 1);
  const ImagePool pool(names, VectorXd::Ones(static_cast<Index>(names.size())), standardization,
                       options);
  return pool.compute_with_depth(image, depth).features.row(0).transpose();
}

struct ImageChoice {
  TrialId trial = 0;
  Pixel pixel;         // full-resolution
  double score = 0.0;  // the criterion's value when chosen
};

// Chooses and reserves `count` pixels of `image` (every options.bank.stride-th of the region
// options.bank.roi): the pool of the features of non-zero precision, built under the session's
// lock after a due relearning (Session::ask_built_pool); each reservation holds every feature
// of its pixel and where(pixel) as its `where` (JSON text). The standardisation is the
// session's, or fitted on this image and stored with the reservations when it has none.
// std::invalid_argument if count exceeds the candidates left.
// `workspace`, if given, holds the pool between calls: the pool has a column per session
// feature (those of zero precision hold 0), 92 MB for 151 features at a quarter of 640 x 480,
// which a loop asking image after image then allocates once.
inline std::vector<ImageChoice> ask_image(Session& session, const cv::Mat& image,
                                          const ImagePoolOptions& options, Index count,
                                          std::optional<double> lease_seconds,
                                          const std::function<std::string(Pixel)>& where,
                                          PixelPool* workspace = nullptr,
                                          const cv::Mat& depth = cv::Mat()) {
  const std::vector<std::string> names = session.model().feature_names();
  PixelPool own;
  PixelPool& pool = workspace != nullptr ? *workspace : own;
  Standardization standardization;
  const auto build = [&](const SmoothedBeta& model) -> const RowMatrix& {
    std::optional<Standardization> stored = session.standardization();
    if (!stored) {
      stored = fit_standardization(image, names, depth);
      session.set_standardization(*stored);  // in the ask's transaction
    }
    standardization = *stored;
    ImagePool(model, standardization, options).compute_with_depth(image, depth, pool);
    if (count > pool.size())
      throw std::invalid_argument("asked for " + std::to_string(count) +
                                  " pixels of an image pool of " + std::to_string(pool.size()));
    return pool.features;
  };
  AskHooks hooks;
  hooks.where = [&](Index i) { return where(pool.pixel(i)); };
  hooks.features = [&](Index i) {
    return pixel_features(image, names, standardization, pool.pixel(i), depth);
  };
  std::vector<ImageChoice> out;
  for (const Choice& c : session.ask_built_pool(build, count, lease_seconds, hooks))
    out.push_back(ImageChoice{c.trial, pool.pixel(c.index), c.score});
  return out;
}

// A trial made without asking at a pixel of `image`: its features standardised as the session
// says. std::invalid_argument if the session has no standardisation yet.
inline TellResult tell_pixel(Session& session, const cv::Mat& image, Pixel pixel, double successes,
                             double failures, const std::string& where = {},
                             const cv::Mat& depth = cv::Mat()) {
  const std::optional<Standardization> standardization = session.standardization();
  if (!standardization)
    throw std::invalid_argument(
        "the session has no standardisation yet, so the features at a pixel cannot be scaled");
  return session.tell(
      pixel_features(image, session.model().feature_names(), *standardization, pixel, depth),
      successes, failures, where);
}

}  // namespace smoothbeta::vision
