#include "sine.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "smoothbeta/seeds.hpp"
#include "smoothbeta/learner.hpp"

namespace smoothbeta::experiments {

namespace {

constexpr int kDensityLevels = 101;  // p = 0.005, 0.015, ..., 0.995 in the density grids
// Grid points where p is within 0.1 of 0 or 1: the "peaks" (and troughs) of the sine, where
// Eq. 13 concentrates its queries.
constexpr double kPeakMargin = 0.4;

// The criteria of Fig. 6, and the four panels of Fig. 5 (the paper's Fig. 5 "EI" is Eq. 13).
const std::vector<std::string> kCriteria = {"random", "variance", "entropy", "ei", "ei-extreme"};
const std::vector<std::string> kFigure5 = {"entropy", "variance", "ei-extreme", "random"};

struct Problem {
  RowMatrix grid;  // grid x 1
  VectorXd p;      // true probability at each grid point
};

Problem make_problem(const SineOptions& sine) {
  Problem pr{RowMatrix(sine.grid, 1), VectorXd(sine.grid)};
  for (int i = 0; i < sine.grid; ++i) {
    const double x = -1.0 + 2.0 * i / (sine.grid - 1);
    pr.grid(i, 0) = x;
    pr.p(i) = 0.5 * (1.0 + std::sin(sine.c * x));
  }
  return pr;
}

double density_level(int k) { return (k + 0.5) / kDensityLevels; }

void add_density_rows(Table& table, const std::string* criterion, const Problem& pr,
                      const BetaPosterior& post) {
  for (Index i = 0; i < post.size(); ++i) {
    const BetaDist dist = post.at(i);
    for (int k = 0; k < kDensityLevels; ++k) {
      if (criterion) table.text(*criterion);
      table.number(pr.grid(i, 0)).number(density_level(k));
      table.number(std::exp(dist.log_pdf(density_level(k)))).end_row();
    }
  }
}

struct Errors {
  double mean = 0.0, mode = 0.0, peak_mean = 0.0, off_peak_mean = 0.0;
  double precision = 0.0;  // the kernel precision the posterior was computed with
};

Errors errors(const Problem& pr, const BetaPosterior& post) {
  Errors e;
  for (Index i = 0; i < post.size(); ++i) {
    const BetaDist dist = post.at(i);
    const double dm = dist.mean() - pr.p(i), dmode = dist.mode() - pr.p(i);
    e.mean += dm * dm;
    e.mode += dmode * dmode;
    (std::abs(pr.p(i) - 0.5) > kPeakMargin ? e.peak_mean : e.off_peak_mean) += dm * dm;
  }
  return e;
}

// One run of one criterion: `queries` trials, each at the grid point the criterion picks.
struct RunResult {
  std::vector<Errors> after;    // after query 1, 2, ...
  std::vector<Index> queried;   // grid index of each query
  std::vector<double> outcome;  // 1 success, 0 failure
  BetaPosterior at_figure;      // posterior after figure_queries queries
  int peak_queries = 0;         // queries at grid points within 0.1 of p = 0 or 1
  int peak_queries_figure = 0;  // of them, among the first figure_queries
};

RunResult run_once(const Problem& pr, const SineOptions& sine, const Criterion& criterion,
                   int queries, int figure_queries, std::uint64_t run_seed) {
  SmoothedBeta model(VectorXd::Constant(1, sine.precision));
  model.set_feature_names({"x"});
  // Query q selects from stream_seed(stream_seed(run_seed, 1), q), the learner's stream.
  LearnerOptions learner_options;
  learner_options.relearn_every = sine.relearn_every;
  learner_options.seed = run_seed;
  ActiveLearner learner(std::move(model), criterion, learner_options);
  RunResult r;
  for (int q = 0; q < queries; ++q) {
    const Choice choice = learner.ask(pr.grid)[0];
    const Index j = choice.index;
    // Outcome draws depend on the run and the query number only, so every criterion of a run
    // sees the same sequence of uniform numbers.
    const double y = uniform01(run_seed, 2 * static_cast<std::uint64_t>(q) + 1) < pr.p(j);
    learner.tell(choice.trial, y, 1.0 - y);
    r.queried.push_back(j);
    r.outcome.push_back(y);
    const bool at_peak = std::abs(pr.p(j) - 0.5) > kPeakMargin;
    r.peak_queries += at_peak;
    if (q < figure_queries) r.peak_queries_figure += at_peak;
    const BetaPosterior post = learner.pool_cache(pr.grid).posterior();
    r.after.push_back(errors(pr, post));
    r.after.back().precision = learner.model().precision()(0);
    if (q + 1 == figure_queries) r.at_figure = post;
  }
  return r;
}

void write_figure1(const std::string& dir, const Problem& pr, const SineOptions& sine,
                   std::uint64_t seed) {
  SmoothedBeta model(VectorXd::Constant(1, sine.precision));
  Table obs({"x", "outcome"});
  for (int i = 0; i < sine.figure_observations; ++i) {
    const double x = -1.0 + 2.0 * uniform01(seed, 2 * static_cast<std::uint64_t>(i));
    const double p = 0.5 * (1.0 + std::sin(sine.c * x));
    const double y = uniform01(seed, 2 * static_cast<std::uint64_t>(i) + 1) < p;
    model.add(VectorXd::Constant(1, x), y, 1.0 - y);
    obs.number(x).number(y).end_row();
  }
  obs.write(dir + "/fig1_observations.csv");
  const BetaPosterior post = model.posterior(pr.grid);
  Table summary({"x", "p_true", "mean", "mode", "lower", "upper"});
  for (Index i = 0; i < post.size(); ++i) {
    const BetaDist dist = post.at(i);
    const Interval ci = dist.credible_interval(0.95);
    summary.number(pr.grid(i, 0)).number(pr.p(i)).number(dist.mean()).number(dist.mode());
    summary.number(ci.lower).number(ci.upper).end_row();
  }
  summary.write(dir + "/fig1_posterior.csv");
  Table density({"x", "p", "density"});
  add_density_rows(density, nullptr, pr, post);
  density.write(dir + "/fig1_density.csv");
}

void write_figure2(const std::string& dir) {
  std::vector<std::string> header = {"alpha", "beta"};
  for (const std::string& name : kCriteria)
    if (name != "random") header.push_back(name);
  Table table(header);
  for (int a = 2; a <= 60; ++a)  // alpha, beta = 1, 1.5, ..., 30
    for (int b = 2; b <= 60; ++b) {
      table.number(a / 2.0).number(b / 2.0);
      for (const std::string& name : kCriteria)
        if (name != "random") table.number(parse_criterion(name)(a / 2.0, b / 2.0));
      table.end_row();
    }
  table.write(dir + "/fig2_criteria.csv");
}

}  // namespace

void SineOptions::validate() const {
  if (!(std::isfinite(c) && c > 0.0)) throw std::invalid_argument("--c must be finite and > 0");
  if (grid < 2) throw std::invalid_argument("sine: the grid needs at least 2 points");
  if (!(std::isfinite(precision) && precision > 0.0))
    throw std::invalid_argument("--precision must be finite and > 0");
  if (relearn_every < 0) throw std::invalid_argument("--relearn must be >= 0");
  if (figure_queries < 1 || figure_observations < 1)
    throw std::invalid_argument("sine: the figure sizes must be >= 1");
}

void run_sine(const ExperimentOptions& options, const SineOptions& sine) {
  options.validate();
  sine.validate();
  const int runs = options.runs > 0 ? options.runs : SineOptions::kDefaultRuns;
  const int queries = options.queries > 0 ? options.queries : SineOptions::kDefaultQueries;
  if (options.plots) plot_script("sine.py");
  const std::string& dir = options.out_dir;
  make_output_dir(dir);
  const Problem pr = make_problem(sine);
  // Fig. 5 shows the posterior after figure_queries queries, or after all of a shorter run.
  const int figure_queries = std::min(sine.figure_queries, queries);

  write_figure1(dir, pr, sine, stream_seed(options.seed, 0xF161));
  write_figure2(dir);

  Table runs_table({"criterion", "run", "queries", "sse_mean", "sse_mode", "precision"});
  Table error_table(
      {"criterion", "queries", "sse_mean", "sse_mean_sd", "sse_mode", "sse_mode_sd"});
  Table density5({"criterion", "x", "p", "density"});
  Table queries5({"criterion", "order", "x", "outcome"});
  const std::vector<int> checkpoints = {1, 5, 10, 20, 50, 100, 200, 400, 1000};
  std::vector<std::string> summary_header = {"criterion"};
  for (const int q : checkpoints)
    if (q <= queries) summary_header.push_back("sse_mean_at_" + std::to_string(q));
  for (const char* name : {"sse_mean_final", "sse_mode_final", "peak_query_fraction",
                           "peak_query_fraction_at_figure", "peak_sse_at_figure",
                           "off_peak_sse_at_figure"})
    summary_header.push_back(name);
  Table summary(summary_header);

  for (const std::string& name : kCriteria) {
    const Criterion criterion = parse_criterion(name);
    const auto start = std::chrono::steady_clock::now();
    std::vector<RunResult> results;
    for (int run = 0; run < runs; ++run) {
      const std::uint64_t run_seed = stream_seed(options.seed, 1 + static_cast<std::uint64_t>(run));
      results.push_back(run_once(pr, sine, criterion, queries, figure_queries, run_seed));
    }
    long peak = 0, peak_figure = 0;
    std::vector<double> peak_fig, off_peak_fig;
    for (int run = 0; run < runs; ++run) {
      const RunResult& r = results[static_cast<std::size_t>(run)];
      peak += r.peak_queries;
      peak_figure += r.peak_queries_figure;
      for (int q = 0; q < queries; ++q)
        runs_table.text(name).integer(run).integer(q + 1).number(r.after[q].mean)
            .number(r.after[q].mode).number(r.after[q].precision).end_row();
      peak_fig.push_back(r.after[static_cast<std::size_t>(figure_queries - 1)].peak_mean);
      off_peak_fig.push_back(r.after[static_cast<std::size_t>(figure_queries - 1)].off_peak_mean);
    }
    std::vector<double> final_mean, final_mode;
    summary.text(name);
    for (int q = 0; q < queries; ++q) {
      std::vector<double> mean, mode;
      for (const RunResult& r : results) {
        mean.push_back(r.after[static_cast<std::size_t>(q)].mean);
        mode.push_back(r.after[static_cast<std::size_t>(q)].mode);
      }
      error_table.text(name).integer(q + 1).number(mean_of(mean)).number(sd_of(mean));
      error_table.number(mean_of(mode)).number(sd_of(mode)).end_row();
      for (const int c : checkpoints)
        if (c == q + 1) summary.number(mean_of(mean));
      if (q + 1 == queries) final_mean = mean, final_mode = mode;
    }
    summary.number(mean_of(final_mean)).number(mean_of(final_mode));
    summary.number(static_cast<double>(peak) / (static_cast<double>(runs) * queries));
    summary.number(static_cast<double>(peak_figure) / (static_cast<double>(runs) * figure_queries));
    summary.number(mean_of(peak_fig)).number(mean_of(off_peak_fig)).end_row();

    const bool in_figure5 =
        std::find(kFigure5.begin(), kFigure5.end(), name) != kFigure5.end();
    if (in_figure5) {
      const RunResult& r = results.front();
      add_density_rows(density5, &name, pr, r.at_figure);
      for (int q = 0; q < figure_queries; ++q)
        queries5.text(name).integer(q + 1).number(pr.grid(r.queried[q], 0))
            .number(r.outcome[q]).end_row();
    }
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::ostringstream line;
    line.precision(3);
    line << "sine: " << name << ": " << runs << " runs of " << queries << " queries, SSE of the "
         << "mean after the last " << mean_of(final_mean) << " (" << seconds << " s)";
    report(options, line.str());
  }
  runs_table.write(dir + "/fig6_runs.csv");
  error_table.write(dir + "/fig6_error.csv");
  density5.write(dir + "/fig5_density.csv");
  queries5.write(dir + "/fig5_queries.csv");
  summary.write(dir + "/summary.csv");

  Table settings({"name", "value"});
  const auto setting = [&](const std::string& key, double value) {
    settings.text(key).number(value).end_row();
  };
  setting("runs", runs);
  setting("queries", queries);
  settings.text("seed").text(std::to_string(options.seed)).end_row();
  setting("c", sine.c);
  setting("grid", sine.grid);
  setting("precision", sine.precision);
  setting("relearn_every", sine.relearn_every);
  setting("figure_queries", figure_queries);
  setting("figure_observations", sine.figure_observations);
  setting("peak_margin", kPeakMargin);
  settings.write(dir + "/settings.csv");
  if (options.plots) {
    draw_figures("sine.py", dir);
    report(options, "sine: figures fig1.png, fig2.png, fig5.png, fig6.png in " + dir);
  }
}

}  // namespace smoothbeta::experiments
