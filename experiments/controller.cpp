#include "controller.hpp"

#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "smoothbeta/seeds.hpp"
#include "smoothbeta/control.hpp"
#include "smoothbeta/learner.hpp"

namespace smoothbeta::experiments {

namespace {

constexpr double kHalfPi = 1.5707963267948966;
constexpr Index kDims = 4;    // x1, x2, x3, rho
constexpr Index kAction = 3;  // the column of rho
const std::vector<std::string> kCriteria = {"random", "variance", "ei"};

// Independent uniform streams of one run, one per purpose, so that every criterion of a run
// meets the same initial trials, candidate pools, test objects and outcome draws.
enum Stream : std::uint64_t { kInitial = 1, kPool, kTestObjects, kErrorPoints, kOutcome, kTest, kSelect };

struct Streams {
  std::uint64_t run_seed;
  double uniform(Stream stream, std::uint64_t i) const {
    return static_cast<double>(
               stream_seed(stream_seed(run_seed, stream), i) >> 11) *
           0x1.0p-53;
  }
};

// Rows of (x1, x2, x3, rho): x1, x2 in [0.1, 1] (so atan(x1 / x2) spans most of [0, pi/2]),
// x3 in [0, 1], rho in [0, pi/2]; draws first + 4 r .. first + 4 r + 3 of the stream.
RowMatrix random_points(const Streams& s, Stream stream, std::uint64_t first, Index rows) {
  RowMatrix p(rows, kDims);
  for (Index r = 0; r < rows; ++r) {
    const std::uint64_t k = first + 4 * static_cast<std::uint64_t>(r);
    p(r, 0) = 0.1 + 0.9 * s.uniform(stream, k);
    p(r, 1) = 0.1 + 0.9 * s.uniform(stream, k + 1);
    p(r, 2) = s.uniform(stream, k + 2);
    p(r, 3) = kHalfPi * s.uniform(stream, k + 3);
  }
  return p;
}

double true_probability(const ControllerOptions& c, double x1, double x2, double rho) {
  const double z = (rho - std::atan(x1 / x2)) / c.width;
  return c.peak * std::exp(-0.5 * z * z);
}

struct EpochResult {
  int trials = 0;
  double successes = 0, expected = 0, mse = 0;
  VectorXd precision;
};

EpochResult evaluate(const SmoothedBeta& model, const ControllerOptions& c, const Streams& s,
                     const RowMatrix& objects, const RowMatrix& error_points, int epoch) {
  EpochResult e;
  e.trials = static_cast<int>(model.size());
  e.precision = model.precision();
  ActionSpaceOptions space;
  space.columns = {kAction};
  space.lower = VectorXd::Constant(1, 0.0);
  space.upper = VectorXd::Constant(1, kHalfPi);
  space.steps = c.action_steps;
  const ActionChoices chosen = choose_actions(model, objects, space);  // Eq. 14
  for (Index i = 0; i < objects.rows(); ++i) {
    const double p = true_probability(c, objects(i, 0), objects(i, 1), chosen.actions(i, 0));
    e.expected += p;
    const std::uint64_t draw = static_cast<std::uint64_t>(epoch) * 1000003u + static_cast<std::uint64_t>(i);
    e.successes += s.uniform(kTest, draw) < p;
  }
  const VectorXd mean = model.posterior(error_points).mean();
  for (Index i = 0; i < error_points.rows(); ++i) {
    const double d = mean(i) - true_probability(c, error_points(i, 0), error_points(i, 1),
                                                error_points(i, 3));
    e.mse += d * d;
  }
  e.mse /= static_cast<double>(error_points.rows());
  return e;
}

// The outcome of trying `point` as the model's next trial: a Bernoulli draw of the true
// probability, from the trial's number.
double outcome_of(const ControllerOptions& c, const Streams& s, const SmoothedBeta& model,
                  const Eigen::Ref<const VectorXd>& point) {
  const double p = true_probability(c, point(0), point(1), point(3));
  return s.uniform(kOutcome, static_cast<std::uint64_t>(model.size())) < p ? 1.0 : 0.0;
}

std::vector<EpochResult> run_once(const ControllerOptions& c, const Criterion& criterion,
                                  int epochs, std::uint64_t run_seed) {
  const Streams s{run_seed};
  const RowMatrix objects = random_points(s, kTestObjects, 0, c.test_objects).leftCols(3);
  const RowMatrix error_points = random_points(s, kErrorPoints, 0, c.error_points);
  SmoothedBeta model(VectorXd::Constant(kDims, c.precision));
  model.set_feature_names({"x1", "x2", "x3", "rho"});
  const RowMatrix initial = random_points(s, kInitial, 0, c.initial);
  for (Index i = 0; i < initial.rows(); ++i) {
    const double y = outcome_of(c, s, model, initial.row(i).transpose());
    model.add(initial.row(i).transpose(), y, 1.0 - y);
  }
  // The initial trials are the model's; the learner selects from stream kSelect of the run.
  LearnerOptions learner_options;
  learner_options.relearn_every = c.relearn_every;
  learner_options.seed = stream_seed(run_seed, kSelect);
  ActiveLearner learner(std::move(model), criterion, learner_options);
  if (c.relearn_every > 0) learner.relearn();  // from the initial trials on

  std::vector<EpochResult> results{evaluate(learner.model(), c, s, objects, error_points, 0)};
  for (int epoch = 1; epoch <= epochs; ++epoch) {
    const RowMatrix pool = random_points(
        s, kPool, static_cast<std::uint64_t>(epoch) * 4 * static_cast<std::uint64_t>(c.pool),
        c.pool);
    for (int t = 0; t < c.epoch; ++t) {
      const Choice choice = learner.ask(pool)[0];
      const double y = outcome_of(c, s, learner.model(), pool.row(choice.index).transpose());
      learner.tell(choice.trial, y, 1.0 - y);
    }
    learner.forget_pool(pool);  // the next epoch's pool may take its place in memory
    results.push_back(evaluate(learner.model(), c, s, objects, error_points, epoch));
  }
  return results;
}

}  // namespace

void ControllerOptions::validate() const {
  if (epoch < 1) throw std::invalid_argument("controller: the epoch must have >= 1 trial");
  if (initial < 2) throw std::invalid_argument("controller: need >= 2 initial trials");
  if (pool < epoch) throw std::invalid_argument("controller: the pool must hold an epoch");
  if (test_objects < 1 || error_points < 1 || action_steps < 2)
    throw std::invalid_argument("controller: test_objects, error_points >= 1, action_steps >= 2");
  if (!(peak > 0.0 && peak <= 1.0) || !(width > 0.0 && std::isfinite(width)))
    throw std::invalid_argument("controller: peak in (0, 1] and width > 0");
  if (relearn_every < 0) throw std::invalid_argument("--relearn must be >= 0");
  if (!(std::isfinite(precision) && precision > 0.0))
    throw std::invalid_argument("--precision must be finite and > 0");
}

void run_controller(const ExperimentOptions& options, const ControllerOptions& c) {
  options.validate();
  c.validate();
  const int runs = options.runs > 0 ? options.runs : ControllerOptions::kDefaultRuns;
  const int queries = options.queries > 0 ? options.queries : ControllerOptions::kDefaultQueries;
  const int epochs = (queries + c.epoch - 1) / c.epoch;
  if (options.plots) plot_script("controller.py");
  const std::string& dir = options.out_dir;
  make_output_dir(dir);

  Table runs_table({"criterion", "run", "epoch", "trials", "successes", "expected_successes",
                    "mse", "w_x1", "w_x2", "w_x3", "w_rho"});
  Table mean_table({"criterion", "epoch", "trials", "successes", "successes_sd",
                    "expected_successes", "expected_successes_sd", "mse", "mse_sd"});
  Table summary({"criterion", "successes_first", "successes_final", "expected_final", "mse_first",
                 "mse_final", "mse_mean_over_epochs", "runs_with_x3_off_final"});
  for (const std::string& name : kCriteria) {
    const Criterion criterion = parse_criterion(name);
    const auto start = std::chrono::steady_clock::now();
    std::vector<std::vector<EpochResult>> all;
    for (int run = 0; run < runs; ++run) {
      all.push_back(run_once(c, criterion, epochs,
                             stream_seed(options.seed, 1 + static_cast<std::uint64_t>(run))));
      for (int e = 0; e <= epochs; ++e) {
        const EpochResult& r = all.back()[static_cast<std::size_t>(e)];
        runs_table.text(name).integer(run).integer(e).integer(r.trials).number(r.successes);
        runs_table.number(r.expected).number(r.mse);
        for (Index k = 0; k < kDims; ++k) runs_table.number(r.precision(k));
        runs_table.end_row();
      }
    }
    std::vector<double> mse_means;
    int x3_off = 0;
    for (int e = 0; e <= epochs; ++e) {
      std::vector<double> succ, expected, mse;
      for (const auto& run : all) {
        const EpochResult& r = run[static_cast<std::size_t>(e)];
        succ.push_back(r.successes);
        expected.push_back(r.expected);
        mse.push_back(r.mse);
        if (e == epochs) x3_off += r.precision(2) == 0.0;
      }
      mean_table.text(name).integer(e).integer(all[0][static_cast<std::size_t>(e)].trials);
      mean_table.number(mean_of(succ)).number(sd_of(succ)).number(mean_of(expected));
      mean_table.number(sd_of(expected)).number(mean_of(mse)).number(sd_of(mse)).end_row();
      mse_means.push_back(mean_of(mse));
    }
    const auto at = [&](int e, double EpochResult::*field) {
      std::vector<double> v;
      for (const auto& run : all) v.push_back(run[static_cast<std::size_t>(e)].*field);
      return mean_of(v);
    };
    summary.text(name).number(at(0, &EpochResult::successes)).number(at(epochs, &EpochResult::successes));
    summary.number(at(epochs, &EpochResult::expected)).number(at(0, &EpochResult::mse));
    summary.number(at(epochs, &EpochResult::mse)).number(mean_of(mse_means)).integer(x3_off);
    summary.end_row();
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::ostringstream line;
    line.precision(3);
    line << "controller: " << name << ": " << runs << " runs of " << epochs << " epochs, "
         << at(epochs, &EpochResult::successes) << " successes of " << c.test_objects
         << " after the last (" << seconds << " s)";
    report(options, line.str());
  }
  runs_table.write(dir + "/fig7_runs.csv");
  mean_table.write(dir + "/fig7.csv");
  summary.write(dir + "/summary.csv");

  Table settings({"name", "value"});
  const auto setting = [&](const std::string& key, double value) {
    settings.text(key).number(value).end_row();
  };
  setting("runs", runs);
  setting("queries", epochs * c.epoch);
  settings.text("seed").text(std::to_string(options.seed)).end_row();
  setting("epoch", c.epoch);
  setting("initial", c.initial);
  setting("pool", c.pool);
  setting("test_objects", c.test_objects);
  setting("action_steps", c.action_steps);
  setting("error_points", c.error_points);
  setting("peak", c.peak);
  setting("width", c.width);
  setting("relearn_every", c.relearn_every);
  setting("precision", c.precision);
  settings.write(dir + "/settings.csv");
  if (options.plots) {
    draw_figures("controller.py", dir);
    report(options, "controller: figure fig7.png in " + dir);
  }
}

}  // namespace smoothbeta::experiments
