#include "smoothbeta/vision/feature_scaler.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "smoothbeta/atomic_file.hpp"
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

void FeatureStatistics::add(const cv::Mat& features) {
  const int n = features.channels();
  if (features.depth() != CV_32F || features.empty())
    throw std::invalid_argument("FeatureScaler::fit: expected a non-empty float feature image");
  if (count_ > 0.0 && static_cast<std::size_t>(n) != sum_.size())
    throw std::invalid_argument("FeatureStatistics::add: " + std::to_string(n) +
                                " channels after images of " + std::to_string(sum_.size()));
  sum_.resize(static_cast<std::size_t>(n), 0.0);
  sq_.resize(static_cast<std::size_t>(n), 0.0);
  // Sums in double, pixel by pixel in a fixed order: the same statistics on every run.
  for (int y = 0; y < features.rows; ++y) {
    const float* row = features.ptr<float>(y);
    for (int x = 0; x < features.cols; ++x)
      for (int c = 0; c < n; ++c) {
        const double v = row[x * n + c];
        sum_[static_cast<std::size_t>(c)] += v;
        sq_[static_cast<std::size_t>(c)] += v * v;
      }
  }
  count_ += static_cast<double>(features.total());
}

void FeatureStatistics::add(const FeatureStatistics& other) {
  if (other.count_ == 0.0) return;
  if (count_ == 0.0) {
    *this = other;
    return;
  }
  if (other.sum_.size() != sum_.size())
    throw std::invalid_argument("FeatureStatistics: " + std::to_string(other.sum_.size()) +
                                " channels added to " + std::to_string(sum_.size()));
  for (std::size_t c = 0; c < sum_.size(); ++c) {
    sum_[c] += other.sum_[c];
    sq_[c] += other.sq_[c];
  }
  count_ += other.count_;
}

FeatureScaler FeatureStatistics::scaler(std::vector<std::string> names) const {
  if (count_ == 0.0) throw std::invalid_argument("FeatureStatistics: no features were added");
  if (names.size() != sum_.size())
    throw std::invalid_argument("FeatureScaler::fit: " + std::to_string(names.size()) +
                                " names for " + std::to_string(sum_.size()) + " channels");
  std::vector<double> mean(sum_.size()), sd(sum_.size());
  for (std::size_t c = 0; c < sum_.size(); ++c) {
    mean[c] = sum_[c] / count_;
    sd[c] = std::sqrt(std::max(0.0, sq_[c] / count_ - mean[c] * mean[c]));
  }
  return FeatureScaler(std::move(names), std::move(mean), std::move(sd));
}

FeatureScaler FeatureScaler::fit(const cv::Mat& features, std::vector<std::string> names) {
  if (static_cast<int>(names.size()) != features.channels() && features.depth() == CV_32F &&
      !features.empty())
    throw std::invalid_argument("FeatureScaler::fit: " + std::to_string(names.size()) +
                                " names for " + std::to_string(features.channels()) +
                                " channels");
  FeatureStatistics statistics;
  statistics.add(features);
  return statistics.scaler(std::move(names));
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

std::string FeatureScaler::csv() const {
  RowMatrix values(2, static_cast<Index>(names_.size()));
  for (std::size_t c = 0; c < names_.size(); ++c) {
    values(0, static_cast<Index>(c)) = mean_[c];
    values(1, static_cast<Index>(c)) = sd_[c];
  }
  return csv_text(names_, values);
}

void FeatureScaler::save(const std::string& path) const { write_file_atomic(path, csv()); }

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

Standardization FeatureScaler::standardization(const std::vector<std::string>& names) const {
  std::map<std::string, std::size_t> column;
  for (std::size_t c = 0; c < names_.size(); ++c) column.emplace(names_[c], c);
  Standardization out;
  out.mean.resize(static_cast<Index>(names.size()));
  out.sd.resize(static_cast<Index>(names.size()));
  std::string missing;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const auto found = column.find(names[k]);
    if (found == column.end()) {
      missing += (missing.empty() ? "'" : ", '") + names[k] + "'";
      continue;
    }
    out.mean(static_cast<Index>(k)) = mean_[found->second];
    out.sd(static_cast<Index>(k)) = sd_[found->second];
  }
  if (!missing.empty())
    throw std::invalid_argument("FeatureScaler: no statistics for the features " + missing);
  return out;
}

FeatureScaler FeatureScaler::from_standardization(const Standardization& standardization,
                                                  std::vector<std::string> names) {
  if (standardization.empty())
    throw std::invalid_argument("FeatureScaler: the standardisation is empty");
  standardization.validate(static_cast<Index>(names.size()));
  const VectorXd& m = standardization.mean;
  const VectorXd& s = standardization.sd;
  return FeatureScaler(std::move(names), std::vector<double>(m.data(), m.data() + m.size()),
                       std::vector<double>(s.data(), s.data() + s.size()));
}

}  // namespace smoothbeta::vision
