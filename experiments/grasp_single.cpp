#include "grasp_single.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "grasp_baselines.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/learner.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::experiments {

namespace {

// kSelect is the learner's (learner.hpp): run r selects from the learner seeded with run r's
// seed.
enum Stream : std::uint64_t {
  kSelect = kLearnerSelectStream,
  kOutcome,
  kRandomPick,
  kReference,
  kReferenceOutcome
};
static_assert(kSelect == 1, "the streams of grasp-single are numbered from the learner's");

SmoothedBeta bootstrapped_model(const std::vector<PreparedView>& views) {
  const Index d = views.front().pool.cols();
  SmoothedBeta model(default_precision(d));
  model.set_feature_names(bank_feature_names());
  for (const BootstrapTrial& b : bootstrap_trials(views))
    model.add(views[b.view].pool.row(b.candidate).transpose(), b.outcome, 1.0 - b.outcome);
  return model;
}

void write_map(const std::string& path, const PreparedView& v, const VectorXd& mean) {
  const std::vector<float> values(mean.data(), mean.data() + mean.size());
  write_npy(path, values.data(),
            {static_cast<std::size_t>(v.rows), static_cast<std::size_t>(v.cols)});
}

// The learner options of the reference and of the runs: the same leave-one-out search, so that
// the runs' maps differ from the reference's by their trials, not by how precisions are learned.
LearnerOptions single_learner_options(const GraspSingleOptions& g, Index relearn_every,
                                      std::uint64_t seed) {
  LearnerOptions o;
  o.relearn_every = relearn_every;
  o.bandwidth.max_evaluations = g.max_evaluations;
  o.bandwidth.prior = g.prior;
  o.seed = seed;
  return o;
}

// The view whose maps are compared (issue 13): the first with a grasp point, else view 0. On a
// view without one, a map of 0 everywhere is perfect and the errors say nothing of learning.
std::size_t map_view_index(const std::vector<PreparedView>& views) {
  for (std::size_t i = 0; i < views.size(); ++i)
    if (views[i].record->graspable) return i;
  return 0;
}

// Mean absolute differences of a map on one view's candidates, split by region: on the
// object, and on the rest of what the camera sees (the table; pixels where nothing is seen,
// segmentation -1, are left out). Each is nan where the folder cannot say or the region is empty.
struct RegionError {
  double object = NAN, table = NAN;
};
RegionError region_error(const PreparedView& view, const CandidateTruth& truth, const VectorXd& map,
                         const VectorXd& against) {
  RegionError e;
  if (!truth.knows_object || !against.allFinite()) return e;
  std::vector<double> object, table;
  for (Index k = 0; k < map.size(); ++k) {
    const Pixel p = pixel_of(view, k);
    const bool on_object = truth.on_object[static_cast<std::size_t>(k)] == 1;
    if (!on_object && view.data.segmentation.at<float>(p.row, p.col) < 0.0f) continue;
    (on_object ? object : table).push_back(std::abs(map(k) - against(k)));
  }
  if (!object.empty()) e.object = mean_of(object);
  if (!table.empty()) e.table = mean_of(table);
  return e;
}

}  // namespace

void GraspSingleOptions::validate() const {
  if (criteria.empty()) throw std::invalid_argument("grasp-single: no criteria");
  for (const std::string& c : criteria) parse_criterion(c);
  if (trials < 1 || runs < 1 || reference_trials < 2 || max_evaluations < 1)
    throw std::invalid_argument(
        "grasp-single: trials, runs, max_evaluations >= 1 and reference_trials >= 2");
  if (stride < 1) throw std::invalid_argument("grasp-single: --stride must be >= 1");
  if (relearn_every < 0)
    throw std::invalid_argument("grasp-single: --relearn must be >= 0, got " +
                                std::to_string(relearn_every));
  if (!(random_sigma > 0.0 && std::isfinite(random_sigma)))
    throw std::invalid_argument("grasp-single: random_sigma must be > 0");
  check_prior_is_learned("grasp-single", prior, relearn_every);
}

void run_grasp_single(const ViewSet& set, GraspOracle& oracle, const ExperimentOptions& options,
                      const GraspSingleOptions& g) {
  options.validate();
  g.validate();
  if (options.plots) plot_script("grasp_single.py");
  const std::string& dir = options.out_dir;
  make_output_dir(dir + "/maps");
  make_output_dir(dir + "/models");
  vision::FeatureScaler scaler;
  const std::vector<PreparedView> views = prepare_views(set, g.stride, scaler);
  const std::uint64_t seed = stream_seed(options.seed, 1);

  // The batch reference: random trials over the views, told without asking, then the
  // precisions learned once.
  ActiveLearner reference(bootstrapped_model(views), Criterion::random(),
                          single_learner_options(g, 0, 0));
  for (int t = 0; t < g.reference_trials; ++t) {
    const PreparedView& v = views[static_cast<std::size_t>(t) % views.size()];
    const Index k = random_candidate(v, g.random_sigma, seed, kReference, t);
    const Pixel p = pixel_of(v, k);
    const bool y = oracle.try_grasp(*v.record, v.data, p.row, p.col,
                                    stream_seed(stream_seed(seed, kReferenceOutcome), t));
    reference.tell(v.pool.row(k).transpose(), y, !y);
  }
  const BandwidthSummary learned = reference.relearn();
  const PreparedView& shown = views[map_view_index(views)];
  const VectorXd reference_map = reference.model().posterior(shown.pool).mean();
  write_map(dir + "/maps/reference.npy", shown, reference_map);
  // The compared view's ground truth, for the map errors by region.
  const CandidateTruth truth = candidate_truth(shown);
  const RegionError reference_true = region_error(shown, truth, reference_map, truth.probability);
  report(options, "grasp-single: reference from " + std::to_string(reference.model().size()) +
                      " trials, " + std::to_string(learned.active.size()) + " active features");

  Table accumulated({"criterion", "run", "trial", "view", "row", "col", "outcome", "successes"});
  Table accumulated_mean({"criterion", "trial", "successes", "successes_sd"});
  Table map_error({"criterion", "run", "high_error", "low_error", "object_error_true",
                   "table_error_true", "object_error_reference", "table_error_reference",
                   "active"});
  for (const std::string& name : g.criteria) {
    const Criterion criterion = parse_criterion(name);
    std::vector<std::vector<double>> successes(static_cast<std::size_t>(g.trials));
    for (int run = 0; run < g.runs; ++run) {
      const std::uint64_t run_seed = stream_seed(seed, 100 + static_cast<std::uint64_t>(run));
      // Relearning every relearn_every grasps happens in the tell that completes them.
      ActiveLearner learner(bootstrapped_model(views), criterion,
                            single_learner_options(g, g.relearn_every, run_seed));
      int total = 0;
      for (int t = 0; t < g.trials; ++t) {
        const PreparedView& v = views[static_cast<std::size_t>(t) % views.size()];
        const bool random = name == "random";
        Choice choice;
        if (random)
          choice.index = random_candidate(v, g.random_sigma, run_seed, kRandomPick, t);
        else
          choice = learner.ask(v.pool)[0];
        const Pixel p = pixel_of(v, choice.index);
        const bool y = oracle.try_grasp(*v.record, v.data, p.row, p.col,
                                        stream_seed(stream_seed(run_seed, kOutcome), t));
        if (random)
          learner.tell(v.pool.row(choice.index).transpose(), y, !y);
        else
          learner.tell(choice.trial, y, !y);
        total += y;
        successes[static_cast<std::size_t>(t)].push_back(total);
        accumulated.text(name).integer(run).integer(t + 1).integer(v.record->index);
        accumulated.integer(p.row).integer(p.col).integer(y).integer(total).end_row();
      }
      // And once more at the end, unless the last grasp's tell just did.
      if (g.relearn_every > 0 && learner.searched_at() != learner.model().size()) learner.relearn();
      const VectorXd map = learner.model().posterior(shown.pool).mean();
      if (run == 0) {
        write_map(dir + "/maps/" + name + ".npy", shown, map);
        // Run 0's final model of each criterion, the first criterion's also as model.sbm.
        save_grasp_model(dir + "/models/" + name + ".sbm", learner.model(), scaler,
                         learner.last_search());
        if (name == g.criteria.front())
          save_grasp_model(dir + "/model.sbm", learner.model(), scaler, learner.last_search());
      }
      std::vector<double> high, low;
      for (Index i = 0; i < map.size(); ++i)
        (reference_map(i) > 0.5 ? high : low).push_back(std::abs(map(i) - reference_map(i)));
      map_error.text(name).integer(run);
      map_error.number(high.empty() ? NAN : mean_of(high)).number(low.empty() ? NAN : mean_of(low));
      const RegionError vs_true = region_error(shown, truth, map, truth.probability);
      const RegionError vs_reference = region_error(shown, truth, map, reference_map);
      map_error.number(vs_true.object).number(vs_true.table);
      map_error.number(vs_reference.object).number(vs_reference.table);
      map_error.integer(
          static_cast<long long>(active_features(learner.model().precision()).size()));
      map_error.end_row();
    }
    for (int t = 0; t < g.trials; ++t) {
      const std::vector<double>& s = successes[static_cast<std::size_t>(t)];
      accumulated_mean.text(name).integer(t + 1).number(mean_of(s)).number(sd_of(s)).end_row();
    }
    std::ostringstream line;
    line.precision(3);
    line << "grasp-single: " << name << ": " << mean_of(successes.back()) << " successes in "
         << g.trials << " grasps (mean of " << g.runs << " runs)";
    report(options, line.str());
  }
  accumulated.write(dir + "/accumulated.csv");
  accumulated_mean.write(dir + "/accumulated_mean.csv");
  map_error.write(dir + "/map_error.csv");
  Table settings = view_settings(set, oracle, options.seed);
  settings.text("trials").integer(g.trials).end_row();
  settings.text("runs").integer(g.runs).end_row();
  settings.text("map_view").integer(shown.record->index).end_row();
  settings.text("stride").integer(g.stride).end_row();
  settings.text("random_sigma").number(g.random_sigma).end_row();
  settings.text("reference_trials").integer(g.reference_trials).end_row();
  settings.text("prior").text(to_string(g.prior)).end_row();
  settings.text("reference_active").integer(static_cast<long long>(learned.active.size())).end_row();
  settings.text("reference_object_error_true").number(reference_true.object).end_row();
  settings.text("reference_table_error_true").number(reference_true.table).end_row();
  settings.text("relearn_every").integer(g.relearn_every).end_row();
  settings.text("max_evaluations").integer(g.max_evaluations).end_row();
  settings.write(dir + "/settings.csv");
  if (options.plots) {
    draw_figures("grasp_single.py", dir);
    report(options, "grasp-single: figure fig10.png in " + dir);
  }
}

}  // namespace smoothbeta::experiments
