// Exceptions of the project. Bad values passed to the API are std::invalid_argument; problems
// with files (unreadable, malformed CSV, corrupt model) are FileError, which carries the path and,
// where known, the line and column, so the command line can say exactly where the problem is.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace smoothbeta {

// `text` made fit for a one-line message: line breaks and tabs become single spaces, other
// control bytes, NUL and bytes that are not valid UTF-8 become \xNN, and text past `max_chars`
// bytes (0: no limit) becomes "...". Used for every FileError, so that a binary file given as
// text, or a file name with a line break, gives one readable line.
std::string printable(std::string_view text, std::size_t max_chars = 0);

class FileError : public std::runtime_error {
 public:
  // line and column are 1-based; 0 means "not applicable". The message is made printable().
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
