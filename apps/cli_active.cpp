// smoothbeta score and smoothbeta select: the active-learning criteria over a pool of
// candidate points (acquisition.hpp) and the choice of the next trials (active.hpp, Eq. 11).
// One file for both: they read the same inputs the same way.
#include <iostream>
#include <stdexcept>

#include "cli_common.hpp"
#include "smoothbeta/active.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/model_file.hpp"

namespace smoothbeta::cli {
namespace {

constexpr const char* kPoolFooter =
    "The pool CSV has a header row and holds (at least) the model's feature columns, found by "
    "name in any order, as the query file of predict; other columns are ignored. Criteria: "
    "random, mean, entropy, variance, ei (mean x variance, Eq. 12), ei-extreme (|mean - 0.5| x "
    "variance, Eq. 13), thompson (a seeded draw from each point's Beta), ucb or ucb:<level> "
    "(the level quantile, 0.95 by default).";

void add_pool_options(CLI::App* cmd, std::string& model, std::string& pool,
                      std::string& criterion, std::string& seed) {
  cmd->add_option("--model", model, "model file written by fit")->required()->type_name("SBM");
  cmd->add_option("--pool", pool, "CSV file of candidate points")->required()->type_name("CSV");
  cmd->add_option("--criterion", criterion, "active-learning criterion (see below)")
      ->required()
      ->type_name("NAME");
  cmd->add_option("--seed", seed,
                  "seed of the tie-breaking draws and of random criteria (thompson)")
      ->capture_default_str()
      ->type_name("S");
}

struct PoolInputs {
  SmoothedBeta model;
  CsvTable table;
  RowMatrix pool;
  Criterion criterion;
  std::uint64_t seed;
};

PoolInputs read_pool_inputs(const std::string& model_path, const std::string& pool_path,
                            const std::string& criterion, const std::string& seed) {
  // Options first, files after: a typo in an option is reported before any file is read.
  Criterion parsed = Criterion::random();
  try {
    parsed = parse_criterion(criterion);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--criterion: ") + e.what());
  }
  const std::uint64_t seed_value = parse_unsigned_option("--seed", seed);
  SmoothedBeta model = load_beta_model(model_path);
  CsvTable table = read_csv(pool_path);
  if (table.values.rows() == 0) throw FileError(pool_path, "the pool has no rows");
  RowMatrix pool = model_queries(table, model, model_path);
  return {std::move(model), std::move(table), std::move(pool), std::move(parsed), seed_value};
}

// A criterion fails only at absurd posteriors (Beta parameters near the largest double, where a
// quantile cannot be computed): name the pool row and its file line.
[[noreturn]] void report_score_failure(const PoolInputs& in, const PoolCache& cache,
                                       const std::exception& error) {
  for (Index i = 0; i < cache.size(); ++i) {
    try {
      in.criterion(cache.alpha()(i), cache.beta()(i), in.seed, static_cast<std::uint64_t>(i));
    } catch (const std::exception& e) {
      throw FileError(in.table.path,
                      "criterion " + in.criterion.name() + " at the posterior Beta(" +
                          format_number(cache.alpha()(i)) + ", " + format_number(cache.beta()(i)) +
                          ") of this row: " + e.what(),
                      in.table.row_lines[static_cast<std::size_t>(i)]);
    }
  }
  throw FileError(in.table.path, error.what());
}

}  // namespace

CLI::App* add_score_command(CLI::App& app, ScoreArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "score", "Posterior and active-learning criterion at every point of a pool");
  cmd->footer(std::string(kPoolFooter) +
              " Each output row is the posterior Beta(alpha, beta) at one pool row and the "
              "criterion's value there.");
  add_pool_options(cmd, args.model, args.pool, args.criterion, args.seed);
  cmd->add_option("--out", args.out, "CSV file to write, columns alpha,beta,score")
      ->required()
      ->type_name("CSV");
  return cmd;
}

void run_score(const ScoreArgs& args) {
  check_output_path("--out", args.out);
  const PoolInputs in = read_pool_inputs(args.model, args.pool, args.criterion, args.seed);
  const PoolCache cache(in.model, in.pool);
  VectorXd scores;
  try {
    scores = in.criterion.score(cache.alpha(), cache.beta(), in.seed);
  } catch (const std::exception& e) {
    report_score_failure(in, cache, e);
  }
  RowMatrix out(cache.size(), 3);
  out.col(0) = cache.alpha();
  out.col(1) = cache.beta();
  out.col(2) = scores;
  write_csv(args.out, {"alpha", "beta", "score"}, out);
  std::cout << "wrote " << count_of(out.rows(), "score") << " (" << in.criterion.name()
            << ") to " << args.out << "\n";
}

CLI::App* add_select_command(CLI::App& app, SelectArgs& args) {
  CLI::App* cmd =
      app.add_subcommand("select", "Choose the next trials from a pool of candidates (Eq. 11)");
  cmd->footer(std::string(kPoolFooter) +
              " Output rows are the chosen points in the order chosen: the 0-based row index "
              "in the pool file (header not counted) and the criterion's value when chosen. "
              "--batch greedy adds each choice's expected outcome as a fantasy trial before the "
              "next choice; --batch top takes the --count best of one scoring.");
  add_pool_options(cmd, args.model, args.pool, args.criterion, args.seed);
  cmd->add_option("--count", args.count, "number of points to choose (never one twice)")
      ->capture_default_str()
      ->type_name("K");
  cmd->add_option("--batch", args.batch, "how a batch is chosen: greedy or top")
      ->capture_default_str()
      ->type_name("MODE");
  cmd->add_option("--out", args.out, "CSV file to write, columns index,score")
      ->required()
      ->type_name("CSV");
  return cmd;
}

void run_select(const SelectArgs& args) {
  check_output_path("--out", args.out);
  SelectOptions options;
  options.count = parse_integer_option("--count", args.count, 1, 1'000'000'000);
  if (args.batch == "greedy") {
    options.batch = BatchMode::kGreedy;
  } else if (args.batch == "top") {
    options.batch = BatchMode::kTop;
  } else {
    throw std::invalid_argument("--batch: '" + args.batch + "' is not greedy or top");
  }
  const PoolInputs in = read_pool_inputs(args.model, args.pool, args.criterion, args.seed);
  options.seed = in.seed;
  if (options.count > in.pool.rows())
    throw std::invalid_argument("--count " + args.count + " is more than the " +
                                count_of(in.pool.rows(), "point") + " of the pool " + args.pool);
  const PoolCache cache(in.model, in.pool);
  Selection selection;
  try {
    selection = select(cache, in.criterion, options);
  } catch (const std::exception& e) {
    report_score_failure(in, cache, e);
  }
  RowMatrix out(options.count, 2);
  for (Index k = 0; k < options.count; ++k) {
    out(k, 0) = static_cast<double>(selection.indices[static_cast<std::size_t>(k)]);
    out(k, 1) = selection.scores[static_cast<std::size_t>(k)];
  }
  write_csv(args.out, {"index", "score"}, out);
  std::cout << "chose " << count_of(options.count, "point") << " of " << in.pool.rows() << " ("
            << in.criterion.name() << ") into " << args.out << "\n";
}

}  // namespace smoothbeta::cli
