// Handlers for MuJoCo's errors and warnings (mujoco_errors.hpp).
#include "sim/mujoco_errors.hpp"

#include <mujoco/mujoco.h>

#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <string>

#include "smoothbeta/error.hpp"

namespace smoothbeta::sim::internal {
namespace {

// The first warnings are shown and the rest only counted: a scene that goes unstable repeats
// its warning at every step, and one grasp has thousands of steps.
constexpr int kWarningsShown = 5;

// MuJoCo calls this where its default handler would end the process, and does not expect it
// to return. (mj_loadXML installs handlers of its own while it compiles, turning errors into its
// error text, and puts ours back afterwards.) The exception unwinds through MuJoCo's C frames,
// which have unwind tables on x86-64 (tests/sim/world_test.cpp catches one thrown there).
void throw_error(const char* message) {
  throw std::runtime_error("MuJoCo: " + printable(message ? message : "(no message)"));
}

void print_warning(const char* message) {
  static std::mutex mutex;
  static int count = 0;
  const std::lock_guard<std::mutex> lock(mutex);
  ++count;
  if (count <= kWarningsShown)
    std::fprintf(stderr, "smoothbeta: warning: MuJoCo: %s\n",
                 printable(message ? message : "(no message)").c_str());
  if (count == kWarningsShown)
    std::fprintf(stderr, "smoothbeta: warning: further MuJoCo warnings are not shown\n");
}

}  // namespace

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = throw_error;
    mju_user_warning = print_warning;
  });
}

}  // namespace smoothbeta::sim::internal
