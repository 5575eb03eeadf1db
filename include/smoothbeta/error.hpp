// Exceptions of the project. Bad values passed to the API are std::invalid_argument; problems
// with files (unreadable, malformed CSV, corrupt model) are FileError, which carries the path and,
// where known, the line and column, so the command line can say exactly where the problem is.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace smoothbeta {

class FileError : public std::runtime_error {
 public:
  // line and column are 1-based; 0 means "not applicable".
  FileError(std::string path, const std::string& message, std::size_t line = 0,
            std::size_t column = 0);

  const std::string& path() const noexcept { return path_; }
  std::size_t line() const noexcept { return line_; }
  std::size_t column() const noexcept { return column_; }

 private:
  std::string path_;
  std::size_t line_;
  std::size_t column_;
};

}  // namespace smoothbeta
