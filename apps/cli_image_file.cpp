// check_image_file (cli_image.hpp), in a file of its own: both image readers use it
// (cli_image_read.cpp, cli_image_read_png.cpp), and so does the image fuzz target (fuzz/), which
// compiles the readers without the rest of the command line.
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "cli_image.hpp"
#include "smoothbeta/error.hpp"

namespace smoothbeta::cli {

// Before a decoder sees the file: whether it is there and readable at all, so that the message
// can say so rather than that the image cannot be decoded.
void check_image_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a folder, not an image");
  if (!std::ifstream(path, std::ios::binary)) {
    const int error = errno;
    throw FileError(path, std::string("cannot open: ") + std::strerror(error));
  }
}

}  // namespace smoothbeta::cli
