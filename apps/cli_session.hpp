// What the two halves of `smoothbeta session` share: cli_session.cpp (no OpenCV, in the light
// binary) and cli_session_image.cpp (ask --image, tell --image --pixel; cli_heavy.hpp).
#pragma once

#include <optional>
#include <string>
#include <utility>

#include "cli_common.hpp"
#include "smoothbeta/session.hpp"

namespace smoothbeta::cli {

// The session file, for writing (ask, tell) or read-only.
Session open_session(const SessionArgs& args, bool write);

// --count and --lease of an ask, checked, and --out checked as an output path.
struct AskSettings {
  Index count = 1;
  std::optional<double> lease;  // none: the session's
};
AskSettings ask_settings(const SessionArgs& args);

// The outcome of a tell: exactly one of --success, --failure, --counts S,F.
std::pair<double, double> tell_outcome(const SessionArgs& args);

// --pixel ROW,COL: two integers >= 0 (whether the pixel is in the image is the caller's check).
std::pair<int, int> pixel_option(const std::string& text);

// The CSV (or other text) of an ask: to --out, atomically, or to the standard output.
void write_or_print(const std::string& out, const std::string& text);

// "trial N: recorded", or that a repeated tell changed nothing.
void print_tell(const TellResult& result);

}  // namespace smoothbeta::cli
