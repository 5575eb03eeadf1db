// Whole-file reads and atomic writes: a reader never sees a half-written file, and a failed
// write leaves whatever was at the destination untouched.
#pragma once

#include <string>
#include <string_view>

namespace smoothbeta {

// Writes `contents` to a temporary file in the destination's folder, flushes it to disk, then
// renames it over `path`. Throws FileError (naming the path) on any failure, after removing the
// temporary file. A symbolic link is written through: the file it names is replaced (or
// created), the link stays. What is not a regular file is never replaced: a character device
// (/dev/null) or a pipe is written in place, a directory, block device or socket is refused.
// /dev/stdout, /dev/stderr, /dev/fd/N and /proc/self/fd/N are this process's descriptors,
// written as they are (at their offset, appending if they append).
void write_file_atomic(const std::string& path, std::string_view contents);

// The whole file as bytes; FileError if it cannot be read.
std::string read_file(const std::string& path);

}  // namespace smoothbeta
