#include "grasp_single.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "smoothbeta/seeds.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/learner.hpp"
#include "smoothbeta/npy.hpp"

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

}  // namespace

void GraspSingleOptions::validate() const {
  if (criteria.empty()) throw std::invalid_argument("grasp-single: no criteria");
  for (const std::string& c : criteria) parse_criterion(c);
  if (trials < 1 || runs < 1 || reference_trials < 2 || max_evaluations < 1)
    throw std::invalid_argument(
        "grasp-single: trials, runs, max_evaluations >= 1 and reference_trials >= 2");
  if (stride < 1) throw std::invalid_argument("grasp-single: --stride must be >= 1");
  if (!(random_sigma > 0.0 && std::isfinite(random_sigma)))
    throw std::invalid_argument("grasp-single: random_sigma must be > 0");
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
  LearnerOptions reference_options;
  reference_options.bandwidth.max_evaluations = g.max_evaluations;
  ActiveLearner reference(bootstrapped_model(views), Criterion::random(), reference_options);
  for (int t = 0; t < g.reference_trials; ++t) {
    const PreparedView& v = views[static_cast<std::size_t>(t) % views.size()];
    const Index k = random_candidate(v, g.random_sigma, seed, kReference, t);
    const Pixel p = pixel_of(v, k);
    const bool y = oracle.try_grasp(*v.record, v.data, p.row, p.col,
                                    stream_seed(stream_seed(seed, kReferenceOutcome), t));
    reference.tell(v.pool.row(k).transpose(), y, !y);
  }
  const BandwidthSummary learned = reference.relearn();
  const VectorXd reference_map = reference.model().posterior(views[0].pool).mean();
  write_map(dir + "/maps/reference.npy", views[0], reference_map);
  report(options, "grasp-single: reference from " + std::to_string(reference.model().size()) +
                      " trials, " + std::to_string(learned.active.size()) + " active features");

  Table accumulated({"criterion", "run", "trial", "view", "row", "col", "outcome", "successes"});
  Table accumulated_mean({"criterion", "trial", "successes", "successes_sd"});
  Table map_error({"criterion", "run", "high_error", "low_error"});
  for (const std::string& name : g.criteria) {
    const Criterion criterion = parse_criterion(name);
    std::vector<std::vector<double>> successes(static_cast<std::size_t>(g.trials));
    for (int run = 0; run < g.runs; ++run) {
      const std::uint64_t run_seed = stream_seed(seed, 100 + static_cast<std::uint64_t>(run));
      LearnerOptions learner_options;  // the precisions stay at their start, as in the paper
      learner_options.seed = run_seed;
      ActiveLearner learner(bootstrapped_model(views), criterion, learner_options);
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
      const VectorXd map = learner.model().posterior(views[0].pool).mean();
      if (run == 0) {
        write_map(dir + "/maps/" + name + ".npy", views[0], map);
        // Run 0's final model of each criterion, the first criterion's also as model.sbm.
        save_grasp_model(dir + "/models/" + name + ".sbm", learner.model(), scaler, std::nullopt);
        if (name == g.criteria.front())
          save_grasp_model(dir + "/model.sbm", learner.model(), scaler, std::nullopt);
      }
      std::vector<double> high, low;
      for (Index i = 0; i < map.size(); ++i)
        (reference_map(i) > 0.5 ? high : low).push_back(std::abs(map(i) - reference_map(i)));
      map_error.text(name).integer(run);
      map_error.number(high.empty() ? NAN : mean_of(high)).number(low.empty() ? NAN : mean_of(low));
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
  settings.text("stride").integer(g.stride).end_row();
  settings.text("random_sigma").number(g.random_sigma).end_row();
  settings.text("reference_trials").integer(g.reference_trials).end_row();
  settings.text("reference_active").integer(static_cast<long long>(learned.active.size())).end_row();
  settings.write(dir + "/settings.csv");
  if (options.plots) {
    draw_figures("grasp_single.py", dir);
    report(options, "grasp-single: figure fig10.png in " + dir);
  }
}

}  // namespace smoothbeta::experiments
