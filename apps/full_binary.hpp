// Handing a command over from the light `smoothbeta` to `smoothbeta-full` (cli_heavy.hpp).
#pragma once

namespace smoothbeta::cli {

inline constexpr const char* kFullBinaryName = "smoothbeta-full";

// Keeps argv for run_full_binary (main calls it first).
void save_command_line(int argc, char** argv);

// Replaces this process by smoothbeta-full with the same arguments, found beside this program
// (the build tree's bin/, or the installed bin/). Returns only by throwing (std::runtime_error)
// when it cannot be started.
[[noreturn]] void run_full_binary();

}  // namespace smoothbeta::cli
