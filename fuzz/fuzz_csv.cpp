// The CSV reader (training, query and pool files), with and without non-finite values allowed,
// and the number syntax on its own.
#include <string_view>

#include "fuzz_util.hpp"
#include "smoothbeta/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace smoothbeta;
  static const bool limited = (fuzz::use_small_limits(), true);
  (void)limited;
  const std::string path = fuzz::write_input("input.csv", data, size);
  for (const bool allow_non_finite : {false, true}) {
    fuzz::expect_own_errors([&] {
      CsvReadOptions options;
      options.allow_non_finite = allow_non_finite;
      const CsvTable table = read_csv(path, options);
      // What a reader promises about what it returns.
      if (table.values.cols() != static_cast<Index>(table.header.size()) ||
          table.row_lines.size() != static_cast<std::size_t>(table.values.rows()))
        __builtin_trap();
      if (!allow_non_finite && !table.values.allFinite()) __builtin_trap();
    });
  }
  double value = 0.0;
  parse_number(std::string_view(reinterpret_cast<const char*>(data), size), value);
  return 0;
}
