#include "cli_grasp.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "cli_render.hpp"
#include "cornell.hpp"
#include "grasp_active.hpp"
#include "grasp_ceiling.hpp"
#include "grasp_single.hpp"
#include "grasp_transfer.hpp"
#include "oracle.hpp"
#include "smoothbeta/acquisition.hpp"
#ifdef SMOOTHBETA_HAVE_SIM
#include "smoothbeta/sim/objects.hpp"
#endif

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

#ifdef SMOOTHBETA_HAVE_SIM
sim::RenderViewsOptions render_options_of(const ExperimentArgs& args) {
  return render_options(args.width, args.height, args.cache);
}
#endif

// A view folder, or (with the simulated world) an object name whose views are rendered into
// <out>/views/<name> first.
vision::ViewSet view_set_of(const std::string& item, const ExperimentArgs& args,
                                 const experiments::ExperimentOptions& options) {
  if (std::filesystem::is_directory(item)) return vision::read_view_set(item);
#ifdef SMOOTHBETA_HAVE_SIM
  const std::vector<std::string> names = sim::object_names();
  const bool file = sim::is_object_file(item);
  if (file || std::find(names.begin(), names.end(), item) != names.end()) {
    // A user's MJCF file renders into a folder named after its stem.
    const std::string folder = file ? std::filesystem::path(item).stem().string() : item;
    // The experiment's seed draws the views too (poses, cameras, looks, which views hide their
    // grasp points), so that every seed is another set of views (issue 13, item 4).
    sim::RenderViewsOptions render = render_options_of(args);
    render.seed = options.seed;
    return sim::render_view_set(
        item, options.out_dir + "/views/" + folder, render,
        [&](const std::string& line) { experiments::report(options, line); });
  }
  throw std::invalid_argument("'" + item + "' is neither a view folder, an object (" +
                              join(names) + ") nor an MJCF file (.xml)");
#else
  (void)args;
  (void)options;
  throw std::invalid_argument("'" + item + "' is not a view folder");
#endif
}

std::vector<vision::ViewSet> read_view_sets(const std::string& option,
                                                 const std::string& text,
                                                 const ExperimentArgs& args,
                                                 const experiments::ExperimentOptions& options) {
  if (text.empty())
    throw std::invalid_argument(option + ": give one or more view folders or object names");
  std::vector<vision::ViewSet> sets;
  for (const std::string& item : split_list(text)) {
    if (item.empty())
      throw std::invalid_argument(option + " " + text + ": an empty name in the list");
    try {
      sets.push_back(view_set_of(item, args, options));
    } catch (const std::invalid_argument& e) {  // say which option named it
      throw std::invalid_argument(option + ": " + e.what());
    }
  }
  return sets;
}

int integer(const std::string& option, const std::string& text, Bounds bounds) {
  return static_cast<int>(parse_integer_option(option, text, bounds));
}

// --control-sigma: the robot's positioning error in pixels, at least 0.
double control_sigma_of(const std::string& text) {
  const double sigma = parse_double_option("--control-sigma", text);
  if (sigma < 0.0) throw std::invalid_argument("--control-sigma must be >= 0");
  return sigma;
}

void print_table2(const std::string& object,
                  const std::vector<experiments::CriterionScore>& scores) {
  const bool on_object = std::all_of(scores.begin(), scores.end(),
                                     [](const auto& s) { return s.on_object_known; });
  std::size_t name_width = 11;
  for (const auto& s : scores) name_width = std::max(name_width, s.criterion.size() + 2);
  const auto cell = [](const std::string& c, std::size_t width) {
    return c + std::string(c.size() < width ? width - c.size() : 1, ' ');
  };
  const auto ratio = [](int correct, int total) {
    return std::to_string(correct) + "/" + std::to_string(total);
  };
  // strict: the best point is a true grasp point (p >= 0.5) on the object (Table 2's headline);
  // graspable: the older count, a mask point; true p: the mean true probability there.
  const auto line = [](std::string text) {
    while (!text.empty() && text.back() == ' ') text.pop_back();
    std::cout << text << "\n";
  };
  std::cout << "Table 2 (" << object << "): correct / total; strict: a true grasp point (p >= "
            << "0.5) on the object\n";
  line(cell("criterion", name_width) + cell("strict", 8) + cell("graspable", 11) +
       cell("non-graspable", 15) + cell("true p", 8) +
       (on_object ? "graspable, on the object" : ""));
  for (const auto& s : scores) {
    std::ostringstream truth;
    truth.precision(2);
    truth << std::fixed << s.true_at_best_mean;
    line(cell(s.criterion, name_width) + cell(ratio(s.graspable_strict, s.graspable_total), 8) +
         cell(ratio(s.graspable_correct, s.graspable_total), 11) +
         cell(ratio(s.non_graspable_correct, s.non_graspable_total), 15) +
         cell(std::isnan(s.true_at_best_mean) ? "-" : truth.str(), 8) +
         (on_object ? ratio(s.graspable_on_object, s.graspable_total) : ""));
  }
}

}  // namespace

bool is_grasp_experiment(const std::string& name) {
  return name == "grasp-active" || name == "grasp-single" || name == "grasp-transfer" ||
         name == "grasp-ceiling" || name == "cornell";
}

void add_grasp_options(CLI::App* cmd, ExperimentArgs& args) {
  cmd->add_option("--views", args.views,
                  "grasp-active, grasp-single, grasp-ceiling: a folder of views "
                  "(docs/DATASET.md); outcomes are drawn from its labels")
      ->type_name("DIR");
  cmd->add_option("--object", args.object,
                  "grasp-active, grasp-single, grasp-ceiling: an object of the simulated world (a "
                  "name from "
                  "'smoothbeta render --list', or an MJCF file .xml), rendered into <out>/views "
                  "and tried by the simulated hand")
      ->type_name("NAME");
  cmd->add_option("--train", args.train,
                  "grasp-transfer, grasp-ceiling: training objects, comma-separated view "
                  "folders, object names or MJCF files")
      ->type_name("LIST");
  cmd->add_option("--test", args.test, "grasp-transfer, grasp-ceiling: novel objects, as --train")
      ->type_name("LIST");
  cmd->add_option("--cache", args.cache, "ground-truth cache of rendered objects (as render's)")
      ->type_name("DIR");
  // The defaults shown are the Options structs' own, so help and behaviour cannot disagree.
  const experiments::GraspActiveOptions active;
  const experiments::GraspSingleOptions single;
  const experiments::GraspTransferOptions transfer;
  const experiments::GraspCeilingOptions ceiling;
  const RenderArgs render;
  const auto list = [](const std::vector<std::string>& names) { return join(names, ","); };
  cmd->add_option("--width", args.width,
                  "rendered views' width (" + render.width + ")" + kImageSideBounds.help())
      ->type_name("PX");
  cmd->add_option("--height", args.height,
                  "rendered views' height (" + render.height + ")" + kImageSideBounds.help())
      ->type_name("PX");
  cmd->add_option("--epochs", args.epochs,
                  "grasp-active: epochs, one trial per view each; cornell: epochs of the active "
                  "protocol, one grasp per training image each (0: batch only) (" +
                      std::to_string(active.epochs) + ")" + kEpochsBounds.help())
      ->type_name("N");
  cmd->add_option("--trials", args.trials,
                  "grasp-single: active grasps (" + std::to_string(single.trials) + ")" +
                      kSingleTrialsBounds.help() + "; grasp-transfer: batch trials (" +
                      std::to_string(transfer.trials) + ")" + kTransferTrialsBounds.help() +
                      "; grasp-ceiling: the model's trials per fold, 0 to leave it out (" +
                      std::to_string(ceiling.model_trials) + ")" + kCeilingTrialsBounds.help())
      ->type_name("N");
  cmd->add_option("--stride", args.stride,
                  "grasp-*: candidates every K-th pixel (" + std::to_string(active.stride) + ")" +
                      kGraspStrideBounds.help())
      ->type_name("K");
  cmd->add_option("--criteria", args.criteria,
                  "grasp-active (" + list(active.criteria) + "), grasp-single (" +
                      list(single.criteria) + "): criteria")
      ->type_name("LIST")
      ->each([&args](const std::string&) { args.criteria_given = true; });
  cmd->add_option("--control-sigma", args.control_sigma,
                  "grasp-transfer, grasp-ceiling: the robot's positioning error in pixels (" +
                      format_number(transfer.control_sigma) + ")")
      ->type_name("PX");
  cmd->add_option("--prior", args.prior,
                  "grasp-*: what every leave-one-out learning does with the prior, as fit's "
                  "--prior: fixed (the paper's Be(1, 1)), learned or adaptive (" +
                      std::string(to_string(active.prior)) + ")")
      ->type_name("NAME");
  cmd->add_option("--loss", args.loss,
                  "grasp-transfer: the leave-one-out loss of every start, as fit's --loss (" +
                      std::string(to_string(transfer.loss)) + ")")
      ->type_name("NAME");
  cmd->add_option("--min-strength", args.min_strength,
                  "grasp-transfer: with --prior adaptive, its least strength, as fit's "
                  "--min-strength (" +
                      format_number(transfer.strength_lower) + ")")
      ->type_name("R");
  cmd->add_flag("--balance-classes", args.balance_classes,
                "grasp-transfer: weight that loss so that successes and failures count for the "
                "same total, as fit's --balance-classes");
  const experiments::CornellOptions cornell;
  cmd->add_option("--data", args.data,
                  "cornell: a folder of the Cornell Grasping Dataset (pcdNNNNr.png, "
                  "pcdNNNNd.tiff, pcdNNNNcpos.txt, pcdNNNNcneg.txt)")
      ->type_name("DIR");
  cmd->add_option("--feature-set", args.feature_set,
                  "cornell: the features, paper or rgbd, as fit's --feature-set (" +
                      cornell.feature_set + ")")
      ->type_name("SET");
  cmd->add_option("--folds", args.folds,
                  "cornell: cross-validation folds, split by blocks of consecutive ids (" +
                      std::to_string(cornell.folds) +
                      "); grasp-ceiling: folds of one object's "
                      "views, view i in fold i mod N (" +
                      std::to_string(ceiling.folds) + ")")
      ->type_name("N");
  cmd->add_option("--ids", args.ids, "cornell: only the images whose ids lie in FIRST-LAST")
      ->type_name("FIRST-LAST");
  cmd->add_flag("--no-learners", args.no_learners,
                "cornell: leave out boosted trees, logistic regression and k-NN");
}

namespace {

void run_cornell_experiment(const ExperimentArgs& args,
                            const experiments::ExperimentOptions& options,
                            std::optional<int> stride, PriorMode prior) {
  if (!args.views.empty() || !args.object.empty() || !args.train.empty() || !args.test.empty() ||
      !args.trials.empty() || !args.runs.empty())
    throw std::invalid_argument(
        "cornell takes --data, --feature-set, --folds, --ids, --stride, --control-sigma, "
        "--prior, --epochs, --criteria and --relearn, not the simulated world's options");
  if (args.data.empty()) throw std::invalid_argument("cornell needs --data DIR");
  experiments::CornellOptions c;
  c.data = args.data;
  c.prior = prior;
  if (stride) c.stride = *stride;
  if (!args.feature_set.empty()) c.feature_set = args.feature_set;
  if (!args.folds.empty()) c.folds = integer("--folds", args.folds, Bounds{2, 100});
  if (!args.control_sigma.empty()) c.control_sigma = control_sigma_of(args.control_sigma);
  if (!args.ids.empty()) {
    const std::size_t dash = args.ids.find('-');
    if (dash == std::string::npos)
      throw std::invalid_argument("--ids: '" + args.ids + "' is not FIRST-LAST");
    c.first = integer("--ids", args.ids.substr(0, dash), Bounds{0, 99999999});
    c.last = integer("--ids", args.ids.substr(dash + 1), Bounds{0, 99999999});
  }
  c.learners = !args.no_learners;
  if (!args.epochs.empty()) c.epochs = integer("--epochs", args.epochs, kEpochsBounds);
  if (!args.criteria.empty()) c.criteria = parse_criteria(args.criteria);
  if (!args.relearn.empty())
    c.relearn_every = integer("--relearn", args.relearn, Bounds{1, kRelearnBounds.max});
  experiments::run_cornell(options, c);
}

void print_ceiling(const std::vector<experiments::CeilingScore>& scores) {
  std::size_t width = 6;
  for (const auto& s : scores) width = std::max(width, s.rule.size() + 2);
  std::cout << "grasp-ceiling: strict hits (a true grasp point, p >= 0.5, on the object) of "
               "the graspable held-out views\n";
  std::cout << "rule" << std::string(width - 4, ' ') << "strict\n";
  for (const auto& s : scores) {
    std::ostringstream hits;  // a whole count, or the expected one of a uniform draw
    hits.precision(3);
    hits << s.strict;
    std::cout << s.rule << std::string(width - s.rule.size(), ' ') << hits.str() << "/"
              << s.graspable << "\n";
  }
}

// grasp-ceiling: one object (--views or --object) judged fold by fold, or novel objects
// (--train and --test) judged from the training objects' views.
void run_ceiling_experiment(const ExperimentArgs& args,
                            const experiments::ExperimentOptions& options,
                            std::optional<int> stride) {
  if (!args.epochs.empty() || !args.criteria.empty() || !args.relearn.empty() ||
      !args.runs.empty() || !args.prior.empty() || !args.data.empty() ||
      !args.feature_set.empty() || !args.ids.empty() || args.no_learners)
    throw std::invalid_argument(
        "grasp-ceiling takes --views or --object, or --train and --test, and --folds, "
        "--trials, --stride and --control-sigma");
  const bool one_object = !args.views.empty() || !args.object.empty();
  const bool novel = !args.train.empty() || !args.test.empty();
  if (one_object == novel || (!args.views.empty() && !args.object.empty()) ||
      (novel && (args.train.empty() || args.test.empty())))
    throw std::invalid_argument(
        "grasp-ceiling needs either --views DIR or --object NAME (one object, judged fold by "
        "fold), or both --train and --test (novel objects)");
  experiments::GraspCeilingOptions g;
  if (stride) g.stride = *stride;
  if (!args.trials.empty()) g.model_trials = integer("--trials", args.trials, kCeilingTrialsBounds);
  if (!args.control_sigma.empty()) g.control_sigma = control_sigma_of(args.control_sigma);
  if (!args.folds.empty()) {
    if (novel) throw std::invalid_argument("--folds applies to one object, not to --train/--test");
    g.folds = integer("--folds", args.folds, Bounds{2, 100'000});
  }
  if (one_object) {
    const std::string source = args.views.empty() ? args.object : args.views;
    print_ceiling(experiments::run_grasp_ceiling(view_set_of(source, args, options), options, g));
  } else {
    const auto training = read_view_sets("--train", args.train, args, options);
    const auto test = read_view_sets("--test", args.test, args, options);
    print_ceiling(experiments::run_grasp_ceiling(training, test, options, g));
  }
}

}  // namespace

void run_grasp_experiment(const ExperimentArgs& args,
                          const experiments::ExperimentOptions& options) {
#ifdef SMOOTHBETA_HAVE_SIM
  experiments::AutoOracle oracle(render_options_of(args));
#else
  experiments::AutoOracle oracle;
#endif
  // Unless given, each experiment keeps its Options struct's stride.
  const std::optional<int> stride =
      args.stride.empty()
          ? std::nullopt
          : std::optional<int>(integer("--stride", args.stride, kGraspStrideBounds));
  const PriorMode prior = args.prior.empty()
                              ? PriorMode::kFixed
                              : parse_named_option("--prior", args.prior, parse_prior_mode);
  if (args.name != "grasp-transfer" &&
      (!args.loss.empty() || args.balance_classes || !args.min_strength.empty()))
    throw std::invalid_argument(
        "--loss, --balance-classes and --min-strength apply to grasp-transfer");
  if (args.name == "cornell") {
    run_cornell_experiment(args, options, stride, prior);
    return;
  }
  if (args.name == "grasp-ceiling") {
    run_ceiling_experiment(args, options, stride);
    return;
  }
  if (args.name == "grasp-active" || args.name == "grasp-single") {
    if (!args.train.empty() || !args.test.empty() || !args.control_sigma.empty())
      throw std::invalid_argument("--train, --test and --control-sigma apply to grasp-transfer");
    if (args.views.empty() == args.object.empty())
      throw std::invalid_argument(args.name +
                                  " needs either --views DIR (a folder of views) or --object NAME");
  }
  const std::string source = args.views.empty() ? args.object : args.views;
  if (args.name == "grasp-active") {
    if (!args.runs.empty() || !args.trials.empty())
      throw std::invalid_argument("--runs and --trials do not apply to grasp-active");
    experiments::GraspActiveOptions g;
    g.prior = prior;
    if (stride) g.stride = *stride;
    if (!args.epochs.empty()) g.epochs = integer("--epochs", args.epochs, kEpochsBounds);
    if (!args.relearn.empty()) g.relearn_every = integer("--relearn", args.relearn, kRelearnBounds);
    if (!args.criteria.empty()) g.criteria = parse_criteria(args.criteria);
    const vision::ViewSet views = view_set_of(source, args, options);
    print_table2(views.object.empty() ? args.views : views.object,
                 experiments::run_grasp_active(views, oracle, options, g));
  } else if (args.name == "grasp-single") {
    if (!args.epochs.empty())
      throw std::invalid_argument("--epochs does not apply to grasp-single");
    experiments::GraspSingleOptions g;
    g.prior = prior;
    if (stride) g.stride = *stride;
    if (!args.relearn.empty()) g.relearn_every = integer("--relearn", args.relearn, kRelearnBounds);
    if (!args.trials.empty()) g.trials = integer("--trials", args.trials, kSingleTrialsBounds);
    if (!args.runs.empty()) g.runs = integer("--runs", args.runs, kRunsBounds);
    if (!args.criteria.empty()) g.criteria = parse_criteria(args.criteria);
    experiments::run_grasp_single(view_set_of(source, args, options), oracle, options, g);
  } else {
    if (!args.views.empty() || !args.object.empty() || !args.epochs.empty() ||
        !args.criteria.empty() || !args.relearn.empty() || !args.runs.empty())
      throw std::invalid_argument(
          "grasp-transfer takes --train and --test, not --views, --object, --epochs, "
          "--criteria, --relearn or --runs");
    experiments::GraspTransferOptions g;
    g.prior = prior;
    if (!args.loss.empty()) g.loss = parse_named_option("--loss", args.loss, parse_loss);
    g.balance_classes = args.balance_classes;
    if (!args.min_strength.empty()) g.strength_lower = parse_min_strength(args.min_strength, prior);
    if (stride) g.stride = *stride;
    if (!args.trials.empty()) g.trials = integer("--trials", args.trials, kTransferTrialsBounds);
    if (!args.control_sigma.empty()) g.control_sigma = control_sigma_of(args.control_sigma);
    const auto training = read_view_sets("--train", args.train, args, options);
    const auto test = read_view_sets("--test", args.test, args, options);
    experiments::run_grasp_transfer(training, test, oracle, options, g);
  }
}

}  // namespace smoothbeta::cli
