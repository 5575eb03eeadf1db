// smoothbeta experiment NAME: the paper's experiments (experiments/), seeded, writing CSV files
// and PNG figures into one folder, with a progress line per step on stderr.
#include <cmath>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cli_common.hpp"
#include "cli_grasp.hpp"
#include "controller.hpp"
#include "grasp_active.hpp"
#include "grasp_single.hpp"
#include "sine.hpp"

namespace smoothbeta::cli {

namespace {

// A default as the help shows it: the shortest form that reads back as the same number.
std::string shown(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

}  // namespace

CLI::App* add_experiment_command(CLI::App& app, ExperimentArgs& args) {
  using experiments::ControllerOptions;
  using experiments::SineOptions;
  const SineOptions sine;
  const ControllerOptions controller;
  CLI::App* cmd = app.add_subcommand("experiment", "Run one of the paper's experiments");
  cmd->footer(
      "Experiments: sine (Sec. 6.1, Figs. 1, 2, 5, 6: default " +
      std::to_string(SineOptions::kDefaultRuns) + " runs of " +
      std::to_string(SineOptions::kDefaultQueries) +
      " queries), controller (Sec. 6.2, Fig. 7: default " +
      std::to_string(ControllerOptions::kDefaultRuns) + " runs of " +
      std::to_string(ControllerOptions::kDefaultQueries) + " trials in epochs of " +
      std::to_string(controller.epoch) +
      "), grasp-active (Sec. 6.3.1, Table 2, Fig. 8), grasp-single (Sec. 6.3.2, Fig. 10), "
      "grasp-transfer (Table 3, Figs. 11-12) and grasp-ceiling (strong learners trained on all "
      "the ground truth of other views) on folders of views (docs/DATASET.md), and cornell "
      "(the model on the real RGB-D photographs of the Cornell Grasping Dataset). The "
      "numbers go to CSV files in the --out folder, the figures to PNG files drawn from them "
      "by experiments/plots/<name>.py (Debian's python3-matplotlib); docs/RESULTS.md "
      "describes every file.");
  cmd->add_option(
         "name", args.name,
         "sine, controller, grasp-active, grasp-single, grasp-transfer, grasp-ceiling or cornell")
      ->required()
      ->type_name("NAME");
  cmd->add_option("--runs", args.runs,
                  "independent runs (default: the experiment's)" + kRunsBounds.help())
      ->type_name("R");
  cmd->add_option(
         "--queries", args.queries,
         "actively chosen trials per run (default: the experiment's)" + kQueriesBounds.help())
      ->type_name("Q");
  cmd->add_option("--seed", args.seed, "seed of every random choice")
      ->capture_default_str()
      ->type_name("S");
  cmd->add_option("--out", args.out, "output folder (default: results/<name>)")->type_name("DIR");
  cmd->add_flag("--no-plots", args.no_plots, "write the CSV files only");
  add_grasp_options(cmd, args);
  cmd->add_option("--c", args.c,
                  "sine: the frequency c of p(x) = (1 + sin(c x)) / 2 (" + shown(sine.c) + ")")
      ->type_name("C");
  cmd->add_option("--precision", args.precision,
                  "the kernel precision of every feature before (or without) learning: sine " +
                      shown(sine.precision) + " (bandwidth " + shown(1.0 / std::sqrt(sine.precision)) +
                      "), controller " + shown(controller.precision))
      ->type_name("W");
  const experiments::GraspActiveOptions grasp_active;
  const experiments::GraspSingleOptions grasp_single;
  cmd->add_option("--relearn", args.relearn,
                  "learn the precisions by leave-one-out (Eq. 10) every K trials; 0 keeps "
                  "--precision throughout (sine default " +
                      std::to_string(sine.relearn_every) + ", controller " +
                      std::to_string(controller.relearn_every) +
                      "); grasp-active: every K "
                      "epochs (" +
                      std::to_string(grasp_active.relearn_every) +
                      "); grasp-single: every K active grasps and after the last (" +
                      std::to_string(grasp_single.relearn_every) + "), 0 keeps 3/151" +
                      kRelearnBounds.help())
      ->type_name("K");
  return cmd;
}

namespace {

// The grasping experiments' options that were given, by name (empty: none), for the two
// experiments that take none of them.
std::string grasp_option_given(const ExperimentArgs& args) {
  const std::pair<const char*, const std::string*> options[] = {
      {"--views", &args.views},
      {"--object", &args.object},
      {"--train", &args.train},
      {"--test", &args.test},
      {"--cache", &args.cache},
      {"--width", &args.width},
      {"--height", &args.height},
      {"--epochs", &args.epochs},
      {"--trials", &args.trials},
      {"--stride", &args.stride},
      {"--control-sigma", &args.control_sigma},
      {"--prior", &args.prior},
      {"--data", &args.data},
      {"--feature-set", &args.feature_set},
      {"--folds", &args.folds},
      {"--ids", &args.ids}};
  for (const auto& [name, value] : options)
    if (!value->empty()) return name;
  return args.criteria_given ? "--criteria" : "";
}

}  // namespace

void run_experiment(const ExperimentArgs& args) {
  if (args.criteria_given && args.criteria.empty())
    throw std::invalid_argument("--criteria: an empty list; name at least one criterion");
  if (args.name == "sine" || args.name == "controller") {
    const std::string given = grasp_option_given(args);
    if (!given.empty())
      throw std::invalid_argument(given + " applies to the grasping experiments only, not to " +
                                  args.name);
  }
  experiments::ExperimentOptions options;
  if (!args.runs.empty())
    options.runs = static_cast<int>(parse_integer_option("--runs", args.runs, kRunsBounds));
  if (!args.queries.empty())
    options.queries =
        static_cast<int>(parse_integer_option("--queries", args.queries, kQueriesBounds));
  options.seed = parse_unsigned_option("--seed", args.seed);
  options.out_dir = args.out.empty() ? "results/" + args.name : args.out;
  options.plots = !args.no_plots;
  options.progress = &std::cerr;

  if (args.name == "sine") {
    experiments::SineOptions sine;
    if (!args.c.empty()) sine.c = parse_positive_option("--c", args.c);
    if (!args.precision.empty()) sine.precision = parse_positive_option("--precision", args.precision);
    if (!args.relearn.empty())
      sine.relearn_every =
          static_cast<int>(parse_integer_option("--relearn", args.relearn, kRelearnBounds));
    experiments::run_sine(options, sine);
  } else if (args.name == "controller") {
    if (!args.c.empty()) throw std::invalid_argument("--c applies to the sine experiment only");
    experiments::ControllerOptions controller;
    if (!args.precision.empty())
      controller.precision = parse_positive_option("--precision", args.precision);
    if (!args.relearn.empty())
      controller.relearn_every =
          static_cast<int>(parse_integer_option("--relearn", args.relearn, kRelearnBounds));
    experiments::run_controller(options, controller);
  } else if (is_grasp_experiment(args.name)) {
    if (!args.c.empty() || !args.queries.empty())
      throw std::invalid_argument("--c and --queries do not apply to " + args.name);
    run_grasp_experiment(args, options);
  } else {
    throw std::invalid_argument("unknown experiment '" + args.name + "': choose one of " +
                                join(experiments::experiment_names()));
  }
  std::cout << "wrote the results of " << args.name << " to " << options.out_dir << "\n";
}

}  // namespace smoothbeta::cli
