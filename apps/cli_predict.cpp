// smoothbeta predict: a model file and query points -> the Beta posterior at each point; or a
// model and an image -> posterior maps, a picture of them and the best pixel (a grasp map).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <vector>

#include "cli_common.hpp"
#include "cli_heavy.hpp"
#include "cli_pool.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/beta.hpp"
#include "smoothbeta/control.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/model_file.hpp"
#include "smoothbeta/npy.hpp"

namespace smoothbeta::cli {
namespace {

void predict_data(const PredictArgs& args, double level) {
  if (!args.control_sigma.empty()) throw std::invalid_argument("--control-sigma needs --image");
  check_image_options(args.image);  // --stride, --roi and --standardize need --image
  check_output_path("--out", args.out, {{"--model", args.model}, {"--data", args.data}});
  const SmoothedBeta model = load_beta_model(args.model);
  CsvTable table;
  const RowMatrix queries = read_pool_file(args.data, model, args.model, table);
  // Everything is computed before the one write at the end, so a failure leaves no file.
  const RowMatrix out = posterior_table(model.posterior(queries), level,
                                        [&](Index i, const std::string& what) {
                                          if (table.row_lines.empty())
                                            throw FileError(table.path, "row " + std::to_string(i) +
                                                                            ": " + what);
                                          throw FileError(
                                              table.path, what,
                                              table.row_lines[static_cast<std::size_t>(i)]);
                                        });
  write_csv(args.out, kPosteriorColumns, out);
  std::cout << "wrote " << out.rows() << " predictions to " << args.out << "\n";
}

}  // namespace

CLI::App* add_predict_command(CLI::App& app, PredictArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "predict", "Posterior of the success probability at query points or at the pixels of an image");
  cmd->footer(
      "With --data: the query file is a CSV with a header row that holds (at least) the model's "
      "feature columns, found by name in any order (other columns are ignored), or an .npy "
      "array (queries x features, the model's features in its order). --out is a CSV file, one "
      "row per query: the posterior Beta(alpha, beta), its mean and variance, and the "
      "equal-tailed credible interval [lower, upper] holding --level of its mass.\n"
      "With --image: every --stride-th pixel of the image (or of --roi) is a query, described by "
      "the descriptor bank's responses (only the filters of the model's active features run) "
      "and standardised with the model file's statistics (or --standardize's). --out is a "
      "folder (made if missing) that receives posterior.npy, float64 of shape (H', W', 6) with "
      "the six columns above per pixel of the grid, and grasp_map.png, the region beside its "
      "mean map, the points with mean > 0.5 in green, the best point as a red triangle and, "
      "with --control-sigma, the control-error-aware point (Fig. 12) as a magenta star. The best "
      "pixel, chosen by --best, is printed as one JSON object: row and col (full-resolution "
      "pixel), mean, lower, upper, alpha, beta, variance, candidate (its index on the grid), "
      "rule, score (the rule's), on_object (whether the segmentation marks it as the object), "
      "and with --control-sigma the argmax of the mean blurred by that error under "
      "control_error_aware (with expected, the blurred mean).");
  cmd->add_option("--model", args.model, "model file written by fit")->required()->type_name("SBM");
  CLI::Option* data =
      cmd->add_option("--data", args.data, "query file, CSV or .npy")->type_name("FILE");
  add_image_options(cmd, args.image, data);
  cmd->add_option("--out", args.out,
                  "CSV file to write (with --data), or folder of the maps (with --image)")
      ->required()
      ->type_name("PATH");
  cmd->add_option("--level", args.level,
                  "probability mass of the equal-tailed credible interval [lower, upper], "
                  "in (0, 1)")
      ->capture_default_str()
      ->type_name("P");
  cmd->add_option("--control-sigma", args.control_sigma,
                  "with --image: standard deviation of the hand's positioning error, in image "
                  "pixels; also reports the pixel that maximises the expected success under it")
      ->type_name("PX");
  cmd->add_option("--best", args.best,
                  "with --image: the rule of the best point: mean (the paper's argmax of the "
                  "mean), lower (of the credible interval's lower end), robust or robust-lower "
                  "(those blurred by --control-sigma), each optionally +object: only where "
                  "the segmentation of the image (with --depth: of depth and colour) finds the "
                  "object (default " +
                      best_rule_name(BestPointOptions{}) + ")")
      ->type_name("RULE");
  return cmd;
}

void run_predict(const PredictArgs& args) {
  const double level = parse_double_option("--level", args.level);
  if (!(level > 0.0 && level < 1.0))
    throw std::invalid_argument("--level must be in (0, 1), got " + args.level);
  if (args.data.empty() == args.image.image.empty())
    throw std::invalid_argument("give either --data or --image");
  if (!args.best.empty()) {
    if (args.image.image.empty()) throw std::invalid_argument("--best needs --image");
    parse_named_option("--best", args.best,
                       [](const std::string& name) { return parse_best_rule(name); });
  }
  if (args.image.image.empty())
    predict_data(args, level);
  else
    predict_image(args, level);
}

}  // namespace smoothbeta::cli
