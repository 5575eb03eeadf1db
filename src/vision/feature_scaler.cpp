#include "smoothbeta/vision/feature_scaler.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "smoothbeta/csv.hpp"
#include "smoothbeta/error.hpp"

namespace smoothbeta::vision {

FeatureScaler::FeatureScaler(std::vector<std::string> names, std::vector<double> mean,
                             std::vector<double> sd)
    : names_(std::move(names)), mean_(std::move(mean)), sd_(std::move(sd)) {
  if (mean_.size() != names_.size() || sd_.size() != names_.size())
    throw std::invalid_argument("FeatureScaler: names, mean and sd must have the same length");
  for (std::size_t c = 0; c < sd_.size(); ++c)
    if (!std::isfinite(mean_[c]) || !std::isfinite(sd_[c]) || sd_[c] < 0.0)
      throw std::invalid_argument("FeatureScaler: feature '" + names_[c] +
                                  "' has a non-finite mean or a bad standard deviation");
}

FeatureScaler FeatureScaler::fit(const cv::Mat& features, std::vector<std::string> names) {
  const int n = features.channels();
  if (features.depth() != CV_32F || features.empty())
    throw std::invalid_argument("FeatureScaler::fit: expected a non-empty float feature image");
  if (static_cast<int>(names.size()) != n)
    throw std::invalid_argument("FeatureScaler::fit: " + std::to_string(names.size()) +
                                " names for " + std::to_string(n) + " channels");
  // Sums in double, pixel by pixel in a fixed order: the same statistics on every run.
  std::vector<double> sum(static_cast<std::size_t>(n), 0.0), sq(static_cast<std::size_t>(n), 0.0);
  for (int y = 0; y < features.rows; ++y) {
    const float* row = features.ptr<float>(y);
    for (int x = 0; x < features.cols; ++x)
      for (int c = 0; c < n; ++c) {
        const double v = row[x * n + c];
        sum[static_cast<std::size_t>(c)] += v;
        sq[static_cast<std::size_t>(c)] += v * v;
      }
  }
  const double count = static_cast<double>(features.total());
  std::vector<double> mean(sum.size()), sd(sum.size());
  for (std::size_t c = 0; c < sum.size(); ++c) {
    mean[c] = sum[c] / count;
    sd[c] = std::sqrt(std::max(0.0, sq[c] / count - mean[c] * mean[c]));
  }
  return FeatureScaler(std::move(names), std::move(mean), std::move(sd));
}

void FeatureScaler::apply(cv::Mat& features) const {
  const int n = features.channels();
  if (features.depth() != CV_32F || n != static_cast<int>(names_.size()))
    throw std::invalid_argument("FeatureScaler::apply: expected " + std::to_string(names_.size()) +
                                " float channels, got " + std::to_string(n));
  std::vector<float> shift(static_cast<std::size_t>(n)), scale(static_cast<std::size_t>(n));
  for (std::size_t c = 0; c < names_.size(); ++c) {
    shift[c] = static_cast<float>(mean_[c]);
    scale[c] = sd_[c] > 0.0 ? static_cast<float>(1.0 / sd_[c]) : 1.0f;
  }
#pragma omp parallel for schedule(static)
  for (int y = 0; y < features.rows; ++y) {
    float* row = features.ptr<float>(y);
    for (int x = 0; x < features.cols; ++x)
      for (int c = 0; c < n; ++c)
        row[x * n + c] = (row[x * n + c] - shift[static_cast<std::size_t>(c)]) *
                         scale[static_cast<std::size_t>(c)];
  }
}

void FeatureScaler::save(const std::string& path) const {
  RowMatrix values(2, static_cast<Index>(names_.size()));
  for (std::size_t c = 0; c < names_.size(); ++c) {
    values(0, static_cast<Index>(c)) = mean_[c];
    values(1, static_cast<Index>(c)) = sd_[c];
  }
  write_csv(path, names_, values);
}

FeatureScaler FeatureScaler::load(const std::string& path) {
  const CsvTable table = read_csv(path);
  if (table.values.rows() != 2)
    throw FileError(path, "a feature scaling file has 2 rows (mean, sd), this one has " +
                              std::to_string(table.values.rows()));
  std::vector<double> mean, sd;
  for (Index c = 0; c < table.values.cols(); ++c) {
    mean.push_back(table.values(0, c));
    sd.push_back(table.values(1, c));
  }
  try {
    return FeatureScaler(table.header, std::move(mean), std::move(sd));
  } catch (const std::invalid_argument& e) {
    throw FileError(path, e.what());
  }
}

}  // namespace smoothbeta::vision
