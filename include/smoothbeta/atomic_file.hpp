// Whole-file reads and atomic writes: a reader never sees a half-written file, and a failed
// write leaves whatever was at the destination untouched.
#pragma once

#include <string>
#include <string_view>

namespace smoothbeta {

// Writes `contents` to a temporary file in the destination's folder, flushes it to disk, then
// renames it over `path`. Throws FileError (naming the path) on any failure, after removing the
// temporary file.
void write_file_atomic(const std::string& path, std::string_view contents);

// The whole file as bytes; FileError if it cannot be read.
std::string read_file(const std::string& path);

}  // namespace smoothbeta
