// What every fuzz target shares (fuzz/README.md): the input reaches the reader as a file, the
// way a user hands it over, and the one acceptable failure is the project's own error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "smoothbeta/error.hpp"
#include "smoothbeta/limits.hpp"

namespace smoothbeta::fuzz {

// A folder of this process's own under $TMPDIR (or /tmp), made at the first call and removed
// when the process ends normally.
const std::string& scratch_dir();

// Writes the bytes to scratch_dir()/name, replacing what was there, and returns the path.
std::string write_input(const std::string& name, const std::uint8_t* data, std::size_t size);

// Input limits far below the defaults, so that one input cannot spend seconds or gigabytes:
// the limits' checks are what is fuzzed, not the machine's memory (the defaults are tested in
// tests/limits_test.cpp).
void use_small_limits();

// Runs `read`. FileError and LimitError are the answers bad input should get; anything else
// (another exception, a crash, a sanitizer report) leaves the harness, and libFuzzer reports
// it with the input that caused it.
template <class Read>
void expect_own_errors(Read&& read) {
  try {
    read();
  } catch (const FileError&) {
  } catch (const LimitError&) {
  }
}

}  // namespace smoothbeta::fuzz
