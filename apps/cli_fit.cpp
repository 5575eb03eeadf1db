// smoothbeta fit: trials from a CSV file of features, or given as pixels of images (features
// by the descriptor bank) -> precisions (learned or given) -> a model file.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "cli_common.hpp"
#include "cli_heavy.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/loo_loss.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/model_file.hpp"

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

// Each start of the search is a whole L-BFGS run: a thousand of them is far more than a search
// needs, and a bound that a mistyped number cannot pass by orders of magnitude.
constexpr Bounds kRestarts{0, 1000};
constexpr Bounds kMaxEvaluations{1, 1'000'000};
// The staged search's subsets: at least 2 trials for a leave-one-out loss; beyond the 2^31
// rows a SQLite table or an image pool holds, no data set can be larger.
constexpr Bounds kSubsetTrials{2, 2'147'483'647};

FitSettings settings_from(const FitArgs& args) {
  FitSettings s;
  s.alpha0 = parse_positive_option("--alpha0", args.alpha0);
  s.beta0 = parse_positive_option("--beta0", args.beta0);
  for (const auto& [option, value] :
       {std::pair{"--alpha0", s.alpha0}, std::pair{"--beta0", s.beta0}})
    if (value > kMaxCount)
      throw std::invalid_argument(std::string(option) +
                                  " must be at most 2^53 = 9007199254740992 (a count of trials)");
  s.bandwidth.loss = parse_named_option("--loss", args.loss, parse_loss);
  s.bandwidth.balance_classes = args.balance_classes;
  s.learn = !args.precision_given;
  if (!s.learn) s.precision = parse_precision_list("--precision", args.precision);
  if (!s.learn && args.balance_classes)
    throw std::invalid_argument(
        "--balance-classes weights the loss the precisions are learned by: leave out --precision");
  s.bandwidth.seed = parse_unsigned_option("--seed", args.seed);
  s.bandwidth.restarts =
      static_cast<int>(parse_integer_option("--restarts", args.restarts, kRestarts));
  if (!args.max_evaluations.empty())
    s.bandwidth.max_evaluations = static_cast<int>(
        parse_integer_option("--max-evaluations", args.max_evaluations, kMaxEvaluations));
  s.bandwidth.method = parse_named_option("--search", args.search, parse_search_method);
  s.bandwidth.prior = parse_named_option("--prior", args.prior, parse_prior_mode);
  if (!s.learn && s.bandwidth.prior != PriorMode::kFixed)
    throw std::invalid_argument("--prior " + args.prior +
                                " is learned with the precisions: leave out --precision");
  if (!args.min_strength.empty())
    s.bandwidth.strength_lower = parse_min_strength(args.min_strength, s.bandwidth.prior);
  s.bandwidth.held_out = parse_integer_option("--held-out", args.held_out, kSubsetTrials);
  s.bandwidth.warm_start_trials =
      parse_integer_option("--warm-start", args.warm_start, kSubsetTrials);
  if (args.data.empty() == args.pixels.empty())
    throw std::invalid_argument("give either --data or --pixels");
  if (args.pixels.empty() &&
      (args.features_given || !args.standardize.empty() || args.feature_set != "paper"))
    throw std::invalid_argument("--features, --feature-set and --standardize need --pixels");
  if (args.features_given && args.features.empty())
    throw std::invalid_argument(
        "--features: an empty list; name at least one of the bank's "
        "features (see features --names), or leave the option out for "
        "all 151");
  if (args.successes == args.failures)
    throw std::invalid_argument("--successes and --failures both name the column '" +
                                args.successes + "'");
  check_output_path(
      "--model", args.model,
      {{"--data", args.data}, {"--pixels", args.pixels}, {"--standardize", args.standardize}});
  return s;
}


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
      const double count = table.values(i, c);
      if (count < 0.0 || count > kMaxCount)
        throw FileError(table.path,
                        "column '" + table.header[static_cast<std::size_t>(c)] +
                            "': " + format_number(count) +
                            (count < 0.0 ? " is negative" : " is too large") +
                            " (counts must be >= 0 and at most 2^53 = 9007199254740992)",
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

void print_given_precision(std::ostream& out, const SmoothedBeta& model,
                           const ModelMetadata& metadata) {
  out << std::setprecision(6);  // as in BandwidthSummary's report
  out << "precisions given with --precision, not learned";
  if (!std::isnan(metadata.loss))
    out << "; leave-one-out " << metadata.loss_name << " loss " << metadata.loss;
  else
    out << "; no leave-one-out loss (it needs at least 2 trials)";
  out << "; " << active_features(model.precision()).size() << " of " << model.dims()
      << " features active\n"
      << active_precision_report(model.precision(), model.feature_names());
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
      ->type_name("NAMES")
      ->each([&args](const std::string&) { args.features_given = true; });
  cmd->add_option("--feature-set", args.feature_set,
                  "with --pixels: the features' set when --features is not given: paper (151 "
                  "filters on saturation, Sec. 5.2) or rgbd (the same on saturation, value "
                  "and height: 453; needs a depth column)")
      ->capture_default_str()
      ->type_name("SET");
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
  cmd->add_option("--restarts", args.restarts,
                  "extra random starts of the search" + kRestarts.help())
      ->capture_default_str()
      ->type_name("K");
  cmd->add_option("--max-evaluations", args.max_evaluations,
                  "loss evaluations per start of the search" + kMaxEvaluations.help())
      ->default_str(std::to_string(BandwidthOptions{}.max_evaluations))
      ->type_name("N");
  cmd->add_option("--search", args.search,
                  "how the search evaluates the loss: exact (every trial held out in turn), "
                  "staged (for many trials: a start on --warm-start trials, then refined on "
                  "--held-out held-out trials predicted from all; docs/SCALING.md) or auto "
                  "(exact up to " +
                      std::to_string(BandwidthOptions{}.auto_limit) + " trials)")
      ->capture_default_str()
      ->type_name("NAME");
  cmd->add_option(
         "--held-out", args.held_out,
         "staged search: trials whose leave-one-out losses are averaged" + kSubsetTrials.help())
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option("--warm-start", args.warm_start,
                  "staged search: trials of its first, exact stage" + kSubsetTrials.help())
      ->capture_default_str()
      ->type_name("N");
  cmd->add_option("--prior", args.prior,
                  "fixed (the paper's: Be(--alpha0, --beta0)), learned (alpha0 and beta0 "
                  "learned with the precisions by the same loss, starting from --alpha0 and "
                  "--beta0; with the pseudo-likelihood of trials of several counts also the "
                  "weight of the trials' counts) or adaptive (Be(r m(x), r (1 - m(x))), m a "
                  "logistic regression on the features the kernel keeps, trusted near the trials "
                  "it was fitted to and the base rate far from them, r learned)")
      ->capture_default_str()
      ->type_name("NAME");
  cmd->add_flag("--balance-classes", args.balance_classes,
                "weight the leave-one-out loss so that successes and failures count for the "
                "same total (each trial by n / (2 n_class)): for rare successes");
  cmd->add_option("--min-strength", args.min_strength,
                  "with --prior adaptive: the least strength r (default 1: the prior counts for at "
                  "least one trial, so that less kernel weight than one trial's leaves the "
                  "posterior near the prior; the leave-one-out loss alone would often take the "
                  "least value allowed)")
      ->type_name("R");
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
  // Printed once the model is saved: a run whose save fails prints only its error.
  std::ostringstream report;
  const std::string loss_name = to_string(settings.bandwidth.loss);
  if (settings.learn) {
    const BandwidthSummary summary = learn_precision(model, settings.bandwidth);
    metadata.loss = summary.loss;
    metadata.loss_name = loss_name;
    metadata.learned = true;
    report << summary.full_report(model.feature_names());
  } else {
    // The loss at given precisions still tells how well they fit, in the same units as a
    // learned model's, so that `info` can compare the two.
    if (n >= 2) {
      metadata.loss = loo_loss(model, model.precision(), settings.bandwidth.loss, false).value;
      metadata.loss_name = loss_name;
    }
    print_given_precision(report, model, metadata);
  }
  metadata.standardization = set.standardization;
  metadata.prior = to_string(settings.bandwidth.prior);
  save_model(args.model, model, metadata);
  std::cout << report.str() << "saved " << args.model << ": " << count_of(n, "trial") << ", "
            << count_of(d, "feature") << "\n";
}

}  // namespace smoothbeta::cli
