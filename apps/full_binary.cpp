#include "full_binary.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace smoothbeta::cli {
namespace {

std::vector<char*> saved_argv;

// The full program beside this one (in the build tree and where both are installed).
std::filesystem::path full_binary_path() {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  if (error) throw std::runtime_error("cannot find the running program (/proc/self/exe)");
  const std::filesystem::path full = self.parent_path() / kFullBinaryName;
  if (::access(full.c_str(), X_OK) == 0) return full;
  throw std::runtime_error(std::string("this command needs ") + kFullBinaryName +
                           " (OpenCV and the simulator), which is not installed beside " +
                           self.string());
}

}  // namespace

void save_command_line(int argc, char** argv) { saved_argv.assign(argv, argv + argc + 1); }

[[noreturn]] void run_full_binary() {
  const std::filesystem::path full = full_binary_path();
  std::cout.flush();
  ::execv(full.c_str(), saved_argv.data());
  throw std::runtime_error("cannot start " + full.string() + ": " + std::strerror(errno));
}

}  // namespace smoothbeta::cli
