// The parts of subcommands that need OpenCV (images, the descriptor bank) or the simulator.
//
// The command line is three programs (issue 10, item 5; docs/ARCHITECTURE.md): `smoothbeta`,
// which links neither and so starts in a few milliseconds (a `session tell` must not load the
// renderer's 150 libraries); `smoothbeta-image`, with OpenCV's filters and libpng, for the
// commands that read PNG images; and `smoothbeta-full`, which links everything. In the image
// and full programs these functions are the real ones (cli_image.cpp, cli_*_image.cpp,
// cli_fit_pixels.cpp), except predict_image, which only smoothbeta-full has; in smoothbeta
// (apps/cli_light.cpp) each hands the unchanged command line over to the program that has it
// (exec). They are called only after the options were checked and before anything was
// written, so the hand-over loses nothing.
//
// Every light subcommand that can take an image calls one of these when --image (or --pixels)
// is given; it must not include an OpenCV header itself.
#pragma once

#include <string>
#include <vector>

#include "cli_common.hpp"
#include "cli_pool.hpp"
#include "smoothbeta/model_file.hpp"

namespace smoothbeta::cli {

// An image as the pool of a model (vision::ImagePool: only the active features are filtered,
// standardised with --standardize's statistics or the model file's), with its grid.
struct ImageRows {
  RowMatrix pool;
  ImageGrid grid;
};
ImageRows image_pool_rows(const ImageArgs& args, const SmoothedBeta& model,
                          const ModelMetadata& metadata);

// Trials and their features, as fit learns from them.
struct TrainingSet {
  RowMatrix x;
  VectorXd successes;
  VectorXd failures;
  std::vector<std::string> names;
  Standardization standardization;  // of trials given as pixels
};
// fit --pixels: the bank's responses at the trials' pixels, standardised.
TrainingSet pixel_training_set(const FitArgs& args);

void predict_image(const PredictArgs& args, double level);  // predict --image
void session_ask_image(const SessionArgs& args);              // session ask --image
void session_tell_pixel(const SessionArgs& args);             // session tell --image --pixel

}  // namespace smoothbeta::cli
