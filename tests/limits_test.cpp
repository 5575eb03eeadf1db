// The input limits (limits.hpp): whole-file reads refuse what passes max_file_bytes, regular
// files before reading, pipes and devices while reading, so that `fit --data /dev/zero` ends
// with a message instead of taking all memory (issue 11, item 5).
#include "smoothbeta/limits.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <string>
#include <thread>

#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"
#include "scoped_limits.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

InputLimits file_limit(std::uint64_t max_file_bytes) {
  InputLimits limits;
  limits.max_file_bytes = max_file_bytes;
  return limits;
}

std::string error_of(const std::string& path) {
  try {
    read_file(path);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST(InputLimits, DefaultsAndValidation) {
  const InputLimits defaults;
  EXPECT_EQ(defaults.max_file_bytes, 4294967296u);
  EXPECT_EQ(defaults.max_image_pixels, 100000000u);
  EXPECT_EQ(defaults.max_image_bytes, 4294967296u);
  EXPECT_EQ(input_limits().max_file_bytes, defaults.max_file_bytes);
  InputLimits zero;
  zero.max_image_pixels = 0;
  EXPECT_THROW(set_input_limits(zero), std::invalid_argument);
  EXPECT_EQ(input_limits().max_image_pixels, defaults.max_image_pixels);  // unchanged
}

TEST(InputLimits, SizeText) {
  EXPECT_EQ(size_text(1), "1 byte");
  EXPECT_EQ(size_text(1000), "1000 bytes");
  EXPECT_EQ(size_text(1536), "1.5 KiB (1536 bytes)");
  EXPECT_EQ(size_text(std::uint64_t{4} << 30), "4.0 GiB (4294967296 bytes)");
  EXPECT_EQ(size_text(UINT64_MAX), "16.0 EiB (18446744073709551615 bytes)");
}

TEST(InputLimits, ARegularFileIsCheckedBeforeReading) {
  const std::string dir = testing::temp_dir("limits");
  const std::string path = dir + "/data.csv";
  std::ofstream(path) << "0123456789";
  const testing::ScopedInputLimits limits(file_limit(10));
  EXPECT_EQ(read_file(path), "0123456789");  // at the limit
  std::ofstream(path) << "0123456789!";
  EXPECT_EQ(error_of(path), path +
                                ": is 11 bytes, more than the input limit of 10 bytes "
                                "(InputLimits::max_file_bytes; --max-input-bytes)");
}

TEST(InputLimits, AnEndlessDeviceIsReadUpToTheLimit) {
  const testing::ScopedInputLimits limits(file_limit(1 << 20));
  EXPECT_EQ(error_of("/dev/zero"),
            "/dev/zero: is longer than the input limit of 1.0 MiB (1048576 bytes) "
            "(InputLimits::max_file_bytes; --max-input-bytes)");
}

TEST(InputLimits, APipeIsReadUpToTheLimit) {
  const std::string dir = testing::temp_dir("limits");
  const std::string fifo = dir + "/pipe";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const testing::ScopedInputLimits limits(file_limit(100));
  // A writer that gives 100 bytes and closes (accepted), then one that gives 101 (refused).
  for (const std::size_t bytes : {std::size_t{100}, std::size_t{101}}) {
    std::thread writer([&] { std::ofstream(fifo) << std::string(bytes, 'x'); });
    const std::string message = error_of(fifo);
    writer.join();
    if (bytes == 100)
      EXPECT_EQ(message, "");
    else
      EXPECT_NE(message.find("is longer than the input limit of 100 bytes"), std::string::npos)
          << message;
  }
}

}  // namespace
}  // namespace smoothbeta
