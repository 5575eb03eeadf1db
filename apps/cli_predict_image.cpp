// smoothbeta predict --image (cli_heavy.hpp): a model and an image -> posterior maps, a picture
// of them and the best pixel (a grasp map). Only smoothbeta-full links this.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "cli_heavy.hpp"
#include "cli_image.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/control.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/model_file.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/vision/depth.hpp"

namespace smoothbeta::cli {
namespace {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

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

}  // namespace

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
  BestPointOptions rule = args.best.empty() ? BestPointOptions{} : parse_best_rule(args.best);
  rule.level = level;
  rule.control = control;
  if ((rule.score == BestScore::kRobust || rule.score == BestScore::kRobustLower) && !robust)
    throw std::invalid_argument("--best " + best_rule_name(rule) +
                                " averages over the positioning error: give --control-sigma");
  check_output_folder(args.out);

  ModelMetadata metadata;
  const SmoothedBeta model = load_beta_model(args.model, &metadata);
  cv::Mat image;
  cv::Mat depth;  // empty without --depth
  const vision::PixelPool pool = image_pool(args.image, options, model, metadata, &image, &depth);
  const BetaPosterior posterior = model.posterior(pool.features);
  const RowMatrix maps = posterior_table(posterior, level, [&](Index i, const std::string& what) {
    const Pixel p = pool.pixel(i);
    throw std::runtime_error(args.image.image + ": pixel (" + std::to_string(p.row) + ", " +
                             std::to_string(p.col) + "): " + what);
  });
  const VectorXd mean = maps.col(2);
  const ControlErrorPoint point = control_error_aware_point(
      Eigen::Map<const RowMatrix>(mean.data(), pool.grid_rows, pool.grid_cols), control);
  std::vector<unsigned char> on_object;
  if (rule.object_only) {
    const cv::Mat mask = vision::segment_object(image, depth);
    on_object.resize(static_cast<std::size_t>(pool.size()));
    for (Index i = 0; i < pool.size(); ++i) {
      const Pixel p = pool.pixel(i);
      on_object[static_cast<std::size_t>(i)] = mask.at<unsigned char>(p.row, p.col);
    }
  }
  const BestPoint chosen = best_point(posterior, pool.grid_rows, pool.grid_cols, on_object, rule);
  const Index best = chosen.candidate;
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
  out["rule"] = best_rule_name(rule);
  out["score"] = chosen.score;
  out["on_object"] = chosen.on_object;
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

}  // namespace smoothbeta::cli
