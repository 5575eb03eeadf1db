#include "grasp_active.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "grasp_baselines.hpp"
#include "grasp_common.hpp"
#include "grasp_transfer.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/control.hpp"
#include "smoothbeta/learner.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::experiments {

namespace {

// The positioning error of the robust best-point rules, in image pixels: grasp-transfer's
// (Fig. 12), so that both experiments judge the same rule.
const double kRuleControlSigma = GraspTransferOptions{}.control_sigma;

// The bootstrap trials, added to the model and to the trials table (epoch 0).
void add_initial_trials(SmoothedBeta& model, const std::vector<PreparedView>& views,
                        Table& trials, const std::string& criterion) {
  for (const BootstrapTrial& b : bootstrap_trials(views)) {
    const PreparedView& v = views[b.view];
    model.add(v.pool.row(b.candidate).transpose(), b.outcome, 1.0 - b.outcome);
    const Pixel p = pixel_of(v, b.candidate);
    trials.text(criterion).integer(0).integer(v.record->index).integer(p.row).integer(p.col);
    trials.number(b.outcome).number(NAN).end_row();
  }
}

// Where a trial made without asking was made, for the store's log.
std::string where_text(const PreparedView& view, const Pixel& p) {
  return "{\"view\":" + std::to_string(view.record->index) + ",\"row\":" +
         std::to_string(p.row) + ",\"col\":" + std::to_string(p.col) + "}";
}

// One entry's answer on one view: the point it names, and whether it says that the view has a
// grasp point at all (a model: some candidate's mean is above 0.5).
struct Answer {
  Index candidate = 0;
  bool claims_point = true;
  double mean = NAN;    // the model's mean at the point (nan for a baseline)
  long above_half = 0;  // candidates predicted above 0.5 (a baseline: 1 if it claims a point)
};

// Scores one entry's answer on one view: its Table 2 counts, the true probability at its point
// (graspable views) and its row of views.csv.
void score_answer(const std::string& name, const PreparedView& view, const CandidateTruth& truth,
                  const Answer& a, CriterionScore& cs, std::vector<double>& true_at_best,
                  Table& per_view) {
  const Index k = a.candidate;
  const Pixel p = pixel_of(view, k);
  const bool graspable = view.record->graspable;
  // The older verdict: the point is a mask point. A view without a grasp point is answered
  // right, in both verdicts, only by naming no point.
  const bool correct =
      graspable ? view.data.mask.at<unsigned char>(p.row, p.col) != 0 : !a.claims_point;
  // The strict one (the headline): a true grasp point (p >= 0.5) on the object itself, not on
  // the table beside it, where the simulated hand may still straddle a thin part.
  const bool strict = graspable ? strict_hit(truth, k) : !a.claims_point;
  const int on_object = truth.on_object[static_cast<std::size_t>(k)];
  (graspable ? cs.graspable_total : cs.non_graspable_total) += 1;
  (graspable ? cs.graspable_correct : cs.non_graspable_correct) += correct;
  if (graspable) {
    cs.graspable_strict += strict;
    if (correct && on_object == 1) ++cs.graspable_on_object;
    if (on_object < 0) cs.on_object_known = false;
    true_at_best.push_back(truth.probability(k));
  }
  per_view.text(name).integer(view.record->index).integer(graspable).integer(p.row);
  per_view.integer(p.col).number(a.mean).integer(a.above_half).integer(correct);
  per_view.integer(on_object).number(truth.probability(k)).integer(strict).end_row();
}

// An entry's Table 2 row, once every view is scored.
void finish_score(CriterionScore& cs, const std::vector<double>& true_at_best, Table& table2) {
  cs.true_at_best_mean = true_at_best.empty() ? NAN : mean_of(true_at_best);
  table2.text(cs.criterion).integer(cs.graspable_correct).integer(cs.graspable_total);
  table2.integer(cs.non_graspable_correct).integer(cs.non_graspable_total);
  table2.integer(cs.graspable_on_object).integer(cs.graspable_strict);
  table2.number(cs.true_at_best_mean).number(cs.expected_strict_fraction).end_row();
}

// difficulty.csv: how much of the object is a true grasp point, per view and over the
// graspable views; returns the mean over the graspable views of each one's fraction, which is
// what a point drawn uniformly on the silhouette scores in expectation (nan where the folder
// does not know the object's pixels).
double write_difficulty(const std::vector<PreparedView>& views,
                        const std::vector<CandidateTruth>& truths, const std::string& path) {
  Table t({"view", "graspable", "grid_graspable", "object_pixels", "grasp_pixels", "fraction",
           "max_true"});
  long long graspable = 0, grid = 0, object = 0, grasp = 0;
  double max_true = NAN;
  std::vector<double> fractions;
  bool known = true;
  for (std::size_t v = 0; v < views.size(); ++v) {
    const CandidateTruth& x = truths[v];
    const bool g = views[v].record->graspable;
    const double fraction = !x.knows_object ? NAN
                            : x.object_candidates > 0
                                ? static_cast<double>(x.object_grasp_candidates) /
                                      static_cast<double>(x.object_candidates)
                                : 0.0;
    t.integer(views[v].record->index).integer(g).integer(x.grid_graspable);
    t.integer(x.knows_object ? x.object_candidates : -1);
    t.integer(x.knows_object ? x.object_grasp_candidates : -1);
    t.number(fraction).number(x.max_on_object).end_row();
    if (!g) continue;
    known = known && x.knows_object;
    ++graspable;
    grid += x.grid_graspable;
    object += x.object_candidates;
    grasp += x.object_grasp_candidates;
    fractions.push_back(fraction);
    if (!(max_true >= x.max_on_object)) max_true = x.max_on_object;
  }
  t.text("total").integer(graspable).integer(grid).integer(known ? object : -1);
  t.integer(known ? grasp : -1);
  t.number(known && object > 0 ? static_cast<double>(grasp) / static_cast<double>(object) : NAN);
  t.number(max_true).end_row();
  t.write(path);
  return known && !fractions.empty() ? mean_of(fractions) : NAN;
}

}  // namespace

LearnerOptions grasp_active_learner_options(const GraspActiveOptions& g, std::size_t views,
                                            std::uint64_t run_seed) {
  LearnerOptions o;
  o.relearn_every = static_cast<Index>(g.relearn_every) * static_cast<Index>(views);
  o.bandwidth.max_evaluations = g.max_evaluations;
  o.bandwidth.prior = g.prior;
  o.seed = run_seed;  // selections from stream_seed(stream_seed(run_seed, kSelectStream), n)
  return o;
}

void GraspActiveOptions::validate() const {
  if (criteria.empty()) throw std::invalid_argument("grasp-active: no criteria");
  for (const std::string& c : criteria) parse_criterion(c);
  if (epochs < 1) throw std::invalid_argument("grasp-active: epochs must be >= 1");
  if (stride < 1) throw std::invalid_argument("grasp-active: --stride must be >= 1");
  if (!(random_sigma > 0.0 && std::isfinite(random_sigma)))
    throw std::invalid_argument("grasp-active: random_sigma must be > 0");
  if (relearn_every < 0) throw std::invalid_argument("grasp-active: --relearn must be >= 0");
  if (max_evaluations < 1) throw std::invalid_argument("grasp-active: max_evaluations >= 1");
  check_prior_is_learned("grasp-active", prior, relearn_every);
}

std::vector<CriterionScore> run_grasp_active(const ViewSet& set, GraspOracle& oracle,
                                             const ExperimentOptions& options,
                                             const GraspActiveOptions& g) {
  options.validate();
  g.validate();
  if (options.plots) plot_script("grasp_active.py");
  const std::string& dir = options.out_dir;
  make_output_dir(dir);
  make_output_dir(dir + "/maps");
  make_output_dir(dir + "/models");
  const std::vector<std::string> names = bank_feature_names();
  const auto prep_start = std::chrono::steady_clock::now();
  vision::FeatureScaler scaler;
  const std::vector<PreparedView> views = prepare_views(set, g.stride, scaler);
  const Index dims = static_cast<Index>(names.size());
  report(options, "grasp-active: " + std::to_string(views.size()) + " views, " +
                      std::to_string(views[0].pool.rows()) + " candidates each, features in " +
                      std::to_string(std::chrono::duration<double>(
                                         std::chrono::steady_clock::now() - prep_start)
                                         .count()) +
                      " s");

  Table trials({"criterion", "epoch", "view", "row", "col", "outcome", "score"});
  Table per_view({"criterion", "view", "graspable", "best_row", "best_col", "best_mean",
                  "above_half", "correct", "on_object", "true_probability", "strict_correct"});
  // The strict count of every best-point rule (control.hpp), beside the paper's (the mean's
  // argmax, which table2.csv reports).
  Table rules({"criterion", "rule", "graspable_strict", "graspable_total"});
  std::vector<std::vector<unsigned char>> objects;
  for (const PreparedView& view : views) objects.push_back(segmented_object(view));
  Table table2({"criterion", "graspable_correct", "graspable_total", "non_graspable_correct",
                "non_graspable_total", "graspable_on_object", "strict_correct", "true_at_best_mean",
                "expected_strict_fraction"});
  // What the folder says about every candidate, read once: the verdicts and the baselines.
  std::vector<CandidateTruth> truths;
  truths.reserve(views.size());
  for (const PreparedView& view : views) {
    truths.push_back(candidate_truth(view));
    if (truths.back().grid_graspable != view.record->graspable)
      report(options, "grasp-active: warning: view " + std::to_string(view.record->index) +
                          (view.record->graspable
                               ? " is graspable, but no candidate is a true grasp point (p >= 0.5)"
                               : " has no grasp point in its mask, but a candidate has p >= 0.5"));
  }
  const double expected_uniform = write_difficulty(views, truths, dir + "/difficulty.csv");
  Table precision_table({"criterion", "epoch", "active", "features"});
  Table prior_table = prior_rows_table("criterion", {"epoch"});
  std::vector<CriterionScore> scores;
  // Every criterion meets the same outcome draws for its k-th trial.
  const std::uint64_t run_seed = stream_seed(options.seed, 1);

  for (const std::string& name : g.criteria) {
    const Criterion criterion = parse_criterion(name);
    const bool random = name == "random";
    const auto start = std::chrono::steady_clock::now();
    SmoothedBeta model(default_precision(dims));
    model.set_feature_names(names);
    add_initial_trials(model, views, trials, name);
    // The bootstrap trials are the model's at construction: the schedule counts from after
    // them, so relearning every relearn_every epochs is every relearn_every * views trials.
    ActiveLearner learner(std::move(model), criterion,
                          grasp_active_learner_options(g, views.size(), run_seed));
    for (int epoch = 1; epoch <= g.epochs; ++epoch) {
      for (const PreparedView& view : views) {
        const std::uint64_t t = static_cast<std::uint64_t>(learner.model().size());
        Choice choice;
        choice.score = NAN;
        if (random)
          choice.index = random_candidate(view, g.random_sigma, run_seed, kRandomPickStream, t);
        else
          choice = learner.ask(view.pool)[0];
        const Pixel p = pixel_of(view, choice.index);
        const bool success = oracle.try_grasp(
            *view.record, view.data, p.row, p.col,
            stream_seed(stream_seed(run_seed, kOutcomeStream), t));
        // The random baseline's picks were never asked for: they are told as trials made
        // without asking.
        const TellResult told =
            random ? learner.tell(view.pool.row(choice.index).transpose(), success, !success,
                                  where_text(view, p))
                   : learner.tell(choice.trial, success, !success);
        trials.text(name).integer(epoch).integer(view.record->index).integer(p.row).integer(p.col);
        trials.number(success).number(choice.score).end_row();
        if (told.search) {
          std::string active;
          for (const Index a : told.search->active) active += (active.empty() ? "" : ";") + names[a];
          precision_table.text(name).integer(epoch);
          precision_table.integer(static_cast<long long>(told.search->active.size()));
          precision_table.text(active.empty() ? "none" : active).end_row();
          prior_table.text(name).integer(epoch);
          add_prior_row(prior_table, *told.search);
        }
      }
      std::ostringstream line;
      line.precision(3);
      line << "grasp-active: " << name << ": epoch " << epoch << "/" << g.epochs << ", "
           << learner.model().size() << " trials, "
           << active_features(learner.model().precision()).size() << " active features ("
           << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
           << " s)";
      report(options, line.str());
    }

    CriterionScore cs;
    cs.criterion = name;
    cs.trials = static_cast<int>(learner.model().size());
    cs.on_object_known = true;
    std::vector<double> true_at_best;
    for (std::size_t v = 0; v < views.size(); ++v) {
      const PreparedView& view = views[v];
      const VectorXd mean = learner.pool_cache(view.pool).posterior().mean();
      Answer a;
      a.candidate = seeded_argmax(mean, stream_seed(run_seed, kTieStream));
      a.mean = mean(a.candidate);
      a.above_half = static_cast<long>((mean.array() > 0.5).count());
      a.claims_point = a.mean > 0.5;
      score_answer(name, view, truths[v], a, cs, true_at_best, per_view);
      const std::vector<float> map(mean.data(), mean.data() + mean.size());
      write_npy(dir + "/maps/" + name + "_view" + std::to_string(view.record->index) + ".npy",
                map.data(), {static_cast<std::size_t>(view.rows), static_cast<std::size_t>(view.cols)});
    }
    finish_score(cs, true_at_best, table2);
    for (const std::string& rule_name : best_rule_names()) {
      BestPointOptions rule = parse_best_rule(rule_name);
      rule.control.sigma = kRuleControlSigma / g.stride;
      rule.control.seed = stream_seed(run_seed, kTieStream);
      long strict = 0, total = 0;
      for (std::size_t v = 0; v < views.size(); ++v) {
        if (!views[v].record->graspable) continue;
        const BestPoint b = best_point(learner.pool_cache(views[v].pool).posterior(), views[v].rows,
                                       views[v].cols, objects[v], rule);
        strict += strict_hit(truths[v], b.candidate);
        ++total;
      }
      rules.text(name).text(rule_name).integer(strict).integer(total).end_row();
    }
    report(options, "grasp-active: " + name + ": strict " + std::to_string(cs.graspable_strict) +
                        "/" + std::to_string(cs.graspable_total) + ", graspable views " +
                        std::to_string(cs.graspable_correct) + "/" +
                        std::to_string(cs.graspable_total) + ", non-graspable " +
                        std::to_string(cs.non_graspable_correct) + "/" +
                        std::to_string(cs.non_graspable_total));
    scores.push_back(cs);
    // The final model of each criterion, and the first criterion's as model.sbm.
    save_grasp_model(dir + "/models/" + name + ".sbm", learner.model(), scaler,
                     learner.last_search());
    if (name == g.criteria.front())
      save_grasp_model(dir + "/model.sbm", learner.model(), scaler, learner.last_search());
  }
  // The rules that learn nothing, and the upper bound, on the same views and verdicts. The
  // silhouette's rules need every view's segmentation with the object's body id.
  const bool knows_object = std::all_of(truths.begin(), truths.end(),
                                        [](const CandidateTruth& t) { return t.knows_object; });
  if (!knows_object)
    report(options,
           "grasp-active: no segmentation with camera.object_body in every view: "
           "the silhouette baselines are left out");
  for (const Baseline b : available_baselines(knows_object)) {
    CriterionScore cs;
    cs.criterion = baseline_name(b);
    cs.on_object_known = true;
    if (b == Baseline::kUniformSilhouette) cs.expected_strict_fraction = expected_uniform;
    std::vector<double> true_at_best;
    for (std::size_t v = 0; v < views.size(); ++v) {
      // Each seed draws anew, from a stream no other choice uses.
      const double u = uniform01(run_seed, kUniformSilhouetteStream, v);
      const BaselineAnswer answer = baseline_answer(b, views[v], truths[v], u);
      Answer a;
      a.candidate = answer.candidate;
      a.claims_point = answer.claims_point;
      a.above_half = answer.claims_point ? 1 : 0;
      score_answer(cs.criterion, views[v], truths[v], a, cs, true_at_best, per_view);
    }
    finish_score(cs, true_at_best, table2);
    scores.push_back(cs);
  }
  trials.write(dir + "/trials.csv");
  per_view.write(dir + "/views.csv");
  table2.write(dir + "/table2.csv");
  rules.write(dir + "/rules.csv");
  precision_table.write(dir + "/precision.csv");
  if (g.prior != PriorMode::kFixed) prior_table.write(dir + "/prior.csv");
  Table settings = view_settings(set, oracle, options.seed);
  settings.text("epochs").integer(g.epochs).end_row();
  settings.text("stride").integer(g.stride).end_row();
  settings.text("random_sigma").number(g.random_sigma).end_row();
  settings.text("relearn_every").integer(g.relearn_every).end_row();
  settings.text("max_evaluations").integer(g.max_evaluations).end_row();
  settings.text("prior").text(to_string(g.prior)).end_row();
  settings.write(dir + "/settings.csv");
  if (options.plots) {
    draw_figures("grasp_active.py", dir);
    report(options, "grasp-active: panels in " + dir + "/panels");
  }
  return scores;
}

}  // namespace smoothbeta::experiments
