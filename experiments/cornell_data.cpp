#include "cornell_data.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "smoothbeta/error.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::experiments {

namespace fs = std::filesystem;

cv::Point2d GraspRectangle::centre() const {
  cv::Point2d sum(0.0, 0.0);
  for (const cv::Point2d& c : corners) sum += c;
  return sum * 0.25;
}

double GraspRectangle::angle_deg() const {
  const cv::Point2d plate = corners[1] - corners[0];
  // -dy: rows grow downward, so a counter-clockwise angle on screen has the opposite sign.
  constexpr double kDegrees = 180.0 / 3.14159265358979323846;
  double a = std::atan2(-plate.y, plate.x) * kDegrees + 90.0;
  a = std::fmod(a, 180.0);
  if (a < 0.0) a += 180.0;
  return a >= 180.0 ? 0.0 : a;  // -tiny + 180 rounds to 180
}

bool GraspRectangle::contains(const cv::Point2d& p) const {
  // Inside a convex polygon, p is on the same side of every edge. The side is measured as a
  // distance so that "on the edge" has a tolerance in pixels, whatever the rectangle's size.
  constexpr double kTolerance = 1e-9;
  bool left = false, right = false;
  for (int i = 0; i < 4; ++i) {
    const cv::Point2d a = corners[i], b = corners[(i + 1) % 4];
    const double length = std::hypot(b.x - a.x, b.y - a.y);
    if (length == 0.0) continue;
    const double side = ((b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x)) / length;
    if (side > kTolerance) left = true;
    if (side < -kTolerance) right = true;
  }
  return !(left && right);
}

namespace {

// The rectangles of one cpos/cneg file into `out`; returns how many were dropped for NaN.
int read_rectangles(const fs::path& path, std::vector<GraspRectangle>& out) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return 0;  // no file: no rectangles of this kind
  std::ifstream in(path);
  if (!in) throw FileError(path.string(), "cannot open");
  const std::string name = path.string();

  int skipped = 0;
  GraspRectangle rect;
  bool has_nan = false;
  int corner = 0;
  std::size_t first_line = 0;  // where the rectangle being read began
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    std::istringstream tokens(line);
    std::vector<std::string> words;
    for (std::string w; tokens >> w;) words.push_back(w);
    if (words.empty()) continue;
    if (words.size() != 2)
      throw FileError(name, "expected two numbers \"x y\", got \"" + line + "\"", number);
    double xy[2];
    for (int k = 0; k < 2; ++k) {
      const std::string& w = words[k];
      const auto [end, err] = std::from_chars(w.data(), w.data() + w.size(), xy[k]);
      if (err == std::errc::invalid_argument || end != w.data() + w.size())
        throw FileError(name, "\"" + w + "\" is not a number", number);
      if (err == std::errc::result_out_of_range || std::isinf(xy[k]))
        throw FileError(name, "\"" + w + "\" is not finite", number);
    }
    if (corner == 0) first_line = number;
    has_nan = has_nan || std::isnan(xy[0]) || std::isnan(xy[1]);
    rect.corners[corner] = {xy[0], xy[1]};
    if (++corner == 4) {
      if (has_nan)
        ++skipped;
      else
        out.push_back(rect);
      corner = 0;
      has_nan = false;
    }
  }
  if (in.bad()) throw FileError(name, "read error");
  if (corner != 0)
    throw FileError(name,
                    "the rectangle starting here has " + std::to_string(corner) +
                        " corners, not 4 (the corner lines are not a multiple of 4)",
                    first_line);
  return skipped;
}

// The id of a colour image's name pcdNNNNr.png, or -1 for any other name.
int colour_id(const std::string& name, std::string& digits) {
  const std::string prefix = "pcd", suffix = "r.png";
  if (name.size() <= prefix.size() + suffix.size() || name.compare(0, 3, prefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return -1;
  digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  if (digits.size() > 9 ||
      !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return -1;
  return std::stoi(digits);
}

}  // namespace

std::vector<CornellImage> read_cornell_folder(const std::string& folder, int first, int last) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw FileError(folder, "not a folder");
  std::vector<CornellImage> images;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    std::string digits;
    const int id = colour_id(entry.path().filename().string(), digits);
    if (id < 0 || id < first || id > last) continue;
    const fs::path base = fs::path(folder) / ("pcd" + digits);
    CornellImage image;
    image.id = id;
    image.colour_path = entry.path().string();
    image.depth_path = base.string() + "d.tiff";
    if (!fs::exists(image.depth_path, ec))
      throw FileError(image.depth_path, "missing: the depth image of " + image.colour_path);
    image.skipped = read_rectangles(base.string() + "cpos.txt", image.positive) +
                    read_rectangles(base.string() + "cneg.txt", image.negative);
    images.push_back(std::move(image));
  }
  std::sort(images.begin(), images.end(),
            [](const CornellImage& a, const CornellImage& b) { return a.id < b.id; });
  return images;
}

bool strict_hit(const CornellImage& image, const cv::Point2d& p) {
  const auto inside = [&p](const GraspRectangle& r) { return r.contains(p); };
  return std::any_of(image.positive.begin(), image.positive.end(), inside) &&
         std::none_of(image.negative.begin(), image.negative.end(), inside);
}

std::vector<int> block_folds(std::size_t images, int folds, int blocks) {
  if (folds < 2) throw std::invalid_argument("block_folds: need at least 2 folds");
  if (blocks < folds) throw std::invalid_argument("block_folds: fewer blocks than folds");
  if (static_cast<std::size_t>(blocks) > images)
    throw std::invalid_argument("block_folds: more blocks than images");
  std::vector<int> fold(images);
  const std::size_t b_count = static_cast<std::size_t>(blocks);
  // Block b is images [b n / B, (b + 1) n / B): its size is floor or ceil of n / B.
  for (std::size_t b = 0; b < b_count; ++b)
    for (std::size_t i = b * images / b_count; i < (b + 1) * images / b_count; ++i)
      fold[i] = static_cast<int>(b % static_cast<std::size_t>(folds));
  return fold;
}

std::vector<CornellTrial> cornell_trials(const std::vector<CornellImage>& images, int background,
                                         double min_distance, std::uint64_t seed, int width,
                                         int height) {
  if (background < 0) throw std::invalid_argument("cornell_trials: background must be >= 0");
  if (!(min_distance >= 0.0))
    throw std::invalid_argument("cornell_trials: min_distance must be >= 0");
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("cornell_trials: the image size must be positive");
  constexpr int kMaxRejections = 10000;
  // The stream of the background draws under `seed`; its stream `id` seeds one image's draws.
  const std::uint64_t background_seed = stream_seed(seed, 0xBAC6);

  std::vector<CornellTrial> trials;
  for (std::size_t i = 0; i < images.size(); ++i) {
    const CornellImage& image = images[i];
    const int index = static_cast<int>(i);
    std::vector<cv::Point2d> centres;
    for (const GraspRectangle& r : image.positive) centres.push_back(r.centre());
    for (const GraspRectangle& r : image.negative) centres.push_back(r.centre());
    for (std::size_t k = 0; k < centres.size(); ++k)
      trials.push_back({index, centres[k], k < image.positive.size(), false});

    std::mt19937_64 engine(stream_seed(background_seed, static_cast<std::uint64_t>(image.id)));
    // A whole pixel from 53 bits of the engine, not std::uniform_*_distribution, whose
    // algorithms the standard leaves to each library: the draws are the same everywhere.
    const auto draw = [&engine](int n) {
      return std::floor(static_cast<double>(engine() >> 11) * 0x1.0p-53 * n);
    };
    int rejected = 0;
    for (int drawn = 0; drawn < background;) {
      const double x = draw(width);
      const double y = draw(height);
      const cv::Point2d p(x, y);
      const bool near = std::any_of(centres.begin(), centres.end(), [&](const cv::Point2d& c) {
        return std::hypot(p.x - c.x, p.y - c.y) < min_distance;
      });
      if (!near) {
        trials.push_back({index, p, false, true});
        ++drawn;
      } else if (++rejected >= kMaxRejections) {
        throw std::runtime_error(
            "cornell_trials: image " + std::to_string(image.id) + " (" + image.colour_path +
            "): no background pixel " + std::to_string(min_distance) +
            " px from every rectangle centre after " + std::to_string(kMaxRejections) + " draws");
      }
    }
  }
  return trials;
}

}  // namespace smoothbeta::experiments
