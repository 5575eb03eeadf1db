#include "grasp_ceiling.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numeric>
#include <opencv2/core/eigen.hpp>
#include <optional>
#include <random>
#include <stdexcept>

#include "grasp_baselines.hpp"
#include "learners.hpp"
#include "smoothbeta/active.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/control.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::experiments {

namespace {

enum Stream : std::uint64_t { kExamples = 1, kModelTrials, kSearch, kTie };

// A view of the study: training only (fold -1), or held out in fold `fold` and used for
// training in every other fold.
struct ViewRef {
  const ViewSet* set;
  std::size_t index;
  std::string object;
  int fold;
};

// One view's training examples: standardised rows and their strict verdicts.
struct Examples {
  cv::Mat x;  // CV_32F
  std::vector<int> labels;
};

Examples view_examples(const PreparedView& v, const CandidateTruth& truth, int per_view,
                       std::uint64_t seed) {
  // Where the folder does not know the object's pixels every candidate that is no grasp point
  // counts as "other" and none as off the object.
  std::vector<Index> grasp, other, off;
  for (Index k = 0; k < v.pool.rows(); ++k) {
    const std::size_t u = static_cast<std::size_t>(k);
    if (strict_hit(truth, k))
      grasp.push_back(k);
    else
      (truth.on_object[u] == 0 ? off : other).push_back(k);
  }
  std::mt19937_64 draw(seed);
  Examples out;
  std::vector<Index> chosen;
  const std::pair<std::vector<Index>*, int> groups[] = {
      {&grasp, per_view}, {&other, per_view}, {&off, per_view / 2}};
  for (const auto& [group, cap] : groups) {
    std::shuffle(group->begin(), group->end(), draw);
    const std::size_t keep = std::min(group->size(), static_cast<std::size_t>(cap));
    chosen.insert(chosen.end(), group->begin(), group->begin() + static_cast<long>(keep));
    out.labels.insert(out.labels.end(), keep, group == &grasp ? 1 : 0);
  }
  if (!chosen.empty()) out.x = as_float(v.pool(chosen, Eigen::all));
  return out;
}

// The largest score among `allowed` (their indices into the pool), ties broken by the seed.
Index best_of(const VectorXd& score, const std::vector<Index>& allowed, std::uint64_t seed) {
  return allowed[static_cast<std::size_t>(seeded_argmax(score, seed))];
}

std::vector<CeilingScore> run_study(const std::vector<ViewRef>& views, int folds,
                                    const ExperimentOptions& options,
                                    const GraspCeilingOptions& g) {
  options.validate();
  g.validate();
  const std::string& dir = options.out_dir;
  make_output_dir(dir);
  const std::uint64_t seed = stream_seed(options.seed, 1);
  const std::vector<std::string> names = bank_feature_names();
  const auto trains_some_fold = [&](const ViewRef& r) {
    return r.fold < 0 || folds > 1;  // a held-out view trains the other folds, if any
  };
  if (std::none_of(views.begin(), views.end(), trains_some_fold))
    throw std::invalid_argument("grasp-ceiling: no training views");
  // The training examples of every view that some fold learns from, one view at a time. The
  // first of them fits the standardisation (prepare_view, on an empty scaler), as a robot's
  // first image would, before any held-out view is prepared.
  vision::FeatureScaler scaler;
  std::vector<Examples> examples(views.size());
  for (std::size_t i = 0; i < views.size(); ++i) {
    if (!trains_some_fold(views[i])) continue;
    const PreparedView v = prepare_view(*views[i].set, views[i].index, g.stride, scaler);
    examples[i] = view_examples(v, candidate_truth(v), g.per_view,
                                stream_seed(stream_seed(seed, kExamples), i));
    report(options, "grasp-ceiling: examples of " + views[i].object + " view " +
                        std::to_string(views[i].index) + " (" + std::to_string(i + 1) + " of " +
                        std::to_string(views.size()) + ")");
  }

  Table choices({"fold", "object", "view", "graspable", "rule", "row", "col", "true", "strict"});
  Table training({"fold", "examples", "grasp_points", "model_trials", "model_active"});
  std::vector<CeilingScore> scores;
  std::map<std::string, std::size_t> slot;  // rule -> its entry of scores
  for (int f = 0; f < folds; ++f) {
    cv::Mat x;
    std::vector<int> labels;
    for (std::size_t i = 0; i < views.size(); ++i)
      if (views[i].fold != f && !examples[i].labels.empty()) {
        x.push_back(examples[i].x);
        labels.insert(labels.end(), examples[i].labels.begin(), examples[i].labels.end());
      }
    if (labels.empty()) throw std::invalid_argument("grasp-ceiling: a fold has no examples");
    const long long positives = std::count(labels.begin(), labels.end(), 1);
    if (positives == 0 || positives == static_cast<long long>(labels.size()))
      throw std::invalid_argument(
          "grasp-ceiling: the training views of a fold hold " +
          std::string(positives == 0 ? "no true grasp point" : "nothing but grasp points") +
          ": the learners need both outcomes");
    const ReferenceLearners learners(x, labels);
    // The model on a seeded subset of the same examples, its precisions by leave-one-out.
    std::optional<SmoothedBeta> model;
    Index model_trials = 0;
    long long active = 0;
    if (g.model_trials > 0) {
      std::vector<int> order(labels.size());
      std::iota(order.begin(), order.end(), 0);
      std::mt19937_64 draw(stream_seed(stream_seed(seed, kModelTrials), f));
      std::shuffle(order.begin(), order.end(), draw);
      order.resize(std::min(order.size(), static_cast<std::size_t>(g.model_trials)));
      model_trials = static_cast<Index>(order.size());
      RowMatrix all(x.rows, x.cols);  // cv2eigen fills a row-major matrix of the right size
      cv::cv2eigen(x, all);
      VectorXd successes(model_trials);
      for (Index t = 0; t < model_trials; ++t)
        successes(t) = labels[static_cast<std::size_t>(order[static_cast<std::size_t>(t)])];
      model.emplace(all(order, Eigen::all), successes, VectorXd::Ones(model_trials) - successes,
                    default_precision(x.cols));
      model->set_feature_names(names);
      BandwidthOptions b;
      b.max_evaluations = g.max_evaluations;
      b.seed = stream_seed(stream_seed(seed, kSearch), f);
      active = static_cast<long long>(learn_precision(*model, b).active.size());
    }
    training.integer(f).integer(static_cast<long long>(labels.size())).integer(positives);
    training.integer(model_trials).integer(active).end_row();
    report(options, "grasp-ceiling: fold " + std::to_string(f + 1) + " of " +
                        std::to_string(folds) + ": " + std::to_string(labels.size()) +
                        " examples, " + std::to_string(positives) + " grasp points" +
                        (model ? ", the model " + std::to_string(active) + " active features"
                               : std::string()));

    for (std::size_t i = 0; i < views.size(); ++i) {
      if (views[i].fold != f) continue;
      const PreparedView v = prepare_view(*views[i].set, views[i].index, g.stride, scaler);
      const CandidateTruth truth = candidate_truth(v);
      const bool graspable = v.record->graspable;
      const std::uint64_t tie = stream_seed(stream_seed(seed, kTie), i);
      const auto record = [&](const std::string& rule, Index k, double strict) {
        const Pixel p = pixel_of(v, k);
        choices.integer(f).text(views[i].object).integer(v.record->index).integer(graspable);
        choices.text(rule).integer(p.row).integer(p.col);
        choices.number(truth.probability(k)).number(graspable ? strict : 0.0).end_row();
        if (slot.find(rule) == slot.end()) {
          slot[rule] = scores.size();
          scores.push_back({rule, 0.0, 0});
        }
        CeilingScore& s = scores[slot[rule]];
        if (graspable) {
          s.strict += strict;
          ++s.graspable;
        }
      };
      const auto hit = [&](Index k) { return strict_hit(truth, k) ? 1.0 : 0.0; };
      // The learners on what the view's own segmentation calls the object.
      const std::vector<unsigned char> flags = segmented_object(v);
      std::vector<Index> allowed;
      for (Index k = 0; k < v.pool.rows(); ++k)
        if (flags[static_cast<std::size_t>(k)]) allowed.push_back(k);
      if (allowed.empty()) {
        allowed.resize(static_cast<std::size_t>(v.pool.rows()));
        std::iota(allowed.begin(), allowed.end(), Index{0});
      }
      for (const auto& [name, score] : learners.scores(as_float(v.pool(allowed, Eigen::all)))) {
        const Index k = best_of(score, allowed, tie);
        record(name + "+object", k, hit(k));
      }
      if (model) {
        const BetaPosterior post = model->posterior(v.pool);
        for (const char* name : {"mean+object", "lower+object", "robust+object"}) {
          BestPointOptions rule = parse_best_rule(name);
          rule.control.sigma = g.control_sigma / g.stride;  // in candidate-grid cells
          rule.control.seed = tie;
          const Index k = best_point(post, v.rows, v.cols, flags, rule).candidate;
          record(std::string("model:") + name, k, hit(k));
        }
      }
      if (truth.knows_object) {  // the baselines that need the object's pixels
        const BaselineAnswer centroid = baseline_answer(Baseline::kCentroid, v, truth, 0.0);
        record(baseline_name(Baseline::kCentroid), centroid.candidate, hit(centroid.candidate));
        // A point drawn uniformly on the object scores, in expectation, the share of its
        // candidates that are true grasp points; shown at the centroid.
        const double share = truth.object_candidates > 0
                                 ? static_cast<double>(truth.object_grasp_candidates) /
                                       static_cast<double>(truth.object_candidates)
                                 : 0.0;
        record(baseline_name(Baseline::kUniformSilhouette), centroid.candidate, share);
      }
      const BaselineAnswer bound = baseline_answer(Baseline::kUpperBound, v, truth, 0.0);
      record(baseline_name(Baseline::kUpperBound), bound.candidate,
             bound.claims_point ? hit(bound.candidate) : 0.0);
    }
  }
  Table summary({"rule", "strict", "graspable", "rate", "standard_error"});
  for (const CeilingScore& s : scores) {
    const double rate = s.graspable > 0 ? s.strict / s.graspable : NAN;
    summary.text(s.rule).number(s.strict).integer(s.graspable).number(rate);
    summary.number(s.graspable > 0 ? std::sqrt(rate * (1.0 - rate) / s.graspable) : NAN);
    summary.end_row();
  }
  choices.write(dir + "/choices.csv");
  training.write(dir + "/training.csv");
  summary.write(dir + "/ceiling.csv");
  Table settings({"name", "value"});
  std::vector<std::string> folders;  // every view folder once, in the order of the study
  for (const ViewRef& r : views) {
    const std::string folder = std::filesystem::absolute(r.set->dir).string();
    if (std::find(folders.begin(), folders.end(), folder) == folders.end())
      folders.push_back(folder);
  }
  std::string joined;
  for (const std::string& f : folders) joined += (joined.empty() ? "" : ";") + f;
  settings.text("views").text(joined).end_row();
  settings.text("seed").text(std::to_string(options.seed)).end_row();
  settings.text("folds").integer(folds).end_row();
  settings.text("stride").integer(g.stride).end_row();
  settings.text("per_view").integer(g.per_view).end_row();
  settings.text("model_trials").integer(g.model_trials).end_row();
  settings.text("max_evaluations").integer(g.max_evaluations).end_row();
  settings.text("control_sigma").number(g.control_sigma).end_row();
  settings.write(dir + "/settings.csv");
  return scores;
}

std::string object_of(const ViewSet& set, std::size_t index) {
  return set.object.empty() ? "object" + std::to_string(index) : set.object;
}

}  // namespace

void GraspCeilingOptions::validate() const {
  if (folds < 1) throw std::invalid_argument("grasp-ceiling: --folds must be >= 1");
  if (stride < 1) throw std::invalid_argument("grasp-ceiling: --stride must be >= 1");
  if (per_view < 1) throw std::invalid_argument("grasp-ceiling: per_view must be >= 1");
  if (model_trials < 0) throw std::invalid_argument("grasp-ceiling: --trials must be >= 0");
  if (max_evaluations < 1)
    throw std::invalid_argument("grasp-ceiling: max_evaluations must be >= 1");
  if (!(control_sigma >= 0.0 && std::isfinite(control_sigma)))
    throw std::invalid_argument("grasp-ceiling: --control-sigma must be >= 0");
}

std::vector<CeilingScore> run_grasp_ceiling(const ViewSet& views, const ExperimentOptions& options,
                                            const GraspCeilingOptions& g) {
  g.validate();
  if (views.views.size() < 2)
    throw std::invalid_argument("grasp-ceiling needs at least 2 views of the object");
  const int folds = std::min(g.folds, static_cast<int>(views.views.size()));
  if (folds < 2)
    throw std::invalid_argument(
        "grasp-ceiling: one object needs --folds >= 2, so that every "
        "view is judged from others");
  std::vector<ViewRef> refs;
  for (std::size_t i = 0; i < views.views.size(); ++i)
    refs.push_back({&views, i, object_of(views, 0), static_cast<int>(i % folds)});
  return run_study(refs, folds, options, g);
}

std::vector<CeilingScore> run_grasp_ceiling(const std::vector<ViewSet>& training,
                                            const std::vector<ViewSet>& test,
                                            const ExperimentOptions& options,
                                            const GraspCeilingOptions& g) {
  if (training.empty() || test.empty())
    throw std::invalid_argument("grasp-ceiling needs training and test objects");
  std::vector<ViewRef> refs;
  for (std::size_t o = 0; o < training.size(); ++o) {
    if (training[o].views.empty())
      throw std::invalid_argument("grasp-ceiling: a training object has no views");
    for (std::size_t i = 0; i < training[o].views.size(); ++i)
      refs.push_back({&training[o], i, object_of(training[o], o), -1});
  }
  for (std::size_t o = 0; o < test.size(); ++o) {
    const auto& v = test[o].views;
    if (v.empty()) throw std::invalid_argument("grasp-ceiling: a test object has no views");
    // grasp-transfer's test view: the first with a grasp point, else the first.
    const auto at =
        std::find_if(v.begin(), v.end(), [](const ViewRecord& r) { return r.graspable; });
    const std::size_t index = at == v.end() ? 0 : static_cast<std::size_t>(at - v.begin());
    refs.push_back({&test[o], index, object_of(test[o], training.size() + o), 0});
  }
  return run_study(refs, 1, options, g);
}

}  // namespace smoothbeta::experiments
