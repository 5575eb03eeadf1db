// smoothbeta predict: a model file and query points -> the Beta posterior at each point; or a
// model and an image -> posterior maps, a picture of them and the best pixel (a grasp map).
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "cli_common.hpp"
#include "cli_image.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/beta.hpp"
#include "smoothbeta/control.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/model_file.hpp"
#include "smoothbeta/npy.hpp"

namespace smoothbeta::cli {
namespace {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

const std::vector<std::string> kColumns{"alpha", "beta", "mean", "variance", "lower", "upper"};

// n x 6: alpha, beta, mean, variance and the equal-tailed interval at `level`, per query.
// `where(i)` names query i in the message if its posterior is absurd (counts near the largest
// double, where no quantile can be computed).
// The quantiles dominate (a 640 x 480 map needs 600,000 of them): rows in parallel, each
// computed alone, so the result does not depend on the threads; the first failing row (in
// row order) is reported after the loop, as exceptions must not leave an OpenMP region.
template <class Where>
RowMatrix posterior_table(const BetaPosterior& posterior, double level, Where where) {
  const Index n = posterior.size();
  RowMatrix out(n, 6);
  Index failed = n;
#pragma omp parallel for schedule(dynamic, 1024) reduction(min : failed)
  for (Index i = 0; i < n; ++i) {
    try {
      const BetaDist dist = posterior.at(i);
      const Interval interval = dist.credible_interval(level);
      out.row(i) << dist.alpha(), dist.beta(), dist.mean(), dist.variance(), interval.lower,
          interval.upper;
    } catch (const std::exception&) {
      failed = std::min(failed, i);
    }
  }
  if (failed < n) {
    try {
      posterior.at(failed).credible_interval(level);
    } catch (const std::exception& e) {
      where(failed, "the posterior Beta(" + format_number(posterior.alpha(failed)) + ", " +
                        format_number(posterior.beta(failed)) + ") of this point: " + e.what());
    }
  }
  return out;
}

// The folder of --out for an image: an existing folder, or one to make in an existing folder.
void check_output_folder(const std::string& path) {
  if (path.empty()) throw std::invalid_argument("--out: empty folder name");
  std::error_code ec;
  if (fs::exists(path, ec) && !fs::is_directory(path, ec))
    throw std::invalid_argument("--out: '" + path + "' exists and is not a folder");
  const fs::path parent = fs::path(path).lexically_normal().parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec))
    throw std::invalid_argument("--out: folder '" + parent.string() + "' of '" + path +
                                "' does not exist");
}

// The image region with the mean map beside it, both marked: points above 0.5 (green dots),
// the best point (red triangle) and, with a positioning error, the control-error-aware point
// (magenta star), as in Fig. 12.
cv::Mat grasp_picture(const cv::Mat& image, const vision::PixelPool& pool, const VectorXd& mean,
                      const Pixel& best, const Pixel* robust) {
  const cv::Rect roi = pool.roi;
  cv::Mat left = image(roi).clone();
  cv::Mat map8(pool.grid_rows, pool.grid_cols, CV_8U);
  for (Index i = 0; i < pool.size(); ++i)
    map8.at<unsigned char>(static_cast<int>(i / pool.grid_cols),
                           static_cast<int>(i % pool.grid_cols)) =
        cv::saturate_cast<unsigned char>(255.0 * mean(i));
  cv::Mat big, right;
  cv::resize(map8, big, roi.size(), 0, 0, cv::INTER_NEAREST);
  cv::applyColorMap(big, right, cv::COLORMAP_JET);
  const int mark = std::max(6, std::min(roi.width, roi.height) / 20);
  for (cv::Mat* panel : {&left, &right}) {
    for (Index i = 0; i < pool.size(); ++i) {
      if (!(mean(i) > 0.5)) continue;
      const Pixel p = pool.pixel(i);
      cv::circle(*panel, {p.col - roi.x, p.row - roi.y}, 0, cv::Scalar(0, 255, 0), -1);
    }
    cv::drawMarker(*panel, {best.col - roi.x, best.row - roi.y}, cv::Scalar(0, 0, 255),
                   cv::MARKER_TRIANGLE_UP, mark, 2);
    if (robust != nullptr)
      cv::drawMarker(*panel, {robust->col - roi.x, robust->row - roi.y}, cv::Scalar(255, 0, 255),
                     cv::MARKER_STAR, mark, 2);
  }
  cv::Mat both;
  cv::hconcat(left, right, both);
  return both;
}

Json point_json(const Pixel& p, Index candidate, const RowMatrix& maps) {
  Json out;
  out["row"] = p.row;
  out["col"] = p.col;
  out["mean"] = maps(candidate, 2);
  out["lower"] = maps(candidate, 4);
  out["upper"] = maps(candidate, 5);
  out["alpha"] = maps(candidate, 0);
  out["beta"] = maps(candidate, 1);
  out["variance"] = maps(candidate, 3);
  out["candidate"] = candidate;
  return out;
}

void predict_image(const PredictArgs& args, double level) {
  const vision::ImagePoolOptions options = image_pool_options(args.image);
  ControlErrorOptions control;
  const bool robust = !args.control_sigma.empty();
  if (robust) {
    const double sigma = parse_double_option("--control-sigma", args.control_sigma);
    if (!(sigma >= 0.0))
      throw std::invalid_argument("--control-sigma must be >= 0, got " + args.control_sigma);
    control.sigma = sigma / options.bank.stride;  // the map's pixels are stride image pixels
  }
  control.validate();
  check_output_folder(args.out);

  ModelMetadata metadata;
  const SmoothedBeta model = load_beta_model(args.model, &metadata);
  cv::Mat image;
  const vision::PixelPool pool = image_pool(args.image, options, model, metadata, &image);
  const BetaPosterior posterior = model.posterior(pool.features);
  const RowMatrix maps = posterior_table(posterior, level, [&](Index i, const std::string& what) {
    const Pixel p = pool.pixel(i);
    throw std::runtime_error(args.image.image + ": pixel (" + std::to_string(p.row) + ", " +
                             std::to_string(p.col) + "): " + what);
  });
  const VectorXd mean = maps.col(2);
  const ControlErrorPoint point = control_error_aware_point(
      Eigen::Map<const RowMatrix>(mean.data(), pool.grid_rows, pool.grid_cols), control);
  const Index best = point.plain.row * pool.grid_cols + point.plain.col;
  const Index safe = point.robust.row * pool.grid_cols + point.robust.col;
  const Pixel best_pixel = pool.pixel(best), safe_pixel = pool.pixel(safe);

  std::vector<unsigned char> png;
  const cv::Mat picture = grasp_picture(image, pool, mean, best_pixel,
                                        robust ? &safe_pixel : nullptr);
  if (!cv::imencode(".png", picture, png)) throw std::runtime_error("cannot encode the PNG");

  // Everything is computed; now the files, removed again if any write fails.
  const fs::path folder(args.out);
  std::error_code ec;
  const bool made = !fs::exists(folder, ec);
  if (made && !fs::create_directory(folder, ec))
    throw FileError(args.out, "cannot create the folder: " + ec.message());
  const std::string npy = (folder / "posterior.npy").string();
  const std::string picture_path = (folder / "grasp_map.png").string();
  try {
    write_npy(npy, maps.data(),
              {static_cast<std::size_t>(pool.grid_rows), static_cast<std::size_t>(pool.grid_cols),
               std::size_t{6}});
    write_file_atomic(picture_path,
                      std::string_view(reinterpret_cast<const char*>(png.data()), png.size()));
  } catch (...) {
    fs::remove(npy, ec);
    fs::remove(picture_path, ec);
    if (made) fs::remove(folder, ec);
    throw;
  }
  Json out = point_json(best_pixel, best, maps);
  if (robust) {
    Json r = point_json(safe_pixel, safe, maps);
    r["expected"] = point.robust.expected;
    r["sigma"] = control.sigma * options.bank.stride;
    out["control_error_aware"] = std::move(r);
  }
  out["grid"] = {pool.grid_rows, pool.grid_cols};
  out["maps"] = npy;
  out["picture"] = picture_path;
  std::cout << out.dump() << "\n";
}

void predict_data(const PredictArgs& args, double level) {
  if (!args.control_sigma.empty()) throw std::invalid_argument("--control-sigma needs --image");
  image_pool_options(args.image);  // --stride, --roi and --standardize need --image
  check_output_path("--out", args.out);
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
  write_csv(args.out, kColumns, out);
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
      "pixel is printed as one JSON object: row and col (full-resolution pixel), mean, lower, "
      "upper, alpha, beta, variance, candidate (its index on the grid), and with "
      "--control-sigma the same under control_error_aware (with expected, the blurred mean).");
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
  return cmd;
}

void run_predict(const PredictArgs& args) {
  const double level = parse_double_option("--level", args.level);
  if (!(level > 0.0 && level < 1.0))
    throw std::invalid_argument("--level must be in (0, 1), got " + args.level);
  if (args.data.empty() == args.image.image.empty())
    throw std::invalid_argument("give either --data or --image");
  if (args.image.image.empty())
    predict_data(args, level);
  else
    predict_image(args, level);
}

}  // namespace smoothbeta::cli
