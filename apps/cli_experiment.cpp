// smoothbeta experiment NAME: the paper's experiments (experiments/), seeded, writing CSV files
// and PNG figures into one folder, with a progress line per step on stderr.
#include <iostream>
#include <stdexcept>

#include "cli_common.hpp"
#include "smoothbeta/acquisition.hpp"
#include "controller.hpp"
#include "grasp_active.hpp"
#include "sine.hpp"

namespace smoothbeta::cli {

CLI::App* add_experiment_command(CLI::App& app, ExperimentArgs& args) {
  CLI::App* cmd = app.add_subcommand("experiment", "Run one of the paper's experiments");
  cmd->footer(
      "Experiments: sine (Sec. 6.1, Figs. 1, 2, 5, 6: default 20 runs of 200 queries), "
      "controller (Sec. 6.2, Fig. 7: default 10 runs of 200 trials in epochs of 10). The "
      "numbers go to CSV files in the --out folder, the figures to PNG files drawn from them "
      "by experiments/plots/<name>.py (Debian's python3-matplotlib); docs/RESULTS.md "
      "describes every file.");
  cmd->add_option("name", args.name, "sine, controller or grasp-active")
      ->required()
      ->type_name("NAME");
  cmd->add_option("--runs", args.runs, "independent runs (default: the experiment's)")
      ->type_name("R");
  cmd->add_option("--queries", args.queries,
                  "actively chosen trials per run (default: the experiment's)")
      ->type_name("Q");
  cmd->add_option("--seed", args.seed, "seed of every random choice")
      ->capture_default_str()
      ->type_name("S");
  cmd->add_option("--out", args.out, "output folder (default: results/<name>)")->type_name("DIR");
  cmd->add_flag("--no-plots", args.no_plots, "write the CSV files only");
  cmd->add_option("--views", args.views,
                  "grasp-active: a folder of views in the dataset layout (docs/DATASET.md); "
                  "outcomes are drawn from its labels")
      ->type_name("DIR");
  cmd->add_option("--epochs", args.epochs, "grasp-active: epochs, one trial per view each (24)")
      ->type_name("N");
  cmd->add_option("--stride", args.stride, "grasp-active: candidates every K-th pixel (2)")
      ->type_name("K");
  cmd->add_option("--criteria", args.criteria,
                  "grasp-active: comma-separated criteria (ei,variance,random)")
      ->type_name("LIST");
  cmd->add_option("--c", args.c, "sine: the frequency c of p(x) = (1 + sin(c x)) / 2 (2 pi)")
      ->type_name("C");
  cmd->add_option("--precision", args.precision,
                  "the kernel precision of every feature before (or without) learning: sine "
                  "400 (bandwidth 0.05), controller 25")
      ->type_name("W");
  cmd->add_option("--relearn", args.relearn,
                  "learn the precisions by leave-one-out (Eq. 10) every K trials; 0 keeps "
                  "--precision throughout (sine default 0, controller 10)")
      ->type_name("K");
  return cmd;
}

void run_experiment(const ExperimentArgs& args) {
  experiments::ExperimentOptions options;
  if (!args.runs.empty())
    options.runs = static_cast<int>(parse_integer_option("--runs", args.runs, 1, 100000));
  if (!args.queries.empty())
    options.queries =
        static_cast<int>(parse_integer_option("--queries", args.queries, 1, 1000000));
  options.seed = parse_unsigned_option("--seed", args.seed);
  options.out_dir = args.out.empty() ? "results/" + args.name : args.out;
  options.plots = !args.no_plots;
  options.progress = &std::cerr;

  if (args.name == "sine") {
    experiments::SineOptions sine;
    if (!args.c.empty()) sine.c = parse_positive_option("--c", args.c);
    if (!args.precision.empty()) sine.precision = parse_positive_option("--precision", args.precision);
    if (!args.relearn.empty())
      sine.relearn_every = static_cast<int>(parse_integer_option("--relearn", args.relearn, 0, 1000000));
    experiments::run_sine(options, sine);
  } else if (args.name == "controller") {
    if (!args.c.empty()) throw std::invalid_argument("--c applies to the sine experiment only");
    experiments::ControllerOptions controller;
    if (!args.precision.empty())
      controller.precision = parse_positive_option("--precision", args.precision);
    if (!args.relearn.empty())
      controller.relearn_every =
          static_cast<int>(parse_integer_option("--relearn", args.relearn, 0, 1000000));
    experiments::run_controller(options, controller);
  } else if (args.name == "grasp-active") {
    if (!args.c.empty() || !args.runs.empty() || !args.queries.empty())
      throw std::invalid_argument("--c, --runs and --queries do not apply to grasp-active");
    if (args.views.empty())
      throw std::invalid_argument("grasp-active needs --views DIR (a folder of views)");
    experiments::GraspActiveOptions grasp;
    if (!args.epochs.empty())
      grasp.epochs = static_cast<int>(parse_integer_option("--epochs", args.epochs, 1, 100000));
    if (!args.stride.empty())
      grasp.stride = static_cast<int>(parse_integer_option("--stride", args.stride, 1, 4096));
    if (!args.relearn.empty())
      grasp.relearn_every =
          static_cast<int>(parse_integer_option("--relearn", args.relearn, 0, 100000));
    if (!args.criteria.empty()) {
      grasp.criteria.clear();
      std::size_t start = 0;
      for (;;) {
        const std::size_t comma = args.criteria.find(',', start);
        grasp.criteria.push_back(args.criteria.substr(start, comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
      for (const std::string& c : grasp.criteria) {
        try {
          parse_criterion(c);
        } catch (const std::invalid_argument& e) {
          throw std::invalid_argument(std::string("--criteria: ") + e.what());
        }
      }
    }
    const experiments::ViewSet views = experiments::read_view_set(args.views);
    experiments::LabelOracle oracle;
    const auto scores = experiments::run_grasp_active(views, oracle, options, grasp);
    std::cout << "Table 2 (" << (views.object.empty() ? args.views : views.object)
              << "): correct / total\n";
    std::cout << "criterion  graspable  non-graspable\n";
    for (const auto& s : scores)
      std::cout << s.criterion << std::string(s.criterion.size() < 11 ? 11 - s.criterion.size() : 1, ' ')
                << s.graspable_correct << "/" << s.graspable_total << std::string(9, ' ')
                << s.non_graspable_correct << "/" << s.non_graspable_total << "\n";
  } else {
    throw std::invalid_argument("unknown experiment '" + args.name + "': choose one of " +
                                join(experiments::experiment_names()));
  }
  std::cout << "wrote the results of " << args.name << " to " << options.out_dir << "\n";
}

}  // namespace smoothbeta::cli
