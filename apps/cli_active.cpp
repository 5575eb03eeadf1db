// smoothbeta score and smoothbeta select: the active-learning criteria over a pool of
// candidate points (acquisition.hpp) and the choice of the next trials (active.hpp, Eq. 11).
// One file for both: they read the same inputs the same way.
#include <iostream>
#include <optional>
#include <stdexcept>

#include "cli_common.hpp"
#include "cli_heavy.hpp"
#include "cli_pool.hpp"
#include "smoothbeta/active.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/model_file.hpp"

namespace smoothbeta::cli {
namespace {

constexpr const char* kPoolFooter =
    "The pool is a file (--pool) or an image (--image). A CSV pool has a header row and holds "
    "(at least) the model's feature columns, found by name in any order, as the query file of "
    "predict (other columns are ignored); an .npy pool is 2-D, candidates x the model's "
    "features in its order. With --image, every --stride-th pixel of the image (or of --roi) "
    "is a candidate, described by the descriptor bank (only the filters of the model's active "
    "features run), standardised with the model file's statistics (or --standardize's), and "
    "pool row i is grid pixel (i / W', i % W'). Criteria: random, mean, entropy, variance, ei "
    "(mean x variance, Eq. 12), ei-extreme (|mean - 0.5| x variance, Eq. 13), thompson (a "
    "seeded draw from each point's Beta), ucb or ucb:<level> (the level quantile, 0.95 by "
    "default).";

void add_pool_options(CLI::App* cmd, std::string& model, std::string& pool, ImageArgs& image,
                      std::string& criterion, std::string& seed) {
  cmd->add_option("--model", model, "model file written by fit")->required()->type_name("SBM");
  CLI::Option* file = cmd->add_option("--pool", pool, "pool of candidate points, CSV or .npy")
                          ->type_name("FILE");
  add_image_options(cmd, image, file);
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
  CsvTable table;  // of a CSV pool (for messages naming its lines)
  RowMatrix pool;
  Criterion criterion;
  std::uint64_t seed;
  std::optional<ImageGrid> grid;  // of an image pool
  std::string source;             // the pool file or the image

  // Where pool row i came from, for messages.
  std::string where(Index i) const {
    if (grid) {
      const std::array<int, 2> p = grid->pixel(i);
      return "pixel (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ")";
    }
    return "row " + std::to_string(i);
  }
};

PoolInputs read_pool_inputs(const std::string& model_path, const std::string& pool_path,
                            const ImageArgs& image, const std::string& criterion,
                            const std::string& seed) {
  // Options first, files after: a typo in an option is reported before any file is read.
  if (pool_path.empty() == image.image.empty())
    throw std::invalid_argument("give either --pool or --image");
  check_image_options(image);
  Criterion parsed = parse_named_option("--criterion", criterion, parse_criterion);
  const std::uint64_t seed_value = parse_unsigned_option("--seed", seed);
  ModelMetadata metadata;
  SmoothedBeta model = load_beta_model(model_path, &metadata);
  PoolInputs in{std::move(model), {}, {}, std::move(parsed), seed_value, std::nullopt,
                pool_path.empty() ? image.image : pool_path};
  if (!pool_path.empty()) {
    in.pool = read_pool_file(pool_path, in.model, model_path, in.table);
  } else {
    ImageRows rows = image_pool_rows(image, in.model, metadata);
    in.grid = rows.grid;
    in.pool = std::move(rows.pool);
  }
  if (in.pool.rows() == 0) throw FileError(in.source, "the pool has no rows");
  return in;
}

// A criterion fails only at absurd posteriors (Beta parameters near the largest double, where a
// quantile cannot be computed): name the pool row (and its file line) or pixel.
[[noreturn]] void report_score_failure(const PoolInputs& in, const PoolCache& cache,
                                       const std::exception& error) {
  for (Index i = 0; i < cache.size(); ++i) {
    try {
      in.criterion(cache.alpha()(i), cache.beta()(i), in.seed, static_cast<std::uint64_t>(i));
    } catch (const std::exception& e) {
      const std::string what = "criterion " + in.criterion.name() + " at the posterior Beta(" +
                               format_number(cache.alpha()(i)) + ", " +
                               format_number(cache.beta()(i)) + ") of this point: " + e.what();
      if (!in.table.row_lines.empty())
        throw FileError(in.source, what, in.table.row_lines[static_cast<std::size_t>(i)]);
      throw FileError(in.source, in.where(i) + ": " + what);
    }
  }
  throw FileError(in.source, error.what());
}

// Pixel columns (row, col) of the chosen pool rows, for an image pool.
void add_pixels(const PoolInputs& in, const std::vector<Index>& rows, RowMatrix& out,
                Index first) {
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const std::array<int, 2> p = in.grid->pixel(rows[k]);
    out(static_cast<Index>(k), first) = p[0];
    out(static_cast<Index>(k), first + 1) = p[1];
  }
}

}  // namespace

CLI::App* add_score_command(CLI::App& app, ScoreArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "score", "Posterior and active-learning criterion at every point of a pool");
  cmd->footer(std::string(kPoolFooter) +
              " Each output row is the posterior Beta(alpha, beta) at one pool row and the "
              "criterion's value there.");
  add_pool_options(cmd, args.model, args.pool, args.image, args.criterion, args.seed);
  cmd->add_option("--out", args.out,
                  "CSV file to write, columns alpha,beta,score (row,col,alpha,beta,score for an "
                  "image: the full-resolution pixel of each pool row)")
      ->required()
      ->type_name("CSV");
  return cmd;
}

void run_score(const ScoreArgs& args) {
  check_output_path("--out", args.out,
                    {{"--model", args.model},
                     {"--pool", args.pool},
                     {"--image", args.image.image},
                     {"--standardize", args.image.standardize}});
  const PoolInputs in =
      read_pool_inputs(args.model, args.pool, args.image, args.criterion, args.seed);
  const PoolCache cache(in.model, in.pool);
  VectorXd scores;
  try {
    scores = in.criterion.score(cache.alpha(), cache.beta(), in.seed);
  } catch (const std::exception& e) {
    report_score_failure(in, cache, e);
  }
  const Index first = in.grid ? 2 : 0;
  RowMatrix out(cache.size(), first + 3);
  if (in.grid) {
    std::vector<Index> all(static_cast<std::size_t>(cache.size()));
    for (Index i = 0; i < cache.size(); ++i) all[static_cast<std::size_t>(i)] = i;
    add_pixels(in, all, out, 0);
  }
  out.col(first) = cache.alpha();
  out.col(first + 1) = cache.beta();
  out.col(first + 2) = scores;
  std::vector<std::string> header{"alpha", "beta", "score"};
  if (in.grid) header.insert(header.begin(), {"row", "col"});
  write_csv(args.out, header, out);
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
              "next choice; --batch top takes the --count best of one scoring. For an image, the "
              "chosen pixels are also printed, one line each.");
  add_pool_options(cmd, args.model, args.pool, args.image, args.criterion, args.seed);
  cmd->add_option("--count", args.count,
                  "number of points to choose (never one twice)" + kCountBounds.help())
      ->capture_default_str()
      ->type_name("K");
  cmd->add_option("--batch", args.batch, "how a batch is chosen: greedy or top")
      ->capture_default_str()
      ->type_name("MODE");
  cmd->add_option("--out", args.out,
                  "CSV file to write, columns index,score (index,row,col,score for an image: "
                  "the full-resolution pixel of each chosen pool row)")
      ->required()
      ->type_name("CSV");
  return cmd;
}

void run_select(const SelectArgs& args) {
  check_output_path("--out", args.out,
                    {{"--model", args.model},
                     {"--pool", args.pool},
                     {"--image", args.image.image},
                     {"--standardize", args.image.standardize}});
  SelectOptions options;
  options.count = parse_integer_option("--count", args.count, kCountBounds);
  if (args.batch == "greedy") {
    options.batch = BatchMode::kGreedy;
  } else if (args.batch == "top") {
    options.batch = BatchMode::kTop;
  } else {
    throw std::invalid_argument("--batch: '" + args.batch + "' is not greedy or top");
  }
  const PoolInputs in =
      read_pool_inputs(args.model, args.pool, args.image, args.criterion, args.seed);
  options.seed = in.seed;
  if (options.count > in.pool.rows())
    throw std::invalid_argument("--count " + args.count + " is more than the " +
                                count_of(in.pool.rows(), "point") + " of the pool " + in.source);
  const PoolCache cache(in.model, in.pool);
  Selection selection;
  try {
    selection = select(cache, in.criterion, options);
  } catch (const std::exception& e) {
    report_score_failure(in, cache, e);
  }
  const Index extra = in.grid ? 2 : 0;
  RowMatrix out(options.count, 2 + extra);
  std::vector<Index> chosen(selection.indices.begin(),
                            selection.indices.begin() + static_cast<std::ptrdiff_t>(options.count));
  for (Index k = 0; k < options.count; ++k) {
    out(k, 0) = static_cast<double>(chosen[static_cast<std::size_t>(k)]);
    out(k, 1 + extra) = selection.scores[static_cast<std::size_t>(k)];
  }
  std::vector<std::string> header{"index", "score"};
  if (in.grid) {
    add_pixels(in, chosen, out, 1);
    header = {"index", "row", "col", "score"};
  }
  write_csv(args.out, header, out);
  std::cout << "chose " << count_of(options.count, "point") << " of " << in.pool.rows() << " ("
            << in.criterion.name() << ") into " << args.out << "\n";
  if (in.grid)
    for (Index k = 0; k < options.count; ++k)
      std::cout << "pool row " << format_number(out(k, 0)) << ": pixel row "
                << format_number(out(k, 1)) << ", col " << format_number(out(k, 2))
                << ", score " << format_number(out(k, 3)) << "\n";
}

}  // namespace smoothbeta::cli
