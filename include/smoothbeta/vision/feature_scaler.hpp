// Per-feature standardisation of descriptor-bank responses (issue 4, item 2): the statistics are
// learned on one set of images and reused on others, so training and test images are scaled
// the same way (the model's precisions then mean the same thing on both).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "smoothbeta/model_file.hpp"  // Standardization

namespace smoothbeta::vision {

class FeatureScaler;

// Running sums of every channel of feature images (CV_32FC(n)), in double, pixel by pixel in a
// fixed order: the statistics of several images without keeping them all (fit from trials on
// many images). One image added gives exactly FeatureScaler::fit of it.
class FeatureStatistics {
 public:
  void add(const cv::Mat& features);  // std::invalid_argument: not float, or channels differ
  // Another's pixels as well: the statistics of a set of images from each image's own, as a
  // cross-validation fold needs (std::invalid_argument if the channels differ).
  void add(const FeatureStatistics& other);
  double count() const noexcept { return count_; }
  // std::invalid_argument if nothing was added or the names do not match the channels.
  FeatureScaler scaler(std::vector<std::string> names) const;

 private:
  std::vector<double> sum_, sq_;
  double count_ = 0.0;
};

class FeatureScaler {
 public:
  FeatureScaler() = default;
  FeatureScaler(std::vector<std::string> names, std::vector<double> mean, std::vector<double> sd);

  // Mean and standard deviation of every channel of `features` (CV_32FC(n)) over all pixels.
  static FeatureScaler fit(const cv::Mat& features, std::vector<std::string> names);

  // features <- (features - mean) / sd channel by channel, in place; a channel with sd 0 is
  // only centred. std::invalid_argument if the channel count differs.
  void apply(cv::Mat& features) const;

  // A CSV file with the feature names as header and two rows, mean and sd (written atomically).
  void save(const std::string& path) const;
  // The CSV text save writes (for several files written as one, AtomicFiles).
  std::string csv() const;
  static FeatureScaler load(const std::string& path);  // FileError if malformed

  // To and from the model file's form (a mean and sd per model feature, no names): the
  // statistics of `names` (a model's features, in its order) taken from this scaler by name,
  // std::invalid_argument naming those it lacks; and the scaler of a model's standardisation
  // (std::invalid_argument if the sizes differ or it is empty).
  Standardization standardization(const std::vector<std::string>& names) const;
  static FeatureScaler from_standardization(const Standardization& standardization,
                                            std::vector<std::string> names);

  const std::vector<std::string>& names() const noexcept { return names_; }
  const std::vector<double>& mean() const noexcept { return mean_; }
  const std::vector<double>& sd() const noexcept { return sd_; }

 private:
  std::vector<std::string> names_;
  std::vector<double> mean_, sd_;
};

}  // namespace smoothbeta::vision
