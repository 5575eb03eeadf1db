// Numeric CSV files with a header row: the training, query and prediction files of the tool.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "smoothbeta/kernel.hpp"

namespace smoothbeta {

struct CsvTable {
  std::string path;
  std::vector<std::string> header;
  RowMatrix values;  // rows x header.size()
  // The 1-based file line of each row (blank lines are skipped, so this is not always row + 2),
  // for messages about a row found bad after reading.
  std::vector<std::size_t> row_lines;

  // The index of the column called `name`, or -1.
  Index column(const std::string& name) const;
};

struct CsvReadOptions {
  // NaN and infinite values are rejected (with line and column) unless allowed.
  bool allow_non_finite = false;
};

// Reads a comma-separated file: a header row of unique, non-empty names (double-quoted names
// may hold commas), then rows of numbers, as many as header names. Blank lines are skipped;
// CRLF line ends are accepted. Throws FileError with the path, the 1-based line and column
// and what is wrong: unreadable file, missing header, ragged row, a field that is not a number.
CsvTable read_csv(const std::string& path, const CsvReadOptions& options = {});

// Parses `text` (surrounding spaces allowed) as one number in the syntax read_csv accepts:
// decimal or scientific notation, an optional leading '+', "nan" and "inf". False if the text
// is anything else or out of the range of a double. Non-finite results are left to the caller.
bool parse_number(std::string_view text, double& value);

// Writes a header and rows of numbers, each double in its shortest form that reads back
// exactly (round trip), through write_file_atomic.
void write_csv(const std::string& path, const std::vector<std::string>& header,
               const Eigen::Ref<const RowMatrix>& values);
// The text write_csv writes, for a caller that writes several files as one (AtomicFiles).
std::string csv_text(const std::vector<std::string>& header,
                     const Eigen::Ref<const RowMatrix>& values);

}  // namespace smoothbeta
