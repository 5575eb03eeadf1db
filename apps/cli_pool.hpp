// What the light subcommands (cli_heavy.hpp) know of pools and images without OpenCV: the
// image options and their syntax, pool files (CSV or .npy), the candidate grid of an image
// pool, and the posterior table that predict writes.
#pragma once

#include <CLI/CLI.hpp>
#include <array>
#include <functional>
#include <string>

#include "cli_common.hpp"
#include "smoothbeta/model.hpp"

namespace smoothbeta::cli {

// Adds --image, --stride, --roi and --standardize; --image is excluded by `pool` when one is
// given (the other source of candidates).
void add_image_options(CLI::App* cmd, ImageArgs& args, CLI::Option* pool = nullptr);

// "x,y,w,h": exactly four integers, the corner non-negative and the size positive
// (std::invalid_argument naming --roi). Whether it fits in the image is checked once the image
// is read.
std::array<int, 4> parse_roi_numbers(const std::string& text);
// The syntax of --stride and --roi, and that they (and --standardize) come with --image.
void check_image_options(const ImageArgs& args);

// A pool or query file: CSV (the model's features found by name, as model_queries) or .npy
// (2-D, one column per model feature in the model's order). `table` receives the CSV's table
// (for messages naming file lines); its path is set, its rows empty, for an .npy.
RowMatrix read_pool_file(const std::string& path, const SmoothedBeta& model,
                         const std::string& model_path, CsvTable& table);

// The candidates of an image pool: every stride-th pixel of the region whose corner is
// (roi_row, roi_col), row-major; candidate i is grid cell (i / cols, i % cols).
struct ImageGrid {
  int rows = 0, cols = 0;
  int stride = 1;
  int roi_row = 0, roi_col = 0;

  // The full-resolution pixel (row, col) of candidate i.
  std::array<int, 2> pixel(Index candidate) const;
};

// predict's columns and their values per query: alpha, beta, mean, variance and the
// equal-tailed credible interval [lower, upper] at `level`. `fail(i, what)` is called (and must
// throw) with the first query, in order, whose posterior admits no quantile.
extern const std::vector<std::string> kPosteriorColumns;
RowMatrix posterior_table(const BetaPosterior& posterior, double level,
                          const std::function<void(Index, const std::string&)>& fail);

}  // namespace smoothbeta::cli
