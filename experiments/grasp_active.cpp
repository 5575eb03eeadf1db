#include "grasp_active.hpp"

#include "grasp_common.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/learner.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::experiments {

namespace {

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

// 1 if pixel p of the view shows the object (its segmentation holds the object's body id, which
// `smoothbeta render` writes as the camera's "object_body"), 0 if not, -1 if the folder does not
// say.
int on_object_at(const PreparedView& view, const Pixel& p) {
  const auto& camera = view.record->camera;
  if (view.data.segmentation.empty() || !camera || !camera->object_body) return -1;
  const int body = *camera->object_body;
  return static_cast<int>(std::lround(view.data.segmentation.at<float>(p.row, p.col))) == body;
}

// Where a trial made without asking was made, for the store's log.
std::string where_text(const PreparedView& view, const Pixel& p) {
  return "{\"view\":" + std::to_string(view.record->index) + ",\"row\":" +
         std::to_string(p.row) + ",\"col\":" + std::to_string(p.col) + "}";
}

}  // namespace

LearnerOptions grasp_active_learner_options(const GraspActiveOptions& g, std::size_t views,
                                            std::uint64_t run_seed) {
  LearnerOptions o;
  o.relearn_every = static_cast<Index>(g.relearn_every) * static_cast<Index>(views);
  o.bandwidth.max_evaluations = g.max_evaluations;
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
                  "above_half", "correct", "on_object", "true_probability"});
  Table table2({"criterion", "graspable_correct", "graspable_total", "non_graspable_correct",
                "non_graspable_total", "graspable_on_object"});
  Table precision_table({"criterion", "epoch", "active", "features"});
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
    for (std::size_t v = 0; v < views.size(); ++v) {
      const PreparedView& view = views[v];
      const VectorXd mean = learner.pool_cache(view.pool).posterior().mean();
      const Index best = seeded_argmax(mean, stream_seed(run_seed, kTieStream));
      const Pixel p = pixel_of(view, best);
      const long above = (mean.array() > 0.5).count();
      const bool graspable = view.record->graspable;
      const bool correct = graspable ? view.data.mask.at<unsigned char>(p.row, p.col) != 0
                                     : mean(best) <= 0.5;
      // The stricter reading, closer to labels drawn on the object: correct and on the object
      // itself rather than on the table beside it, where the hand may still straddle it.
      const int on_object = on_object_at(view, p);
      (graspable ? cs.graspable_total : cs.non_graspable_total) += 1;
      (graspable ? cs.graspable_correct : cs.non_graspable_correct) += correct;
      if (graspable && correct && on_object == 1) ++cs.graspable_on_object;
      if (graspable && on_object < 0) cs.on_object_known = false;
      const double truth =
          view.data.probability.empty() ? NAN : view.data.probability.at<float>(p.row, p.col);
      per_view.text(name).integer(view.record->index).integer(graspable).integer(p.row);
      per_view.integer(p.col).number(mean(best)).integer(above).integer(correct);
      per_view.integer(on_object).number(truth).end_row();
      const std::vector<float> map(mean.data(), mean.data() + mean.size());
      write_npy(dir + "/maps/" + name + "_view" + std::to_string(view.record->index) + ".npy",
                map.data(), {static_cast<std::size_t>(view.rows), static_cast<std::size_t>(view.cols)});
    }
    table2.text(name).integer(cs.graspable_correct).integer(cs.graspable_total);
    table2.integer(cs.non_graspable_correct).integer(cs.non_graspable_total);
    table2.integer(cs.graspable_on_object).end_row();
    report(options, "grasp-active: " + name + ": graspable views " +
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
  trials.write(dir + "/trials.csv");
  per_view.write(dir + "/views.csv");
  table2.write(dir + "/table2.csv");
  precision_table.write(dir + "/precision.csv");
  Table settings = view_settings(set, oracle, options.seed);
  settings.text("epochs").integer(g.epochs).end_row();
  settings.text("stride").integer(g.stride).end_row();
  settings.text("random_sigma").number(g.random_sigma).end_row();
  settings.text("relearn_every").integer(g.relearn_every).end_row();
  settings.text("max_evaluations").integer(g.max_evaluations).end_row();
  settings.write(dir + "/settings.csv");
  if (options.plots) {
    draw_figures("grasp_active.py", dir);
    report(options, "grasp-active: panels in " + dir + "/panels");
  }
  return scores;
}

}  // namespace smoothbeta::experiments
