#include "cli_grasp.hpp"

#include <iostream>
#include <stdexcept>

#include "grasp_active.hpp"
#include "grasp_single.hpp"
#include "grasp_transfer.hpp"
#include "smoothbeta/acquisition.hpp"

namespace smoothbeta::cli {

namespace {

std::vector<std::string> split_list(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    items.push_back(text.substr(start, comma == std::string::npos ? comma : comma - start));
    if (comma == std::string::npos) return items;
    start = comma + 1;
  }
}

std::vector<std::string> parse_criteria(const std::string& text) {
  std::vector<std::string> criteria = split_list(text);
  for (const std::string& c : criteria) {
    try {
      parse_criterion(c);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--criteria: ") + e.what());
    }
  }
  return criteria;
}

std::vector<experiments::ViewSet> read_view_sets(const std::string& option,
                                                 const std::string& text) {
  if (text.empty()) throw std::invalid_argument(option + ": give one or more view folders");
  std::vector<experiments::ViewSet> sets;
  for (const std::string& dir : split_list(text)) sets.push_back(experiments::read_view_set(dir));
  return sets;
}

int integer(const std::string& option, const std::string& text, int min, int max) {
  return static_cast<int>(parse_integer_option(option, text, min, max));
}

void print_table2(const std::string& object,
                  const std::vector<experiments::CriterionScore>& scores) {
  std::cout << "Table 2 (" << object << "): correct / total\n"
            << "criterion  graspable  non-graspable\n";
  for (const auto& s : scores) {
    const std::string pad(s.criterion.size() < 11 ? 11 - s.criterion.size() : 1, ' ');
    std::cout << s.criterion << pad << s.graspable_correct << "/" << s.graspable_total
              << std::string(9, ' ') << s.non_graspable_correct << "/" << s.non_graspable_total
              << "\n";
  }
}

}  // namespace

bool is_grasp_experiment(const std::string& name) {
  return name == "grasp-active" || name == "grasp-single" || name == "grasp-transfer";
}

void add_grasp_options(CLI::App* cmd, ExperimentArgs& args) {
  cmd->add_option("--views", args.views,
                  "grasp-active, grasp-single: a folder of views (docs/DATASET.md); outcomes "
                  "are drawn from its labels")
      ->type_name("DIR");
  cmd->add_option("--train", args.train, "grasp-transfer: training view folders, comma-separated")
      ->type_name("DIRS");
  cmd->add_option("--test", args.test, "grasp-transfer: novel objects' view folders")
      ->type_name("DIRS");
  cmd->add_option("--epochs", args.epochs, "grasp-active: epochs, one trial per view each (24)")
      ->type_name("N");
  cmd->add_option("--trials", args.trials,
                  "grasp-single: active grasps (20); grasp-transfer: batch trials (550)")
      ->type_name("N");
  cmd->add_option("--stride", args.stride, "grasp-*: candidates every K-th pixel (2)")
      ->type_name("K");
  cmd->add_option("--criteria", args.criteria,
                  "grasp-active (ei,variance,random), grasp-single (ei,random): criteria")
      ->type_name("LIST");
  cmd->add_option("--control-sigma", args.control_sigma,
                  "grasp-transfer: the robot's positioning error in pixels (4)")
      ->type_name("PX");
}

void run_grasp_experiment(const ExperimentArgs& args,
                          const experiments::ExperimentOptions& options) {
  experiments::LabelOracle oracle;
  const int stride = args.stride.empty() ? 2 : integer("--stride", args.stride, 1, 4096);
  if (args.name == "grasp-active" || args.name == "grasp-single") {
    if (!args.train.empty() || !args.test.empty() || !args.control_sigma.empty())
      throw std::invalid_argument("--train, --test and --control-sigma apply to grasp-transfer");
    if (args.views.empty())
      throw std::invalid_argument(args.name + " needs --views DIR (a folder of views)");
  }
  if (args.name == "grasp-active") {
    if (!args.runs.empty() || !args.trials.empty())
      throw std::invalid_argument("--runs and --trials do not apply to grasp-active");
    experiments::GraspActiveOptions g;
    g.stride = stride;
    if (!args.epochs.empty()) g.epochs = integer("--epochs", args.epochs, 1, 100000);
    if (!args.relearn.empty()) g.relearn_every = integer("--relearn", args.relearn, 0, 100000);
    if (!args.criteria.empty()) g.criteria = parse_criteria(args.criteria);
    const experiments::ViewSet views = experiments::read_view_set(args.views);
    print_table2(views.object.empty() ? args.views : views.object,
                 experiments::run_grasp_active(views, oracle, options, g));
  } else if (args.name == "grasp-single") {
    if (!args.epochs.empty() || !args.relearn.empty())
      throw std::invalid_argument("--epochs and --relearn do not apply to grasp-single");
    experiments::GraspSingleOptions g;
    g.stride = stride;
    if (!args.trials.empty()) g.trials = integer("--trials", args.trials, 1, 100000);
    if (!args.runs.empty()) g.runs = integer("--runs", args.runs, 1, 100000);
    if (!args.criteria.empty()) g.criteria = parse_criteria(args.criteria);
    experiments::run_grasp_single(experiments::read_view_set(args.views), oracle, options, g);
  } else {
    if (!args.views.empty() || !args.epochs.empty() || !args.criteria.empty() ||
        !args.relearn.empty() || !args.runs.empty())
      throw std::invalid_argument(
          "grasp-transfer takes --train and --test, not --views, --epochs, --criteria, "
          "--relearn or --runs");
    experiments::GraspTransferOptions g;
    g.stride = stride;
    if (!args.trials.empty()) g.trials = integer("--trials", args.trials, 2, 10000000);
    if (!args.control_sigma.empty()) {
      g.control_sigma = parse_double_option("--control-sigma", args.control_sigma);
      if (g.control_sigma < 0.0) throw std::invalid_argument("--control-sigma must be >= 0");
    }
    const auto training = read_view_sets("--train", args.train);
    const auto test = read_view_sets("--test", args.test);
    experiments::run_grasp_transfer(training, test, oracle, options, g);
  }
}

}  // namespace smoothbeta::cli
