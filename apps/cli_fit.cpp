// smoothbeta fit: trials from a CSV file of features, or given as pixels of images (features
// by the descriptor bank) -> precisions (learned or given) -> a model file.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include "cli_common.hpp"
#include "cli_image.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/loo_loss.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/model_file.hpp"
#include "smoothbeta/vision/feature_scaler.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::cli {
namespace {

// Everything the command line says, checked and converted, before any file is read.
struct FitSettings {
  double alpha0 = 1.0;
  double beta0 = 1.0;
  bool learn = true;
  VectorXd precision;  // when not learned
  BandwidthOptions bandwidth;
};

FitSettings settings_from(const FitArgs& args) {
  FitSettings s;
  s.alpha0 = parse_positive_option("--alpha0", args.alpha0);
  s.beta0 = parse_positive_option("--beta0", args.beta0);
  try {
    s.bandwidth.loss = parse_loss(args.loss);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--loss: ") + e.what());
  }
  s.learn = !args.precision_given;
  if (!s.learn) s.precision = parse_precision_list("--precision", args.precision);
  s.bandwidth.seed = parse_unsigned_option("--seed", args.seed);
  constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
  s.bandwidth.restarts =
      static_cast<int>(parse_integer_option("--restarts", args.restarts, 0, kIntMax));
  if (!args.max_evaluations.empty())
    s.bandwidth.max_evaluations = static_cast<int>(
        parse_integer_option("--max-evaluations", args.max_evaluations, 1, kIntMax));
  if (args.data.empty() == args.pixels.empty())
    throw std::invalid_argument("give either --data or --pixels");
  if (args.pixels.empty() && (!args.features.empty() || !args.standardize.empty()))
    throw std::invalid_argument("--features and --standardize need --pixels");
  if (args.successes == args.failures)
    throw std::invalid_argument("--successes and --failures both name the column '" +
                                args.successes + "'");
  check_output_path("--model", args.model);
  return s;
}

struct TrainingSet {
  RowMatrix x;
  VectorXd successes;
  VectorXd failures;
  std::vector<std::string> names;
  Standardization standardization;  // of trials given as pixels
};

// Splits the table into counts and features and checks every row, so that problems are
// reported with the file line and column rather than as a row index from deep inside.
TrainingSet training_set(const CsvTable& table, const FitArgs& args) {
  const Index s_col =
      require_column(table, args.successes, " for the successes (choose another with --successes)");
  const Index f_col =
      require_column(table, args.failures, " for the failures (choose another with --failures)");
  std::vector<Index> features;
  TrainingSet set;
  for (Index c = 0; c < static_cast<Index>(table.header.size()); ++c) {
    if (c == s_col || c == f_col) continue;
    features.push_back(c);
    set.names.push_back(table.header[static_cast<std::size_t>(c)]);
  }
  if (features.empty())
    throw FileError(table.path, "no feature columns: every column besides '" + args.successes +
                                    "' and '" + args.failures + "' is a feature");
  const Index n = table.values.rows();
  if (n == 0) throw FileError(table.path, "no trials: the file has a header but no data rows");

  set.x.resize(n, static_cast<Index>(features.size()));
  set.successes.resize(n);
  set.failures.resize(n);
  for (Index i = 0; i < n; ++i) {
    const std::size_t line = table.row_lines[static_cast<std::size_t>(i)];
    for (const Index c : {s_col, f_col}) {
      if (table.values(i, c) < 0.0)
        throw FileError(table.path,
                        "column '" + table.header[static_cast<std::size_t>(c)] +
                            "': " + format_number(table.values(i, c)) +
                            " is negative (counts must be >= 0)",
                        line, static_cast<std::size_t>(c) + 1);
    }
    set.successes(i) = table.values(i, s_col);
    set.failures(i) = table.values(i, f_col);
    if (!(set.successes(i) + set.failures(i) > 0.0))
      throw FileError(
          table.path,
          args.successes + " + " + args.failures + " = 0: every trial needs at least one outcome",
          line);
    for (std::size_t k = 0; k < features.size(); ++k)
      set.x(i, static_cast<Index>(k)) = table.values(i, features[k]);
  }
  return set;
}

void print_given_precision(const SmoothedBeta& model, const ModelMetadata& metadata) {
  std::cout << std::setprecision(6);  // as in BandwidthSummary's report
  std::cout << "precisions given with --precision, not learned";
  if (!std::isnan(metadata.loss))
    std::cout << "; leave-one-out " << metadata.loss_name << " loss " << metadata.loss;
  else
    std::cout << "; no leave-one-out loss (it needs at least 2 trials)";
  std::cout << "; " << active_features(model.precision()).size() << " of " << model.dims()
            << " features active\n"
            << active_precision_report(model.precision(), model.feature_names());
}

// One trial given as a pixel of an image: where, and its outcome counts.
struct PixelTrial {
  std::string image;  // as written in the file, and resolved against the file's folder
  std::string path;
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
// any order; unquoted fields (an image path may not hold a comma).
std::vector<PixelTrial> read_pixel_trials(const FitArgs& args) {
  const std::string text = read_file(args.pixels);
  const std::filesystem::path folder = std::filesystem::path(args.pixels).parent_path();
  std::vector<PixelTrial> trials;
  std::vector<std::string> header;
  Index col_of[5] = {-1, -1, -1, -1, -1};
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

// The trials' features: the bank at their pixels (each image filtered once, whole), scaled
// with --standardize's statistics or with those of every pixel of the file's images.
TrainingSet pixel_training_set(const FitArgs& args) {
  vision::FilterBankOptions options;
  if (!args.features.empty()) options.features = split_fields(args.features);
  const vision::FilterBank bank = [&] {  // unknown names fail here, before any image
    try {
      return vision::FilterBank(options);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--features: ") + e.what());
    }
  }();
  std::optional<vision::FeatureScaler> given;
  Standardization standardization;
  if (!args.standardize.empty()) {
    given = vision::FeatureScaler::load(args.standardize);
    try {
      standardization = given->standardization(bank.names());
    } catch (const std::invalid_argument& e) {
      throw FileError(args.standardize, e.what());
    }
  }
  const std::vector<PixelTrial> trials = read_pixel_trials(args);
  const int d = bank.size();
  const Index n = static_cast<Index>(trials.size());
  cv::Mat raw(1, static_cast<int>(n), CV_32FC(d));  // the trials' responses, as one image row
  vision::FeatureStatistics statistics;
  std::vector<char> done(trials.size(), 0);
  for (std::size_t first = 0; first < trials.size(); ++first) {
    if (done[first]) continue;
    const cv::Mat image = read_image(trials[first].path);
    const cv::Mat responses = bank.compute(image);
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

}  // namespace

CLI::App* add_fit_command(CLI::App& app, FitArgs& args) {
  CLI::App* cmd = app.add_subcommand("fit", "Learn a model from success/failure trials");
  cmd->footer(
      "The training CSV has a header row; the columns named by --successes and --failures hold "
      "the counts of each trial, every other column is a feature, in order. Without "
      "--precision the kernel precisions are learned by minimising the leave-one-out loss. "
      "With --pixels, each trial is a pixel (row, col: 0-based, full resolution) of an image; "
      "its features are the descriptor bank's responses there (every image filtered whole), "
      "standardised with the mean and sd of each feature over every pixel of the file's images "
      "(or --standardize's), and the model file keeps that standardisation, so that predict, "
      "score and select --image scale new images the same way.");
  CLI::Option* data = cmd->add_option("--data", args.data, "training CSV file")->type_name("CSV");
  cmd->add_option("--pixels", args.pixels,
                  "trials as pixels of images: a CSV with columns image,row,col,successes,"
                  "failures (image paths relative to the CSV's folder)")
      ->excludes(data)
      ->type_name("CSV");
  cmd->add_option("--features", args.features,
                  "with --pixels: the bank's features to use, comma-separated (default: all "
                  "151, see features --names)")
      ->type_name("NAMES");
  cmd->add_option("--standardize", args.standardize,
                  "with --pixels: standardise with this scaler CSV (features --fit-standardize "
                  "writes one) instead of the statistics of every pixel of the file's images")
      ->type_name("SCALING.csv");
  cmd->add_option("--model", args.model, "model file to write")->required()->type_name("SBM");
  cmd->add_option("--successes", args.successes, "name of the success-count column")
      ->capture_default_str()
      ->type_name("NAME");
  cmd->add_option("--failures", args.failures, "name of the failure-count column")
      ->capture_default_str()
      ->type_name("NAME");
  cmd->add_option("--alpha0", args.alpha0, "prior Beta alpha (> 0)")
      ->capture_default_str()
      ->type_name("A");
  cmd->add_option("--beta0", args.beta0, "prior Beta beta (> 0)")
      ->capture_default_str()
      ->type_name("B");
  cmd->add_option("--loss", args.loss,
                  "leave-one-out loss the precisions minimise: least-squares or "
                  "pseudo-likelihood")
      ->capture_default_str()
      ->type_name("NAME");
  cmd->add_option("--precision", args.precision,
                  "comma-separated precisions, one per feature column (>= 0, 0 switches a "
                  "feature off); given, nothing is learned")
      ->type_name("W1,W2,...")
      ->each([&args](const std::string&) { args.precision_given = true; });
  cmd->add_option("--seed", args.seed, "seed of the random restarts")
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option("--restarts", args.restarts, "extra random starts of the search")
      ->capture_default_str()
      ->type_name("K");
  cmd->add_option("--max-evaluations", args.max_evaluations,
                  "loss evaluations per start of the search")
      ->default_str(std::to_string(BandwidthOptions{}.max_evaluations))
      ->type_name("N");
  return cmd;
}

void run_fit(const FitArgs& args) {
  const FitSettings settings = settings_from(args);
  const TrainingSet set =
      args.pixels.empty() ? training_set(read_csv(args.data), args) : pixel_training_set(args);
  const std::string source = args.pixels.empty() ? args.data : args.pixels;
  const Index n = set.x.rows();
  const Index d = set.x.cols();
  if (!settings.learn && settings.precision.size() != d)
    throw std::invalid_argument("--precision has " + count_of(settings.precision.size(), "value") +
                                ", but " + source + " has " + count_of(d, "feature column") +
                                " (" + join(set.names) + ")");
  if (settings.learn && n < 2)
    throw std::invalid_argument(source +
                                " has 1 trial: learning the precisions needs at "
                                "least 2 (or give them with --precision)");

  // A learned model starts from any valid precision: learn_precision replaces it.
  const VectorXd precision = settings.learn ? VectorXd(VectorXd::Ones(d)) : settings.precision;
  SmoothedBeta model(set.x, set.successes, set.failures, precision, settings.alpha0,
                     settings.beta0);
  model.set_feature_names(set.names);

  ModelMetadata metadata;  // the loss stays NaN, and unnamed, if there is none
  const std::string loss_name = to_string(settings.bandwidth.loss);
  if (settings.learn) {
    const BandwidthSummary summary = learn_precision(model, settings.bandwidth);
    metadata.loss = summary.loss;
    metadata.loss_name = loss_name;
    metadata.learned = true;
    std::cout << summary.full_report(model.feature_names());
  } else {
    // The loss at given precisions still tells how well they fit, in the same units as a
    // learned model's, so that `info` can compare the two.
    if (n >= 2) {
      metadata.loss = loo_loss(model, model.precision(), settings.bandwidth.loss, false).value;
      metadata.loss_name = loss_name;
    }
    print_given_precision(model, metadata);
  }
  metadata.standardization = set.standardization;
  save_model(args.model, model, metadata);
  std::cout << "saved " << args.model << ": " << count_of(n, "trial") << ", "
            << count_of(d, "feature") << "\n";
}

}  // namespace smoothbeta::cli
