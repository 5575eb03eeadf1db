// The table's surface and the object's mask (depth.hpp). Reading depth files is in
// depth_read.cpp, so that a program that segments without reading TIFF files (smoothbeta-image)
// does not link OpenCV's image codecs.
#include "smoothbeta/vision/depth.hpp"

#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "smoothbeta/error.hpp"

namespace smoothbeta::vision {
namespace {

constexpr double kTableFraction = 2.0 / 3.0;  // of min_height: a table pixel's |height|
constexpr double kColourMinBand = 0.03;       // the colour fit's smallest inlier band
constexpr int kColourDegree = 4;              // of the colour fit (depth.hpp says why)

bool is_depth(float value) { return value > 0.0f && std::isfinite(value); }

// A polynomial surface fitted robustly to an image: the code table_height and the table's
// colour share.
struct SurfaceFit {
  const char* what;  // for messages: what is fitted
  int degree;
  int iterations;
  double min_band;
  int step;
  int first_row;    // the first fit uses sampled rows from here down only
  bool seed_plane;  // start from the plane most samples lie near, not a least-squares fit
};

int coefficient_count(int degree) { return (degree + 1) * (degree + 2) / 2; }

// The monomials u^i v^j, i + j <= degree, by total degree.
void monomials(double u, double v, int degree, double* out) {
  double up[5] = {1.0}, vp[5] = {1.0};
  for (int k = 1; k <= degree; ++k) {
    up[k] = up[k - 1] * u;
    vp[k] = vp[k - 1] * v;
  }
  int n = 0;
  for (int total = 0; total <= degree; ++total)
    for (int j = 0; j <= total; ++j) out[n++] = up[total - j] * vp[j];
}

double normalised(int index, int size) { return static_cast<double>(index) / size - 0.5; }

struct Samples {
  Eigen::MatrixXd design;  // one row of monomials per sample
  Eigen::VectorXd value;
  std::vector<int> row;
};

// Every step-th pixel where `usable` is nonzero and the value finite.
Samples sample(const cv::Mat& values, const cv::Mat& usable, const SurfaceFit& fit) {
  std::vector<cv::Point> where;
  for (int r = 0; r < values.rows; r += fit.step)
    for (int c = 0; c < values.cols; c += fit.step)
      if (usable.at<uchar>(r, c) != 0 && std::isfinite(values.at<float>(r, c)))
        where.emplace_back(c, r);
  const int p = coefficient_count(fit.degree);
  Samples s{Eigen::MatrixXd(static_cast<Eigen::Index>(where.size()), p),
            Eigen::VectorXd(static_cast<Eigen::Index>(where.size())),
            {}};
  for (std::size_t i = 0; i < where.size(); ++i) {
    const auto n = static_cast<Eigen::Index>(i);
    Eigen::RowVectorXd terms(p);
    monomials(normalised(where[i].x, values.cols), normalised(where[i].y, values.rows), fit.degree,
              terms.data());
    s.design.row(n) = terms;
    s.value(n) = values.at<float>(where[i]);
    s.row.push_back(where[i].y);
  }
  return s;
}

// The fit's coefficients, or nothing when fewer inliers than coefficients are left.
std::optional<Eigen::VectorXd> least_squares(const Samples& s, const std::vector<char>& inlier) {
  const auto used = static_cast<Eigen::Index>(std::count(inlier.begin(), inlier.end(), 1));
  const Eigen::Index p = s.design.cols();
  if (used < p) return std::nullopt;
  Eigen::MatrixXd a(used, p);
  Eigen::VectorXd b(used);
  for (Eigen::Index i = 0, n = 0; i < s.value.size(); ++i)
    if (inlier[static_cast<std::size_t>(i)]) {
      a.row(n) = s.design.row(i);
      b(n++) = s.value(i);
    }
  return a.colPivHouseholderQr().solve(b);
}

// The band around the fit: max(min_band, 2.5 * median |residual| of the points it was fitted to).
double band(const Eigen::VectorXd& residual, const std::vector<char>& inlier, double min_band) {
  std::vector<double> r;
  for (Eigen::Index i = 0; i < residual.size(); ++i)
    if (inlier[static_cast<std::size_t>(i)]) r.push_back(std::abs(residual(i)));
  const auto middle = r.begin() + static_cast<std::ptrdiff_t>(r.size() / 2);
  std::nth_element(r.begin(), middle, r.end());
  return std::max(min_band, 2.5 * *middle);
}

cv::Mat evaluate(const Eigen::VectorXd& coefficients, cv::Size size, int degree) {
  cv::Mat surface(size, CV_32F);
  Eigen::RowVectorXd terms(coefficients.size());
  for (int r = 0; r < size.height; ++r)
    for (int c = 0; c < size.width; ++c) {
      monomials(normalised(c, size.width), normalised(r, size.height), degree, terms.data());
      surface.at<float>(r, c) = static_cast<float>(terms.dot(coefficients));
    }
  return surface;
}

// Of planes through three random samples from fit.first_row down, the one with the most of
// those samples within min_band: the samples it holds. A least-squares start is pulled toward
// a tall object or a second surface and may then settle between them; the table, the largest
// surface, is what most samples agree on. The seed is fixed, so a result is reproducible.
std::vector<char> plane_inliers(const Samples& s, const SurfaceFit& fit) {
  std::vector<Eigen::Index> lower;
  for (std::size_t i = 0; i < s.row.size(); ++i)
    if (s.row[i] >= fit.first_row) lower.push_back(static_cast<Eigen::Index>(i));
  std::vector<char> best(s.row.size(), 0);
  if (lower.size() < 3) return best;
  std::mt19937 gen(1);
  std::uniform_int_distribution<std::size_t> pick(0, lower.size() - 1);
  std::size_t best_count = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Eigen::Matrix3d a;
    Eigen::Vector3d b;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index i = lower[pick(gen)];
      a.row(k) = s.design.row(i).head<3>();  // 1, u, v: the monomials of degree 1
      b(k) = s.value(i);
    }
    const auto lu = a.fullPivLu();
    if (!lu.isInvertible()) continue;
    const Eigen::Vector3d plane = lu.solve(b);
    std::vector<char> inlier(s.row.size(), 0);
    std::size_t count = 0;
    for (const Eigen::Index i : lower)
      if (std::abs(s.design.row(i).head<3>().dot(plane) - s.value(i)) <= fit.min_band)
        inlier[static_cast<std::size_t>(i)] = 1, ++count;
    if (count > best_count) best.swap(inlier), best_count = count;
  }
  return best;
}

// The first fit on the sampled rows from fit.first_row down (or on those near the seed plane),
// each later one on the samples inside the band around the one before: the object and other
// surfaces drop out.
// Nothing when the first fit has fewer sample points than coefficients; a later round that
// would keep too few keeps the fit before it.
std::optional<cv::Mat> fit_surface(const cv::Mat& values, const cv::Mat& usable,
                                   const SurfaceFit& fit) {
  const Samples s = sample(values, usable, fit);
  std::vector<char> inlier(s.row.size());
  for (std::size_t i = 0; i < inlier.size(); ++i) inlier[i] = s.row[i] >= fit.first_row;
  if (fit.seed_plane) inlier = plane_inliers(s, fit);
  std::optional<Eigen::VectorXd> coefficients = least_squares(s, inlier);
  if (!coefficients) return std::nullopt;
  for (int round = 1; round < fit.iterations; ++round) {
    const Eigen::VectorXd residual = s.design * *coefficients - s.value;
    const double limit = band(residual, inlier, fit.min_band);
    for (std::size_t i = 0; i < inlier.size(); ++i)
      inlier[i] = std::abs(residual(static_cast<Eigen::Index>(i))) <= limit;
    const std::optional<Eigen::VectorXd> next = least_squares(s, inlier);
    if (!next) break;
    coefficients = next;
  }
  return evaluate(*coefficients, values.size(), fit.degree);
}

std::string too_few(const SurfaceFit& fit, const cv::Mat& values, const cv::Mat& usable) {
  return std::string(fit.what) + ": " + std::to_string(sample(values, usable, fit).row.size()) +
         " sample points for " + std::to_string(coefficient_count(fit.degree)) +
         " coefficients (degree " + std::to_string(fit.degree) + ", step " +
         std::to_string(fit.step) + ")";
}

cv::Mat depth_present(const cv::Mat& depth) {
  cv::Mat present(depth.size(), CV_8U);
  for (int r = 0; r < depth.rows; ++r)
    for (int c = 0; c < depth.cols; ++c) present.at<uchar>(r, c) = is_depth(depth.at<float>(r, c));
  return present;
}

// Per pixel, the Euclidean distance of its colour (in [0,1]) from the table's colour there.
// Nothing when the table has too few pixels to fit its colour.
std::optional<cv::Mat> colour_distance(const cv::Mat& bgr, const cv::Mat& table,
                                       const TableOptions& options, int first_row = 0) {
  cv::Mat unit;
  bgr.convertTo(unit, CV_32F, 1.0 / 255.0);
  std::vector<cv::Mat> channels;
  cv::split(unit, channels);
  const SurfaceFit fit{"the table's colour",
                       kColourDegree,
                       options.iterations,
                       kColourMinBand,
                       options.step,
                       first_row,
                       false};
  cv::Mat squared = cv::Mat::zeros(bgr.size(), CV_32F);
  for (const cv::Mat& channel : channels) {
    const std::optional<cv::Mat> surface = fit_surface(channel, table, fit);
    if (!surface) return std::nullopt;
    const cv::Mat difference = channel - *surface;
    squared += difference.mul(difference);
  }
  cv::Mat distance;
  cv::sqrt(squared, distance);
  return distance;
}

SurfaceFit table_fit(const cv::Mat& depth, const TableOptions& options) {
  return {"table_height",
          options.degree,
          options.iterations,
          options.min_band,
          options.step,
          depth.rows / 2,
          true};
}

// The table's height, or nothing when too few pixels have depth to fit it.
std::optional<cv::Mat> fitted_height(const cv::Mat& depth, const TableOptions& options) {
  const cv::Mat present = depth_present(depth);
  std::optional<cv::Mat> surface = fit_surface(depth, present, table_fit(depth, options));
  if (!surface) return std::nullopt;
  cv::Mat height = *surface - depth;
  height.setTo(0.0f, present == 0);
  return height;
}

cv::Mat candidates(const cv::Mat& height, const cv::Mat& present, const cv::Mat& colour,
                   const SegmentOptions& o) {
  cv::Mat out(height.size(), CV_8U);
  for (int r = 0; r < height.rows; ++r)
    for (int c = 0; c < height.cols; ++c) {
      const double h = height.at<float>(r, c);
      const bool coloured = colour.at<float>(r, c) > o.colour_distance;
      const bool in_range = h > -o.below && h < o.max_height;
      out.at<uchar>(r, c) =
          present.at<uchar>(r, c) ? in_range && (h > o.min_height || coloured) : coloured;
    }
  return out;
}

cv::Mat clean(const cv::Mat& mask) {
  const cv::Mat cross = cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(3, 3));
  cv::Mat out;
  cv::morphologyEx(mask, out, cv::MORPH_OPEN, cross, cv::Point(-1, -1), 1);
  cv::morphologyEx(out, out, cv::MORPH_CLOSE, cross, cv::Point(-1, -1), 2);
  return out;
}

bool touches_border(const cv::Mat& stats, int label, cv::Size size) {
  const int x = stats.at<int>(label, cv::CC_STAT_LEFT), y = stats.at<int>(label, cv::CC_STAT_TOP);
  return x == 0 || y == 0 || x + stats.at<int>(label, cv::CC_STAT_WIDTH) == size.width ||
         y + stats.at<int>(label, cv::CC_STAT_HEIGHT) == size.height;
}

// area * exp(-(d / s)^2), d from the centre of the component's bounding box to the image's.
double score(const cv::Mat& stats, int label, cv::Size size, double scale) {
  const auto stat = [&](int which) { return static_cast<double>(stats.at<int>(label, which)); };
  const double dx =
      stat(cv::CC_STAT_LEFT) + (stat(cv::CC_STAT_WIDTH) - 1) / 2 - (size.width - 1) / 2.0;
  const double dy =
      stat(cv::CC_STAT_TOP) + (stat(cv::CC_STAT_HEIGHT) - 1) / 2 - (size.height - 1) / 2.0;
  const double d2 = (dx * dx + dy * dy) / (scale * scale);
  return stat(cv::CC_STAT_AREA) * std::exp(-d2);
}

cv::Mat best_component(const cv::Mat& mask, const SegmentOptions& o) {
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 4, CV_32S);
  const double scale = o.centre_scale * std::hypot(mask.cols, mask.rows);
  int best = 0;
  double best_score = 0.0;
  for (int label = 1; label < count; ++label) {
    if (touches_border(stats, label, mask.size())) continue;
    if (stats.at<int>(label, cv::CC_STAT_AREA) < o.min_area) continue;
    const double s = score(stats, label, mask.size(), scale);
    if (best == 0 || s > best_score) best = label, best_score = s;
  }
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8U);
  if (best != 0) out.setTo(1, labels == best);
  return out;
}

// Without usable depth: colour alone, the table's colour fitted to every pixel from the lower
// half of the image down, as the table's depth would be. Too few pixels to fit it: no object.
cv::Mat segment_by_colour(const cv::Mat& bgr, const SegmentOptions& options) {
  const cv::Mat none = cv::Mat::zeros(bgr.size(), CV_8U);
  const cv::Mat every(bgr.size(), CV_8U, cv::Scalar(1));
  const std::optional<cv::Mat> colour = colour_distance(bgr, every, options.table, bgr.rows / 2);
  if (!colour) return none;
  return best_component(
      clean(candidates(cv::Mat::zeros(bgr.size(), CV_32F), none, *colour, options)), options);
}

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}

std::string value_text(double value) {
  std::ostringstream text;
  text << value;
  return text.str();
}

}  // namespace

void TableOptions::validate() const {
  require(degree >= 1 && degree <= 4,
          "TableOptions: degree must be 1 to 4, not " + std::to_string(degree));
  require(iterations >= 1,
          "TableOptions: iterations must be at least 1, not " + std::to_string(iterations));
  require(std::isfinite(min_band) && min_band > 0.0,
          "TableOptions: min_band must be positive and finite, not " + value_text(min_band));
  require(step >= 1, "TableOptions: step must be at least 1, not " + std::to_string(step));
}

void SegmentOptions::validate() const {
  table.validate();
  const auto positive = [](double x) { return std::isfinite(x) && x > 0.0; };
  require(positive(min_height),
          "SegmentOptions: min_height must be positive and finite, not " + value_text(min_height));
  require(std::isfinite(max_height) && max_height > min_height,
          "SegmentOptions: max_height (" + value_text(max_height) +
              ") must be finite and above min_height (" + value_text(min_height) + ")");
  require(std::isfinite(below) && below >= 0.0,
          "SegmentOptions: below must be finite and not negative, not " + value_text(below));
  require(positive(colour_distance),
          "SegmentOptions: colour_distance must be positive, not " + value_text(colour_distance));
  require(min_area >= 1,
          "SegmentOptions: min_area must be at least 1, not " + std::to_string(min_area));
  require(positive(centre_scale),
          "SegmentOptions: centre_scale must be positive, not " + value_text(centre_scale));
}

cv::Mat table_height(const cv::Mat& depth, const TableOptions& options) {
  options.validate();
  require(!depth.empty() && depth.type() == CV_32FC1,
          "table_height: expected a non-empty CV_32F depth image, not " +
              cv::typeToString(depth.type()) + " of " + std::to_string(depth.cols) + " x " +
              std::to_string(depth.rows));
  const std::optional<cv::Mat> height = fitted_height(depth, options);
  if (!height)
    throw std::invalid_argument(too_few(table_fit(depth, options), depth, depth_present(depth)));
  return *height;
}

cv::Mat segment_object(const cv::Mat& bgr, const cv::Mat& depth, const SegmentOptions& options) {
  options.validate();
  if (depth.empty()) {
    require(bgr.type() == CV_8UC3 && !bgr.empty(),
            "segment_object: expected a CV_8UC3 image, not " + cv::typeToString(bgr.type()));
    return segment_by_colour(bgr, options);
  }
  require(bgr.type() == CV_8UC3 && bgr.size() == depth.size(),
          "segment_object: expected a CV_8UC3 image the size of the depth (" +
              std::to_string(depth.cols) + " x " + std::to_string(depth.rows) + "), not " +
              cv::typeToString(bgr.type()) + " of " + std::to_string(bgr.cols) + " x " +
              std::to_string(bgr.rows));
  options.table.validate();
  const std::optional<cv::Mat> height = fitted_height(depth, options.table);
  if (!height) return segment_by_colour(bgr, options);  // too little depth to find the table
  const cv::Mat present = depth_present(depth);
  const cv::Mat table = (present != 0) & (cv::abs(*height) < kTableFraction * options.min_height);
  const std::optional<cv::Mat> colour = colour_distance(bgr, table, options.table);
  if (!colour) return cv::Mat::zeros(bgr.size(), CV_8U);
  return best_component(clean(candidates(*height, present, *colour, options)), options);
}

std::optional<cv::Point2d> mask_centroid(const cv::Mat& mask) {
  require(mask.type() == CV_8UC1,
          "mask_centroid: expected a CV_8U mask, not " + cv::typeToString(mask.type()));
  double rows = 0.0, cols = 0.0, count = 0.0;
  for (int r = 0; r < mask.rows; ++r)
    for (int c = 0; c < mask.cols; ++c)
      if (mask.at<uchar>(r, c) != 0) rows += r, cols += c, count += 1.0;
  if (count == 0.0) return std::nullopt;
  return cv::Point2d(cols / count, rows / count);
}

}  // namespace smoothbeta::vision
