#include "smoothbeta/error.hpp"

#include <utility>

namespace smoothbeta {
namespace {

// The compiler-style prefix "path:line:column: " lets editors and terminals jump to the spot,
// and makes what() printable as it is. Parts that are unknown (0) are left out.
std::string located_message(const std::string& path, const std::string& message, std::size_t line,
                            std::size_t column) {
  std::string out = path;
  if (line > 0) {
    out += ':' + std::to_string(line);
    if (column > 0) out += ':' + std::to_string(column);
  }
  out += ": ";
  out += message;
  return out;
}

}  // namespace

FileError::FileError(std::string path, const std::string& message, std::size_t line,
                     std::size_t column)
    : std::runtime_error(located_message(path, message, line, column)),
      path_(std::move(path)),
      line_(line),
      column_(column) {}

}  // namespace smoothbeta
