// smoothbeta-image's stand-in for the one image part it does not run (cli_heavy.hpp):
// predict --image draws its grasp map with OpenCV's image codecs, so it is smoothbeta-full's.
#include "cli_heavy.hpp"
#include "full_binary.hpp"

namespace smoothbeta::cli {

void predict_image(const PredictArgs&, double) { run_full_binary(); }

}  // namespace smoothbeta::cli
