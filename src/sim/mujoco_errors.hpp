// MuJoCo's errors as our exceptions. MuJoCo reports an error through mju_error, whose default
// handler prints "Press Enter to exit", waits for a key and ends the process (exit 1), and a
// warning through mju_warning, whose default appends it to MUJOCO_LOG.TXT in the working folder
// and prints it to stdout, where it would mix with a command's output. Every part of the library
// that calls MuJoCo installs the handlers below first.
#pragma once

namespace smoothbeta::sim::internal {

// Installs, once per process and thread-safely, handlers that turn every MuJoCo error into a
// std::runtime_error("MuJoCo: <message>") with the message on one line (printable() of
// error.hpp), and print warnings to stderr, one line each (the first five; then one line saying
// that more are not shown).
void install_mujoco_handlers();

}  // namespace smoothbeta::sim::internal
