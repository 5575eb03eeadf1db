// What the render subcommand shares with the grasping experiments, which render the views of a
// named object themselves, and its sibling `try`: one simulated grasp at a pixel of a view.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "cli_common.hpp"

#ifdef SMOOTHBETA_HAVE_SIM
#include "smoothbeta/sim/view_set.hpp"
#endif

namespace smoothbeta::cli {

// The rendered views' sizes and counts (the help states them).
inline constexpr Bounds kImageSideBounds{8, 8192};
inline constexpr Bounds kViewsBounds{1, 10'000};
inline constexpr Bounds kHiddenBounds{0, 10'000};
inline constexpr Bounds kTruthTrialsBounds{1, 100'000};

struct TryArgs {
  std::string views;   // the view folder
  std::string object;  // empty: the object the view's camera names
  std::string view;    // position in views.json's "views"
  std::string pixel;   // "row,col", full resolution
  std::string seed = "1";
};

// `smoothbeta try`; null without the simulated world.
CLI::App* add_try_command(CLI::App& app, TryArgs& args);
void run_try(const TryArgs& args);

#ifdef SMOOTHBETA_HAVE_SIM
// Rendering options from the command line's --width, --height (empty: defaults) and --cache.
sim::RenderViewsOptions render_options(const std::string& width,
                                               const std::string& height,
                                               const std::string& cache);
#endif

}  // namespace smoothbeta::cli
