// smoothbeta predict: a model file and query points -> the Beta posterior at each point.
#include <cmath>
#include <iostream>
#include <stdexcept>

#include "cli_common.hpp"
#include "smoothbeta/beta.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/model_file.hpp"

namespace smoothbeta::cli {

CLI::App* add_predict_command(CLI::App& app, PredictArgs& args) {
  CLI::App* cmd =
      app.add_subcommand("predict", "Posterior of the success probability at query points");
  cmd->footer(
      "The query CSV has a header row and holds (at least) the model's feature columns, found "
      "by name in any order; other columns are ignored. Each output row is the posterior "
      "Beta(alpha, beta) at one query row, its mean and variance, and the equal-tailed "
      "credible interval [lower, upper] holding --level of its mass.");
  cmd->add_option("--model", args.model, "model file written by fit")->required()->type_name("SBM");
  cmd->add_option("--data", args.data, "query CSV file")->required()->type_name("CSV");
  cmd->add_option("--out", args.out,
                  "CSV file to write, columns alpha,beta,mean,variance,lower,upper")
      ->required()
      ->type_name("CSV");
  cmd->add_option("--level", args.level,
                  "probability mass of the equal-tailed credible interval [lower, upper], "
                  "in (0, 1)")
      ->capture_default_str()
      ->type_name("P");
  return cmd;
}

void run_predict(const PredictArgs& args) {
  const double level = parse_double_option("--level", args.level);
  if (!(level > 0.0 && level < 1.0))
    throw std::invalid_argument("--level must be in (0, 1), got " + args.level);
  check_output_path("--out", args.out);

  const SmoothedBeta model = load_beta_model(args.model);
  const CsvTable table = read_csv(args.data);
  const RowMatrix queries = model_queries(table, model, args.model);

  // Everything is computed before the one write at the end, so a failure leaves no file.
  const BetaPosterior posterior = model.posterior(queries);
  RowMatrix out(queries.rows(), 6);
  for (Index i = 0; i < queries.rows(); ++i) {
    // Only absurd inputs (counts near the largest double) can fail here; say where.
    try {
      const BetaDist dist = posterior.at(i);
      const Interval interval = dist.credible_interval(level);
      out.row(i) << dist.alpha(), dist.beta(), dist.mean(), dist.variance(), interval.lower,
          interval.upper;
    } catch (const std::exception& e) {
      throw FileError(table.path,
                      "the posterior Beta(" + format_number(posterior.alpha(i)) + ", " +
                          format_number(posterior.beta(i)) + ") of this row: " + e.what(),
                      table.row_lines[static_cast<std::size_t>(i)]);
    }
  }
  write_csv(args.out, {"alpha", "beta", "mean", "variance", "lower", "upper"}, out);
  std::cout << "wrote " << out.rows() << " predictions to " << args.out << "\n";
}

}  // namespace smoothbeta::cli
