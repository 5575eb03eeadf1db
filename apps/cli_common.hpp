// The smoothbeta command line: the subcommands (one file each) and the helpers they share.
//
// Every subcommand is registered on the CLI11 app by add_<name>_command, which binds its
// options to an <Name>Args struct; main() parses, then calls run_<name> for the subcommand the
// user chose. run_* functions validate everything before doing any work, throw (FileError,
// std::invalid_argument) on bad input, and write their output file at the very end, atomically.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "smoothbeta/active.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/csv.hpp"
#include "smoothbeta/kernel.hpp"
#include "smoothbeta/model.hpp"

namespace smoothbeta::cli {

// --image, --stride, --roi and --standardize of the commands that take an image as their pool
// (cli_image.hpp turns them into one).
struct ImageArgs {
  std::string image;
  std::string stride = "1";
  std::string roi;
  bool roi_given = false;   // set when --roi appears (even empty); else the whole image
  std::string standardize;  // a features' scaler CSV, instead of the model's standardisation
  std::string depth;  // the image's depth (float TIFF or .npy), for height and object features
};

struct FitArgs {
  std::string data;
  std::string pixels;       // trials as image,row,col,successes,failures
  std::string features;     // with --pixels: comma-separated bank features (not given: all)
  bool features_given = false;  // set when --features appears, so that an empty list is refused
  std::string standardize;  // with --pixels: a scaler CSV instead of fitting one on the images
  std::string feature_set = "paper";  // with --pixels: vision::FilterBankOptions::feature_set
  std::string model;
  std::string successes = "successes";
  std::string failures = "failures";
  std::string alpha0 = "1";
  std::string beta0 = "1";
  std::string loss = to_string(BandwidthOptions{}.loss);  // defaults are the Options structs'
  std::string precision;
  bool precision_given = false;  // set when --precision appears (even with an empty value)
  std::string seed = std::to_string(BandwidthOptions{}.seed);
  std::string restarts = std::to_string(BandwidthOptions{}.restarts);
  std::string max_evaluations;  // empty: BandwidthOptions' default
  std::string search = to_string(BandwidthOptions{}.method);
  std::string held_out = std::to_string(BandwidthOptions{}.held_out);
  std::string warm_start = std::to_string(BandwidthOptions{}.warm_start_trials);
  std::string prior = to_string(BandwidthOptions{}.prior);
  std::string min_strength;  // empty: BandwidthOptions' default
  bool balance_classes = false;
};

struct PredictArgs {
  std::string model;
  std::string data;
  ImageArgs image;
  std::string out;
  std::string level = "0.95";
  std::string control_sigma;  // empty: no control-error-aware point
  std::string best;           // with --image: the best-point rule; empty: the default
};

struct InfoArgs {
  std::string model;
};

struct FeaturesArgs {
  std::string image;
  std::string out;
  std::string stride = "1";
  std::string roi;
  bool roi_given = false;  // set when --roi appears (even empty); else the whole image
  bool names = false;
  std::string standardize;      // apply the statistics saved in this file
  std::string fit_standardize;  // learn statistics on this image, save them here, apply them
};

struct ScoreArgs {
  std::string model;
  std::string pool;
  ImageArgs image;
  std::string criterion;
  std::string out;
  std::string seed = "0";
};

struct SelectArgs {
  std::string model;
  std::string pool;
  ImageArgs image;
  std::string criterion;
  std::string out;
  std::string count = std::to_string(SelectOptions{}.count);
  std::string batch = "greedy";  // SelectOptions{}.batch
  std::string seed = std::to_string(SelectOptions{}.seed);
};

struct RenderArgs {
  std::string object;
  std::string out;
  std::string views = "21";
  std::string hidden = "3";
  std::string seed = "1";
  std::string width = "640";
  std::string height = "480";
  std::string trials = "8";      // ground-truth trials per grid point
  std::string spacing = "0.01";  // ground-truth grid spacing, metres
  std::string cache;             // empty: $XDG_CACHE_HOME/smoothbeta or ~/.cache/smoothbeta
  bool list = false;
};

struct ExperimentArgs {
  std::string name;
  std::string runs;     // empty: the experiment's default
  std::string queries;  // empty: the experiment's default
  std::string seed = "1";
  std::string out;  // empty: results/<name>
  bool no_plots = false;
  // grasp-active
  std::string views;     // a folder in the dataset layout (smoothbeta/vision/dataset.hpp)
  std::string epochs;    // empty: 24
  std::string stride;    // empty: 2
  std::string criteria;  // not given: ei,variance,random
  bool criteria_given = false;  // set when --criteria appears, so that an empty list is refused
  // grasp-single, grasp-transfer
  std::string trials;         // grasps (single) or batch trials (transfer)
  std::string train, test;    // grasp-transfer: comma-separated view folders
  std::string control_sigma;  // grasp-transfer: positioning error, pixels
  std::string object;         // grasp-active, grasp-single: render this object's views
  std::string cache;          // ground-truth cache (as render's --cache)
  std::string width, height;  // of rendered views (empty: render's defaults)
  std::string prior;          // grasp-*: fixed, learned or adaptive (empty: fixed)
  std::string loss;           // grasp-transfer: the leave-one-out loss (empty: least squares)
  bool balance_classes = false;  // grasp-transfer: that loss weighted by class
  std::string min_strength;      // grasp-transfer: the adaptive prior's least strength
  // cornell
  std::string data;         // a folder in the Cornell layout
  std::string feature_set;  // empty: paper
  std::string folds;        // empty: 5
  std::string ids;          // FIRST-LAST, empty: every image
  bool no_learners = false;
  // sine
  std::string c;
  std::string precision;
  std::string relearn;
};

// smoothbeta session <verb>: one struct for the six verbs (only one is parsed at a time).
struct SessionArgs {
  std::string db;
  std::string model, features;                 // init
  std::string criterion, relearn, seed, lease;  // init (ask: lease); empty: SessionOptions'
  std::string pool, count = "1", out;          // ask (export, model: out)
  ImageArgs image;                             // ask --image, --stride, --roi; tell --image
  std::string trial, values, counts, pixel;    // tell (values: --features)
  bool success = false, failure = false;
  CLI::App* init = nullptr;
  CLI::App* ask = nullptr;
  CLI::App* tell = nullptr;
  CLI::App* status = nullptr;
  CLI::App* export_ = nullptr;
  CLI::App* model_cmd = nullptr;
};

CLI::App* add_fit_command(CLI::App& app, FitArgs& args);
CLI::App* add_predict_command(CLI::App& app, PredictArgs& args);
CLI::App* add_info_command(CLI::App& app, InfoArgs& args);
CLI::App* add_features_command(CLI::App& app, FeaturesArgs& args);
CLI::App* add_score_command(CLI::App& app, ScoreArgs& args);
CLI::App* add_select_command(CLI::App& app, SelectArgs& args);
CLI::App* add_experiment_command(CLI::App& app, ExperimentArgs& args);
CLI::App* add_render_command(CLI::App& app, RenderArgs& args);  // null without the sim
CLI::App* add_session_command(CLI::App& app, SessionArgs& args);

void run_fit(const FitArgs& args);
void run_predict(const PredictArgs& args);
void run_info(const InfoArgs& args);
void run_features(const FeaturesArgs& args);
void run_score(const ScoreArgs& args);
void run_select(const SelectArgs& args);
void run_experiment(const ExperimentArgs& args);
void run_render(const RenderArgs& args);
void run_session(const SessionArgs& args);

// Numbers given on the command line are parsed here rather than by CLI11, so that they follow
// the same strict syntax as the CSV files (no hex, no octal, no trailing text, no negative
// numbers wrapping around to huge unsigned ones) and errors name the option.
double parse_double_option(const std::string& option, const std::string& text);
// A finite value > 0.
double parse_positive_option(const std::string& option, const std::string& text);
// --min-strength: the adaptive prior's least strength, in (0, BandwidthOptions' prior_upper];
// refused unless `prior` is adaptive.
double parse_min_strength(const std::string& text, PriorMode prior);
// A base-10 integer in [min, max].
std::int64_t parse_integer_option(const std::string& option, const std::string& text,
                                  std::int64_t min, std::int64_t max);
std::uint64_t parse_unsigned_option(const std::string& option, const std::string& text);

// The range of a count or size option, which its help states and parse_integer_option checks,
// so that no option can ask for work without end (`fit --restarts 2000000000`).
struct Bounds {
  std::int64_t min;
  std::int64_t max;
  // " (from MIN to MAX)", to end an option's help text.
  std::string help() const;
};
std::int64_t parse_integer_option(const std::string& option, const std::string& text,
                                  Bounds bounds);
// --stride of every command that samples an image: past the largest image the pixel limit
// admits, a larger stride keeps one pixel as well.
inline constexpr Bounds kStrideBounds{1, 100'000};
// --count of select and session ask: candidates chosen at once.
inline constexpr Bounds kCountBounds{1, 1'000'000'000};
// Comma-separated finite values >= 0, as --precision takes them.
VectorXd parse_precision_list(const std::string& option, const std::string& text);
// A name read by `parse` (parse_loss, parse_search_method, parse_prior_mode: each throws
// std::invalid_argument for an unknown name), its error prefixed with the option.
template <class Parse>
auto parse_named_option(const std::string& option, const std::string& text, Parse parse) {
  try {
    return parse(text);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(option + ": " + e.what());
  }
}

// --max-input-bytes, --max-pixels and --max-image-memory, which every subcommand takes: the
// input limits of limits.hpp, whose defaults they show. add_shared_options also ends the
// command's help with how its outputs are written (links, devices, atomicity).
struct LimitArgs {
  std::string max_input_bytes;
  std::string max_pixels;
  std::string max_image_bytes;
};
void add_shared_options(CLI::App* command, LimitArgs& args);
// Sets the process's input limits from the options given (the others keep their defaults).
void apply_limits(const LimitArgs& args);

// Fails early, before any work, if `path` cannot be an output file: empty, a folder, a block
// device or socket, in a folder that does not exist, or the same file as one of `inputs`
// (option and path; empty paths skipped), compared by device and inode, so that a link or
// another spelling of an input is caught too: writing it would destroy the input.
struct NamedPath {
  const char* option;
  const std::string& path;
};
void check_output_path(const std::string& option, const std::string& path,
                       const std::vector<NamedPath>& inputs = {});
// Two outputs of one command must be two files: std::invalid_argument if `a` and `b` name the
// same one (existing or not; links and other spellings resolved), which would keep only one.
void check_distinct_outputs(const NamedPath& a, const NamedPath& b);

// The index of column `name` of `table`; otherwise a FileError naming the file, the column,
// `hint` (how to fix it) and the columns there are.
Index require_column(const CsvTable& table, const std::string& name, const std::string& hint);

// The model's feature columns of a query or pool file, found by name in any order (other
// columns are ignored): one row per file row, one column per model feature.
RowMatrix model_queries(const CsvTable& table, const SmoothedBeta& model,
                        const std::string& model_path);

// Shortest text that reads back as the same double.
std::string format_number(double value);
// "1 trial", "2 trials".
std::string count_of(Index count, const std::string& noun);
std::string join(const std::vector<std::string>& items, const std::string& separator = ", ");

}  // namespace smoothbeta::cli
