// Per-feature standardisation of descriptor-bank responses (issue 4, item 2): the statistics are
// learned on one set of images and reused on others, so training and test images are scaled
// the same way (the model's precisions then mean the same thing on both).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace smoothbeta::vision {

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
  static FeatureScaler load(const std::string& path);  // FileError if malformed

  const std::vector<std::string>& names() const noexcept { return names_; }
  const std::vector<double>& mean() const noexcept { return mean_; }
  const std::vector<double>& sd() const noexcept { return sd_; }

 private:
  std::vector<std::string> names_;
  std::vector<double> mean_, sd_;
};

}  // namespace smoothbeta::vision
