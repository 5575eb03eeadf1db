// The light smoothbeta's stand-ins for the parts that need OpenCV or the simulator
// (cli_heavy.hpp): each hands the whole command line over to the program that has them, which
// runs it from the start: smoothbeta-image for what reads images (it hands on to
// smoothbeta-full what it cannot read), smoothbeta-full for predict --image, which also draws
// one. Nothing has been read or written when they are called.
#include "cli_heavy.hpp"
#include "full_binary.hpp"

namespace smoothbeta::cli {

ImageRows image_pool_rows(const ImageArgs&, const SmoothedBeta&, const ModelMetadata&) {
  run_image_binary();
}
TrainingSet pixel_training_set(const FitArgs&) { run_image_binary(); }
void predict_image(const PredictArgs&, double) { run_full_binary(); }
void session_ask_image(const SessionArgs&) { run_image_binary(); }
void session_tell_pixel(const SessionArgs&) { run_image_binary(); }

}  // namespace smoothbeta::cli
