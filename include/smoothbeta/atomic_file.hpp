// Whole-file reads and atomic writes: a reader never sees a half-written file, and a failed
// write leaves whatever was at the destination untouched.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace smoothbeta {

// Writes `contents` to a temporary file in the destination's folder, flushes it to disk, then
// renames it over `path`. Throws FileError (naming the path) on any failure, after removing the
// temporary file. A symbolic link is written through: the file it names is replaced (or
// created), the link stays. What is not a regular file is never replaced: a character device
// (/dev/null) or a pipe is written in place, a directory, block device or socket is refused.
// /dev/stdout, /dev/stderr, /dev/fd/N and /proc/self/fd/N are this process's descriptors,
// written as they are (at their offset, appending if they append).
void write_file_atomic(const std::string& path, std::string_view contents);

// Several files that change together or not at all, as a command with two outputs needs (a
// failed command changes no existing file). add() writes each to a temporary file next to its
// destination and flushes it, as write_file_atomic does; commit() then renames them over their
// destinations, after writing what is written in place (devices, pipes, descriptors), which is
// what can fail at that point. A failure in add(), or an AtomicFiles destroyed uncommitted,
// leaves every destination as it was and no temporary file. What remains possible: a rename
// failing after another succeeded, which a flushed file in its own folder does not meet short
// of the disk failing.
class AtomicFiles {
 public:
  AtomicFiles();
  ~AtomicFiles();
  AtomicFiles(const AtomicFiles&) = delete;
  AtomicFiles& operator=(const AtomicFiles&) = delete;

  void add(const std::string& path, std::string_view contents);  // FileError naming the path
  void commit();

  struct Staged;

 private:
  std::vector<Staged> staged_;
};

// The whole file as bytes; FileError if it cannot be read or is larger than
// input_limits().max_file_bytes (limits.hpp), checked before reading for a regular file and
// while reading for a pipe or device. A pipe or device read as text (CSV, JSON) is refused at
// its first NUL byte, which no text holds: /dev/zero fails at once instead of after the limit.
enum class FileContents { kBinary, kText };
std::string read_file(const std::string& path, FileContents contents = FileContents::kBinary);

}  // namespace smoothbeta
