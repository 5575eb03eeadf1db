// The .npy reader (feature files of `smoothbeta features`, numpy's own files).
#include <functional>
#include <numeric>

#include "fuzz_util.hpp"
#include "smoothbeta/npy.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace smoothbeta;
  static const bool limited = (fuzz::use_small_limits(), true);
  (void)limited;
  const std::string path = fuzz::write_input("input.npy", data, size);
  fuzz::expect_own_errors([&] {
    const NpyArray array = read_npy(path);
    const std::size_t count = std::accumulate(array.shape.begin(), array.shape.end(),
                                              std::size_t{1}, std::multiplies<>());
    if (array.values.size() != count) __builtin_trap();  // the shape must describe the values
  });
  return 0;
}
