// The light half of the command line's pools and images (cli_pool.hpp): no OpenCV here.
#include "cli_pool.hpp"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <vector>

#include "smoothbeta/beta.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/npy.hpp"

namespace smoothbeta::cli {
namespace {

constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();

}  // namespace

std::array<int, 4> parse_roi_numbers(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (std::size_t comma; (comma = text.find(',', start)) != std::string::npos; start = comma + 1)
    parts.push_back(text.substr(start, comma - start));
  parts.push_back(text.substr(start));
  if (parts.size() != 4)
    throw std::invalid_argument("--roi: '" + text +
                                "' is not x,y,w,h (four integers, e.g. 10,20,64,48)");
  const char* const names[] = {"x", "y", "w", "h"};
  std::array<int, 4> v{};
  for (int i = 0; i < 4; ++i)
    v[static_cast<std::size_t>(i)] = static_cast<int>(
        parse_integer_option(std::string("--roi ") + names[i], parts[static_cast<std::size_t>(i)],
                             i < 2 ? 0 : 1, kIntMax));
  return v;
}

void check_image_options(const ImageArgs& args) {
  parse_integer_option("--stride", args.stride, kStrideBounds);
  if (args.roi_given) parse_roi_numbers(args.roi);
  if (args.image.empty() &&
      (args.roi_given || args.stride != "1" || !args.standardize.empty() || !args.depth.empty()))
    throw std::invalid_argument("--stride, --roi, --standardize and --depth need --image");
}

std::array<int, 2> ImageGrid::pixel(Index candidate) const {
  const Index n = static_cast<Index>(rows) * cols;
  if (candidate < 0 || candidate >= n)
    throw std::invalid_argument("no candidate " + std::to_string(candidate) +
                                " in an image pool of " + std::to_string(n));
  return {roi_row + static_cast<int>(candidate / cols) * stride,
          roi_col + static_cast<int>(candidate % cols) * stride};
}

void add_image_options(CLI::App* cmd, ImageArgs& args, CLI::Option* pool) {
  CLI::Option* image =
      cmd->add_option("--image", args.image,
                      "image whose (every --stride-th) pixels are the candidates: the descriptor "
                      "bank's responses there, standardised as the model says")
          ->type_name("IMG");
  if (pool != nullptr) image->excludes(pool);
  cmd->add_option("--stride", args.stride,
                  "with --image: keep every K-th row and column" + kStrideBounds.help())
      ->capture_default_str()
      ->type_name("K");
  cmd->add_option("--roi", args.roi, "with --image: region of interest (default: the whole image)")
      ->type_name("x,y,w,h")
      ->each([&args](const std::string&) { args.roi_given = true; });
  cmd->add_option("--standardize", args.standardize,
                  "with --image: standardise the features with this scaler CSV (features "
                  "--fit-standardize writes one) instead of the model file's standardisation")
      ->type_name("SCALING.csv");
  cmd->add_option("--depth", args.depth,
                  "with --image: its depth image (single-channel float TIFF or .npy, the "
                  "image's size), for a model of height: or object: features")
      ->type_name("FILE");
}

RowMatrix read_pool_file(const std::string& path, const SmoothedBeta& model,
                         const std::string& model_path, CsvTable& table) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".npy") {
    table = read_csv(path);
    return model_queries(table, model, model_path);
  }
  const NpyArray array = read_npy(path);
  if (array.shape.size() != 2)
    throw FileError(path, "a pool .npy is 2-D (candidates x features), this one has " +
                              std::to_string(array.shape.size()) + " dimensions");
  if (array.shape[1] != static_cast<std::size_t>(model.dims()))
    throw FileError(path, "has " + std::to_string(array.shape[1]) + " columns, but the model " +
                              model_path + " has " + count_of(model.dims(), "feature") + " (" +
                              join(model.feature_names()) + ", in this order)");
  RowMatrix values = Eigen::Map<const RowMatrix>(array.values.data(),
                                                 static_cast<Index>(array.shape[0]), model.dims());
  if (!values.allFinite()) throw FileError(path, "holds values that are not finite");
  table = CsvTable{};
  table.path = path;
  return values;
}

const std::vector<std::string> kPosteriorColumns{"alpha", "beta", "mean", "variance", "lower", "upper"};

// n x 6: alpha, beta, mean, variance and the equal-tailed interval at `level`, per query.
// `where(i)` names query i in the message if its posterior is absurd (counts near the largest
// double, where no quantile can be computed).
// The quantiles dominate (a 640 x 480 map needs 600,000 of them): rows in parallel, each
// computed alone, so the result does not depend on the threads; the first failing row (in
// row order) is reported after the loop, as exceptions must not leave an OpenMP region.
RowMatrix posterior_table(const BetaPosterior& posterior, double level,
                          const std::function<void(Index, const std::string&)>& where) {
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

}  // namespace smoothbeta::cli
