// The parts of subcommands that need OpenCV (images, the descriptor bank) or the simulator.
//
// The command line is two programs (issue 10, item 5): `smoothbeta`, which links neither and so
// starts in a few milliseconds (a `session tell` must not load the renderer's 150 libraries),
// and `smoothbeta-full`, which links everything. In smoothbeta-full these functions are the
// real ones (cli_*_image.cpp and the heavy subcommands' files); in smoothbeta (apps/light.cpp)
// each hands the unchanged command line over to smoothbeta-full (exec) — they are called only
// after the options were checked and before anything was read or written.
//
// Every light subcommand that can take an image calls one of these when --image (or --pixels)
// is given; it must not include an OpenCV header itself.
#pragma once

#include "cli_common.hpp"

namespace smoothbeta::cli {

void predict_image(const PredictArgs& args, double level);  // predict --image
void fit_pixels(const FitArgs& args);                         // fit --pixels
void score_image(const ScoreArgs& args);                      // score --image
void select_image(const SelectArgs& args);                    // select --image
void session_ask_image(const SessionArgs& args);              // session ask --image
void session_tell_pixel(const SessionArgs& args);             // session tell --image --pixel

}  // namespace smoothbeta::cli
