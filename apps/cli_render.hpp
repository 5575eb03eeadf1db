// What the render subcommand shares with the grasping experiments, which render the views of a
// named object themselves.
#pragma once

#include <string>

#ifdef SMOOTHBETA_HAVE_SIM
#include "sim_views.hpp"
#endif

namespace smoothbeta::cli {

#ifdef SMOOTHBETA_HAVE_SIM
// Rendering options from the command line's --width, --height (empty: defaults) and --cache.
experiments::RenderViewsOptions render_options(const std::string& width,
                                               const std::string& height,
                                               const std::string& cache);
#endif

}  // namespace smoothbeta::cli
