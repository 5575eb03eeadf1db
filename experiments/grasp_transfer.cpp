#include "grasp_transfer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "grasp_baselines.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/control.hpp"
#include "smoothbeta/learner.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::experiments {

namespace {

enum Stream : std::uint64_t { kPick = 1, kOutcome, kStart, kTestOutcome, kTie };

std::string join_names(const std::vector<Index>& active, const std::vector<std::string>& names) {
  std::string out;
  for (const Index a : active) out += (out.empty() ? "" : ";") + names[static_cast<std::size_t>(a)];
  return out.empty() ? "none" : out;
}

std::string object_name(const ViewSet& set, std::size_t index) {
  return set.object.empty() ? "object" + std::to_string(index) : set.object;
}

// The largest true probability on the object's candidates over every view of `set` (`first`:
// view 0's, already known): whether the hand can lift the object at all, from any view the
// folder has. Only the maps are needed, one view at a time.
double object_max_true(const ViewSet& set, int stride, double first) {
  double best = first;
  for (std::size_t i = 1; i < set.views.size() && !std::isnan(best); ++i) {
    const LoadedView data = load_view(set, set.views[i]);
    best = std::max(best, candidate_truth(set.views[i], data, stride).max_on_object);
  }
  return best;
}

}  // namespace

void GraspTransferOptions::validate() const {
  if (trials < 2 || starts < 1 || max_evaluations < 1 || test_trials < 1)
    throw std::invalid_argument(
        "grasp-transfer: trials >= 2, and starts, max_evaluations, test_trials >= 1");
  if (!(start_spread >= 1.0 && std::isfinite(start_spread)))
    throw std::invalid_argument("grasp-transfer: start_spread must be >= 1");
  if (stride < 1) throw std::invalid_argument("grasp-transfer: --stride must be >= 1");
  if (!(random_sigma > 0.0 && std::isfinite(random_sigma)))
    throw std::invalid_argument("grasp-transfer: random_sigma must be > 0");
  if (!(control_sigma >= 0.0 && std::isfinite(control_sigma)))
    throw std::invalid_argument("grasp-transfer: --control-sigma must be >= 0");
}

void run_grasp_transfer(const std::vector<ViewSet>& training, const std::vector<ViewSet>& test,
                        GraspOracle& oracle, const ExperimentOptions& options,
                        const GraspTransferOptions& g) {
  options.validate();
  g.validate();
  if (training.empty() || test.empty())
    throw std::invalid_argument("grasp-transfer needs training and test objects");
  if (options.plots) plot_script("grasp_transfer.py");
  const std::string& dir = options.out_dir;
  make_output_dir(dir + "/maps");
  const std::uint64_t seed = stream_seed(options.seed, 1);
  const std::vector<std::string> names = bank_feature_names();
  const Index d = static_cast<Index>(names.size());

  // The training trials: in turn over the objects, and over each object's views. One view's
  // pool is in memory at a time and only the rows of its tried candidates are kept (all pools of
  // 105 views at 640 x 480 would take about 10 GB); trial t's row and outcome go to slot t, so
  // the model sees the trials in their order whatever the order the views are visited in.
  vision::FeatureScaler scaler;  // fitted on the first training object's first view
  RowMatrix rows(g.trials, d);
  std::vector<bool> outcomes(static_cast<std::size_t>(g.trials));
  std::vector<std::array<int, 3>> tried(static_cast<std::size_t>(g.trials));  // view, row, col
  const std::size_t objects = training.size();
  for (std::size_t o = 0; o < objects; ++o) {
    const std::size_t views = training[o].views.size();
    if (views == 0) throw std::invalid_argument("grasp-transfer: a training object has no views");
    for (std::size_t i = 0; i < views; ++i) {
      std::vector<int> visits;  // the trials t at view i of object o
      for (int t = static_cast<int>(o); t < g.trials; t += static_cast<int>(objects))
        if ((static_cast<std::size_t>(t) / objects) % views == i) visits.push_back(t);
      if (visits.empty()) continue;
      const PreparedView v = prepare_view(training[o], i, g.stride, scaler);
      for (const int t : visits) {
        const std::uint64_t draw = static_cast<std::uint64_t>(t);
        const Index k = random_candidate(v, g.random_sigma, seed, kPick, draw);
        const Pixel p = pixel_of(v, k);
        outcomes[static_cast<std::size_t>(t)] = oracle.try_grasp(
            *v.record, v.data, p.row, p.col,
            stream_seed(stream_seed(seed, kOutcome), draw));
        rows.row(t) = v.pool.row(k);
        tried[static_cast<std::size_t>(t)] = {v.record->index, p.row, p.col};
      }
    }
  }
  // The trials, in their order, told to a learner that never relearns on its own: the search
  // below is the paper's, from random starts.
  SmoothedBeta start(default_precision(d));
  start.set_feature_names(names);
  ActiveLearner learner(std::move(start), Criterion::random());
  Table trials({"trial", "object", "view", "row", "col", "outcome"});
  for (int t = 0; t < g.trials; ++t) {
    const std::size_t u = static_cast<std::size_t>(t);
    learner.tell(rows.row(t).transpose(), outcomes[u], !outcomes[u],
                 "{\"view\":" + std::to_string(tried[u][0]) + ",\"row\":" +
                     std::to_string(tried[u][1]) + ",\"col\":" + std::to_string(tried[u][2]) + "}");
    trials.integer(t).text(object_name(training[u % objects], u % objects));
    trials.integer(tried[u][0]).integer(tried[u][1]).integer(tried[u][2]);
    trials.integer(outcomes[u]).end_row();
  }
  const SmoothedBeta& trained = learner.model();
  const double success_rate = trained.successes().sum() / static_cast<double>(trained.size());
  report(options, "grasp-transfer: " + std::to_string(trained.size()) + " training trials on " +
                      std::to_string(training.size()) + " objects, " +
                      std::to_string(static_cast<int>(std::lround(100 * success_rate))) +
                      "% successes");

  // Leave-one-out from random starts (Sec. 6.3.2: "initialized with random values").
  Table starts({"start", "loss", "active", "features"});
  Table priors = prior_rows_table("start");
  std::vector<int> active_count(static_cast<std::size_t>(d), 0);
  BandwidthSummary best;
  std::optional<SmoothedBeta> best_model;      // the trained trials at the best start's result
  const VectorXd base = default_precision(d);  // the starts are spread around it
  for (int s = 0; s < g.starts; ++s) {
    BandwidthOptions b;
    b.max_evaluations = g.max_evaluations;
    b.prior = g.prior;
    b.loss = g.loss;
    b.balance_classes = g.balance_classes;
    b.strength_lower = g.strength_lower;
    b.initial_precision.resize(d);
    for (Index k = 0; k < d; ++k) {
      const double u = uniform01(seed, kStart, static_cast<std::uint64_t>(s * d + k));
      b.initial_precision(k) = base(k) * std::pow(g.start_spread, 2 * u - 1);
    }
    SmoothedBeta trial_model = trained;
    const BandwidthSummary summary = learn_precision(trial_model, b);
    for (const Index a : summary.active) ++active_count[static_cast<std::size_t>(a)];
    starts.integer(s).number(summary.loss).integer(static_cast<long long>(summary.active.size()));
    starts.text(join_names(summary.active, names)).end_row();
    priors.integer(s);
    add_prior_row(priors, summary);
    if (s == 0 || summary.loss < best.loss) {
      best = summary;
      best_model = std::move(trial_model);
    }
    report(options, "grasp-transfer: start " + std::to_string(s + 1) + "/" +
                        std::to_string(g.starts) + ": " + std::to_string(summary.active.size()) +
                        " active features, loss " + std::to_string(summary.loss));
  }
  const SmoothedBeta& model = *best_model;
  save_grasp_model(dir + "/model.sbm", model, scaler, best);
  Table features({"feature", "precision", "starts_active"});
  for (Index k = 0; k < d; ++k)
    if (best.precision(k) > 0.0 || active_count[static_cast<std::size_t>(k)] > 0)
      features.text(names[static_cast<std::size_t>(k)]).number(best.precision(k))
          .integer(active_count[static_cast<std::size_t>(k)]).end_row();

  // Each novel object: its first view with a true grasp point (issue 13, item 6: a row that
  // cannot succeed on its view says nothing of the model; the first view where none has one),
  // the two points, test_trials grasps at each.
  // Every best-point rule's point on the same views, judged by the ground truth.
  Table rules({"object", "view", "rule", "row", "col", "true", "strict"});
  Table table3({"object", "view", "point", "row", "col", "predicted", "expected", "variance",
                "successes", "trials", "true", "view_max_true", "object_max_true"});
  int trial_index = 0;
  for (std::size_t o = 0; o < test.size(); ++o) {
    vision::FeatureScaler same = scaler;  // the training statistics
    if (test[o].views.empty())
      throw std::invalid_argument("grasp-transfer: a test object has no views");
    std::size_t test_view = 0;
    while (test_view < test[o].views.size() && !test[o].views[test_view].graspable) ++test_view;
    if (test_view == test[o].views.size()) test_view = 0;
    const PreparedView v = prepare_view(test[o], test_view, g.stride, same);
    const BetaPosterior post = model.posterior(v.pool);
    const VectorXd mean = post.mean(), var = post.variance();
    const RowMatrix map = Eigen::Map<const RowMatrix>(mean.data(), v.rows, v.cols);
    ControlErrorOptions control;
    control.sigma = g.control_sigma / g.stride;  // in candidate-grid cells
    control.seed = stream_seed(seed, kTie);
    const ControlErrorPoint points = control_error_aware_point(map, control);
    const std::string object = object_name(test[o], o);
    // Could any point succeed? The test view's and the object's best true probability.
    const double view_max = candidate_truth(v).max_on_object;
    const double object_max = object_max_true(test[o], g.stride, view_max);
    for (const auto& [label, point] : {std::pair{"best", points.plain}, {"robust", points.robust}}) {
      const Index k = point.row * v.cols + point.col;
      const Pixel p = pixel_of(v, k);
      int successes = 0;
      for (int t = 0; t < g.test_trials; ++t, ++trial_index)
        successes += oracle.try_grasp(*v.record, v.data, p.row, p.col,
                                      stream_seed(stream_seed(seed, kTestOutcome),
                                                            static_cast<std::uint64_t>(trial_index)));
      table3.text(object).integer(v.record->index).text(label).integer(p.row).integer(p.col);
      table3.number(mean(k)).number(point.expected).number(var(k)).integer(successes);
      // The view's true success probability there (the simulated ground truth), when the
      // folder has one: it tells a wrong choice of point from an object the hand cannot hold.
      table3.integer(g.test_trials);
      table3.number(v.data.probability.empty() ? NAN : v.data.probability.at<float>(p.row, p.col));
      table3.number(view_max).number(object_max).end_row();
    }
    const std::vector<unsigned char> on_object = segmented_object(v);
    const CandidateTruth truth = candidate_truth(v);
    for (const std::string& rule_name : best_rule_names()) {
      BestPointOptions rule = parse_best_rule(rule_name);
      rule.control = control;
      const Index k = best_point(post, v.rows, v.cols, on_object, rule).candidate;
      const Pixel p = pixel_of(v, k);
      rules.text(object).integer(v.record->index).text(rule_name).integer(p.row).integer(p.col);
      rules.number(truth.has_probability ? truth.probability(k) : NAN);
      rules.integer(v.record->graspable && strict_hit(truth, k)).end_row();
    }
    const std::vector<float> values(mean.data(), mean.data() + mean.size());
    write_npy(dir + "/maps/" + object + ".npy", values.data(),
              {static_cast<std::size_t>(v.rows), static_cast<std::size_t>(v.cols)});
  }
  trials.write(dir + "/trials.csv");
  starts.write(dir + "/starts.csv");
  if (g.prior != PriorMode::kFixed) priors.write(dir + "/prior.csv");
  features.write(dir + "/features.csv");
  table3.write(dir + "/table3.csv");
  rules.write(dir + "/rules.csv");
  Table settings({"name", "value"});
  std::string train_dirs, test_dirs;
  for (const ViewSet& s : training) train_dirs += (train_dirs.empty() ? "" : ";") + std::filesystem::absolute(s.dir).string();
  for (const ViewSet& s : test) test_dirs += (test_dirs.empty() ? "" : ";") + std::filesystem::absolute(s.dir).string();
  settings.text("training").text(train_dirs).end_row();
  settings.text("test").text(test_dirs).end_row();
  settings.text("oracle").text(oracle.name()).end_row();
  settings.text("seed").text(std::to_string(options.seed)).end_row();
  settings.text("trials").integer(g.trials).end_row();
  settings.text("starts").integer(g.starts).end_row();
  settings.text("stride").integer(g.stride).end_row();
  settings.text("control_sigma").number(g.control_sigma).end_row();
  settings.text("test_trials").integer(g.test_trials).end_row();
  settings.text("prior").text(to_string(g.prior)).end_row();
  settings.text("loss").text(to_string(g.loss)).end_row();
  settings.text("balance_classes").integer(g.balance_classes ? 1 : 0).end_row();
  settings.text("strength_lower").number(g.strength_lower).end_row();
  settings.text("success_rate").number(success_rate).end_row();
  settings.text("active").integer(static_cast<long long>(best.active.size())).end_row();
  settings.write(dir + "/settings.csv");
  if (options.plots) {
    draw_figures("grasp_transfer.py", dir);
    report(options, "grasp-transfer: figures fig9.png and fig12.png in " + dir);
  }
}

}  // namespace smoothbeta::experiments
