// smoothbeta fit --pixels (cli_heavy.hpp): trials given as pixels of images, their features
// the descriptor bank's responses there. smoothbeta-image and smoothbeta-full link this.
#include <algorithm>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_heavy.hpp"
#include "cli_image.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/vision/feature_scaler.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::cli {
namespace {

// One trial given as a pixel of an image: where, and its outcome counts.
struct PixelTrial {
  std::string image;  // as written in the file, and resolved against the file's folder
  std::string path;
  std::string depth;  // its depth image's path (resolved likewise), or empty
  int row = 0, col = 0;
  double successes = 0.0, failures = 0.0;
  std::size_t line = 0;
};

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1)
    out.push_back(line.substr(start, comma - start));
  out.push_back(line.substr(start));
  for (std::string& field : out) {
    const std::size_t first = field.find_first_not_of(" \t");
    const std::size_t last = field.find_last_not_of(" \t");
    field = first == std::string::npos ? "" : field.substr(first, last - first + 1);
  }
  return out;
}

// The pixel-trials CSV: a header naming (at least) image, row, col and the count columns, in
// any order, and optionally depth (each row's depth image); unquoted fields (an image path may
// not hold a comma).
std::vector<PixelTrial> read_pixel_trials(const FitArgs& args) {
  const std::string text = read_file(args.pixels, FileContents::kText);
  const std::filesystem::path folder = std::filesystem::path(args.pixels).parent_path();
  std::vector<PixelTrial> trials;
  std::vector<std::string> header;
  Index col_of[5] = {-1, -1, -1, -1, -1};
  Index depth_col = -1;
  const std::string wanted[5] = {"image", "row", "col", args.successes, args.failures};
  std::size_t line_no = 0, start = 0;
  while (start < text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    start = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    std::vector<std::string> fields = split_fields(line);
    if (header.empty()) {
      header = fields;
      for (int k = 0; k < 5; ++k) {
        for (std::size_t c = 0; c < header.size(); ++c)
          if (header[c] == wanted[k]) col_of[k] = static_cast<Index>(c);
        if (col_of[k] < 0)
          throw FileError(args.pixels, "no column named '" + wanted[k] +
                                           "' (a pixel-trials file has columns image, row, col, " +
                                           args.successes + ", " + args.failures +
                                           "); the columns are: " + join(header),
                          line_no);
      }
      for (std::size_t c = 0; c < header.size(); ++c)
        if (header[c] == "depth") depth_col = static_cast<Index>(c);
      continue;
    }
    if (fields.size() != header.size())
      throw FileError(args.pixels,
                      std::to_string(fields.size()) + " fields, the header has " +
                          std::to_string(header.size()),
                      line_no);
    PixelTrial t;
    t.line = line_no;
    t.image = fields[static_cast<std::size_t>(col_of[0])];
    if (t.image.empty()) throw FileError(args.pixels, "empty image path", line_no);
    const std::filesystem::path image(t.image);
    t.path = (image.is_absolute() ? image : folder / image).string();
    if (depth_col >= 0) {
      const std::string& d = fields[static_cast<std::size_t>(depth_col)];
      if (d.empty())
        throw FileError(args.pixels, "empty depth path", line_no,
                        static_cast<std::size_t>(depth_col) + 1);
      const std::filesystem::path dp(d);
      t.depth = (dp.is_absolute() ? dp : folder / dp).string();
    }
    for (int k = 1; k < 5; ++k) {
      const std::size_t c = static_cast<std::size_t>(col_of[k]);
      const std::string where = "column '" + header[c] + "'";
      try {
        if (k < 3) {
          const auto v = static_cast<int>(
              parse_integer_option(where, fields[c], 0, std::numeric_limits<int>::max()));
          (k == 1 ? t.row : t.col) = v;
        } else {
          const double v = parse_double_option(where, fields[c]);
          if (v < 0.0) throw std::invalid_argument(where + ": " + fields[c] + " is negative (counts must be >= 0)");
          (k == 3 ? t.successes : t.failures) = v;
        }
      } catch (const std::invalid_argument& e) {
        throw FileError(args.pixels, e.what(), line_no, c + 1);
      }
    }
    if (!(t.successes + t.failures > 0.0))
      throw FileError(args.pixels, "every trial needs at least one outcome", line_no);
    trials.push_back(std::move(t));
  }
  if (header.empty()) throw FileError(args.pixels, "empty file: no header");
  if (trials.empty()) throw FileError(args.pixels, "no trials: the file has a header but no data rows");
  return trials;
}

}  // namespace

// The trials' features: the bank at their pixels (each image filtered once, whole), scaled
// with --standardize's statistics or with those of every pixel of the file's images.
TrainingSet pixel_training_set(const FitArgs& args) {
  vision::FilterBankOptions options;
  options.feature_set = args.feature_set;
  if (!args.features.empty()) options.features = split_fields(args.features);
  const vision::FilterBank bank = [&] {  // unknown names fail here, before any image
    try {
      return vision::FilterBank(options);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(
          std::string(args.features.empty() ? "--feature-set: " : "--features: ") + e.what());
    }
  }();
  std::optional<vision::FeatureScaler> given;
  Standardization standardization;
  if (!args.standardize.empty()) {
    given = vision::FeatureScaler::load(args.standardize);
    // As features --standardize: a scaler of columns that are not the bank's is not one of its
    // files (it may hold more of the bank's features than --features uses).
    const std::vector<std::string> all = vision::every_feature_name({});
    for (const std::string& name : given->names())
      if (std::find(all.begin(), all.end(), name) == all.end())
        throw FileError(args.standardize, "column '" + name +
                                              "' is not a feature of the descriptor bank, so "
                                              "this is not a scaler that features wrote");
    try {
      standardization = given->standardization(bank.names());
    } catch (const std::invalid_argument& e) {
      throw FileError(args.standardize, e.what());
    }
  }
  const std::vector<PixelTrial> trials = read_pixel_trials(args);
  if (bank.needs_depth() && trials.front().depth.empty())
    throw FileError(args.pixels,
                    "the features of height: and object: need each image's depth: "
                    "add a column named 'depth' (the depth image's path)");
  // The images are inputs too: the model may not overwrite one of them.
  // (Each image once: a pixel file names the same few images over many rows.)
  std::vector<NamedPath> images;
  for (const PixelTrial& t : trials)
    if (std::none_of(images.begin(), images.end(),
                     [&](const NamedPath& seen) { return seen.path == t.path; }))
      images.push_back({"an image of --pixels", t.path});
  for (const PixelTrial& t : trials)
    if (!t.depth.empty() && std::none_of(images.begin(), images.end(), [&](const NamedPath& seen) {
          return seen.path == t.depth;
        }))
      images.push_back({"a depth image of --pixels", t.depth});
  check_output_path("--model", args.model, images);
  const int d = bank.size();
  const Index n = static_cast<Index>(trials.size());
  cv::Mat raw(1, static_cast<int>(n), CV_32FC(d));  // the trials' responses, as one image row
  vision::FeatureStatistics statistics;
  std::vector<char> done(trials.size(), 0);
  for (std::size_t first = 0; first < trials.size(); ++first) {
    if (done[first]) continue;
    const cv::Mat image = read_image(trials[first].path);
    const PixelTrial& head = trials[first];
    // One depth per image: a row of the same image naming another depth is a mistake.
    for (const PixelTrial& t : trials)
      if (t.path == head.path && t.depth != head.depth)
        throw FileError(args.pixels,
                        "image " + t.image + " has the depth " + head.depth + " on line " +
                            std::to_string(head.line) + " and " + t.depth + " here",
                        t.line);
    const cv::Mat depth =
        !bank.needs_depth()
            ? cv::Mat()
            : read_depth_image(head.depth, image, "the depth of line " + std::to_string(head.line));
    const cv::Mat responses = bank.compute_with_depth(image, depth);
    if (!given) statistics.add(responses);
    for (std::size_t i = first; i < trials.size(); ++i) {
      const PixelTrial& t = trials[i];
      if (done[i] || t.path != trials[first].path) continue;
      if (t.row >= image.rows || t.col >= image.cols)
        throw FileError(args.pixels,
                        "pixel (" + std::to_string(t.row) + ", " + std::to_string(t.col) +
                            ") lies outside " + t.image + " (" + std::to_string(image.cols) +
                            "x" + std::to_string(image.rows) + " pixels)",
                        t.line);
      std::copy_n(responses.ptr<float>(t.row) + static_cast<std::size_t>(t.col) * d, d,
                  raw.ptr<float>() + i * static_cast<std::size_t>(d));
      done[i] = 1;
    }
  }
  if (!given) standardization = statistics.scaler(bank.names()).standardization(bank.names());
  // The same float arithmetic as `features --standardize`, so that both routes agree exactly.
  vision::FeatureScaler::from_standardization(standardization, bank.names()).apply(raw);
  TrainingSet set;
  set.names = bank.names();
  set.standardization = standardization;
  set.x.resize(n, d);
  set.successes.resize(n);
  set.failures.resize(n);
  for (Index i = 0; i < n; ++i) {
    for (int k = 0; k < d; ++k)
      set.x(i, k) = raw.ptr<float>()[static_cast<std::size_t>(i) * d + static_cast<std::size_t>(k)];
    set.successes(i) = trials[static_cast<std::size_t>(i)].successes;
    set.failures(i) = trials[static_cast<std::size_t>(i)].failures;
  }
  return set;
}

}  // namespace smoothbeta::cli
