#include "smoothbeta/csv.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <unordered_set>
#include <utility>

#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"

namespace smoothbeta {
namespace {

constexpr std::string_view kSpaces = " \t";

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(kSpaces);
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(kSpaces);
  return text.substr(first, last - first + 1);
}

// One physical line of the file, without its line end, and its 1-based number.
struct Line {
  std::string_view text;
  std::size_t number;
};

// Hands out the non-blank lines in order. Line numbers count every line, blank or not, so
// that they match what an editor shows.
class LineReader {
 public:
  explicit LineReader(std::string_view contents) : rest_(contents) {
    // A UTF-8 byte-order mark (spreadsheet exports add one) is not part of the first name.
    constexpr std::string_view kBom = "\xEF\xBB\xBF";
    if (rest_.substr(0, kBom.size()) == kBom) rest_.remove_prefix(kBom.size());
  }

  bool next(Line& line) {
    while (!rest_.empty()) {
      const auto end = rest_.find('\n');
      std::string_view text = rest_.substr(0, end);
      rest_.remove_prefix(end == std::string_view::npos ? rest_.size() : end + 1);
      ++number_;
      if (!text.empty() && text.back() == '\r') text.remove_suffix(1);  // CRLF
      if (trim(text).empty()) continue;
      line = {text, number_};
      return true;
    }
    return false;
  }

 private:
  std::string_view rest_;
  std::size_t number_ = 0;
};

// Splits a line at commas. A field may be double-quoted, so that it can hold commas; inside
// quotes "" stands for one quote. Spaces around a field (and around its quotes) are dropped.
// Quoted fields cannot span lines: the files this reads hold names and numbers only.
std::vector<std::string> split_fields(const std::string& path, const Line& line) {
  std::vector<std::string> fields;
  const std::string_view text = line.text;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t column = fields.size() + 1;
    while (pos < text.size() && kSpaces.find(text[pos]) != std::string_view::npos) ++pos;
    std::string field;
    if (pos < text.size() && text[pos] == '"') {
      ++pos;
      for (;;) {
        if (pos >= text.size())
          throw FileError(path, "unterminated double quote", line.number, column);
        if (text[pos] == '"') {
          if (pos + 1 < text.size() && text[pos + 1] == '"') {
            field += '"';
            pos += 2;
            continue;
          }
          ++pos;
          break;
        }
        field += text[pos++];
      }
      while (pos < text.size() && kSpaces.find(text[pos]) != std::string_view::npos) ++pos;
      if (pos < text.size() && text[pos] != ',')
        throw FileError(path, "unexpected text after a closing double quote", line.number, column);
    } else {
      const auto comma = text.find(',', pos);
      field = std::string(trim(text.substr(
          pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos)));
      pos = comma == std::string_view::npos ? text.size() : comma;
    }
    fields.push_back(std::move(field));
    if (pos >= text.size()) return fields;
    ++pos;  // the comma
  }
}

enum class NumberStatus { kOk, kNotANumber, kOutOfRange };

// The whole field must be one number in the syntax of std::from_chars (decimal or scientific,
// "nan", "inf"), optionally with a leading '+'; anything else, trailing text included, fails.
NumberStatus parse_field(std::string_view field, double& value) {
  if (field.size() > 1 && field[0] == '+' && field[1] != '-' && field[1] != '+')
    field.remove_prefix(1);
  if (field.empty()) return NumberStatus::kNotANumber;
  const char* end = field.data() + field.size();
  const auto result = std::from_chars(field.data(), end, value);
  if (result.ec == std::errc::result_out_of_range) return NumberStatus::kOutOfRange;
  if (result.ec != std::errc() || result.ptr != end) return NumberStatus::kNotANumber;
  return NumberStatus::kOk;
}

std::vector<std::string> read_header(const std::string& path, const Line& line) {
  // UTF-16 and UTF-32 text (byte-order marks FF FE, FE FF; NULs between the letters) would
  // give names of binary bytes that no query file could match.
  const std::string_view text = line.text;
  if (text.substr(0, 2) == "\xFF\xFE" || text.substr(0, 2) == "\xFE\xFF")
    throw FileError(path,
                    "UTF-16 or UTF-32 text (it starts with a byte-order mark): save it as "
                    "UTF-8 or ASCII",
                    line.number, 1);
  std::vector<std::string> header = split_fields(path, line);
  // A file that starts with data has no header; taking its numbers as names would only give
  // a puzzling "duplicate name" or "no column named ..." later on.
  bool all_numbers = true;
  for (const std::string& name : header) {
    double ignored = 0.0;
    all_numbers = all_numbers && parse_field(name, ignored) == NumberStatus::kOk;
  }
  if (all_numbers)
    throw FileError(path, "the first line holds numbers, not a header row of column names",
                    line.number);
  std::unordered_set<std::string> seen;
  for (std::size_t c = 0; c < header.size(); ++c) {
    const std::string& name = header[c];
    if (name.empty())
      throw FileError(path, "empty column name in the header row", line.number, c + 1);
    // Control bytes (NUL, escapes) make a name no one can type or match; a binary file lands
    // here too.
    for (const char ch : name)
      if (static_cast<unsigned char>(ch) < 0x20 || ch == '\x7F')
        throw FileError(path,
                        "column name '" + name +
                            "' holds a control byte, which a name "
                            "may not",
                        line.number, c + 1);
    if (!seen.insert(name).second)
      throw FileError(path, "duplicate column name '" + name + "' in the header row", line.number,
                      c + 1);
  }
  return header;
}

// Reads one data row into `out`, appending header.size() values.
void read_row(const std::string& path, const Line& line, const std::vector<std::string>& header,
              const CsvReadOptions& options, std::vector<double>& out) {
  const std::vector<std::string> fields = split_fields(path, line);
  if (fields.size() != header.size())
    throw FileError(path,
                    "expected " + std::to_string(header.size()) +
                        " fields (as many as header names), found " + std::to_string(fields.size()),
                    line.number);
  for (std::size_t c = 0; c < fields.size(); ++c) {
    const std::string where = "column '" + header[c] + "': ";
    double value = 0.0;
    switch (parse_field(fields[c], value)) {
      case NumberStatus::kOk:
        break;
      case NumberStatus::kNotANumber:
        throw FileError(path,
                        where + (fields[c].empty() ? std::string("empty field, expected a number")
                                                   : "'" + fields[c] + "' is not a number"),
                        line.number, c + 1);
      case NumberStatus::kOutOfRange:
        throw FileError(path, where + "'" + fields[c] + "' is out of the range of a double",
                        line.number, c + 1);
    }
    if (!options.allow_non_finite && !std::isfinite(value))
      throw FileError(path, where + "'" + fields[c] + "' is not a finite number", line.number,
                      c + 1);
    out.push_back(value);
  }
}

// A name is quoted when reading it back unquoted would change it.
std::string csv_name(const std::string& name) {
  if (name.empty()) throw std::invalid_argument("write_csv: empty column name");
  if (name.find_first_of("\r\n") != std::string::npos)
    throw std::invalid_argument("write_csv: column name '" + name + "' holds a line break");
  const bool plain = name.find_first_of(",\"") == std::string::npos && trim(name) == name;
  if (plain) return name;
  std::string quoted = "\"";
  for (const char ch : name) {
    if (ch == '"') quoted += '"';
    quoted += ch;
  }
  quoted += '"';
  return quoted;
}

}  // namespace

bool parse_number(std::string_view text, double& value) {
  return parse_field(trim(text), value) == NumberStatus::kOk;
}

Index CsvTable::column(const std::string& name) const {
  for (std::size_t c = 0; c < header.size(); ++c)
    if (header[c] == name) return static_cast<Index>(c);
  return -1;
}

CsvTable read_csv(const std::string& path, const CsvReadOptions& options) {
  const std::string contents = read_file(path, FileContents::kText);
  LineReader lines(contents);
  Line line;
  if (!lines.next(line)) throw FileError(path, "empty file: expected a header row");

  CsvTable table;
  table.path = path;
  table.header = read_header(path, line);
  std::vector<double> values;
  Index rows = 0;
  while (lines.next(line)) {
    read_row(path, line, table.header, options, values);
    table.row_lines.push_back(line.number);
    ++rows;
  }
  const auto cols = static_cast<Index>(table.header.size());
  table.values = Eigen::Map<const RowMatrix>(values.data(), rows, cols);
  return table;
}

std::string csv_text(const std::vector<std::string>& header,
                     const Eigen::Ref<const RowMatrix>& values) {
  if (header.empty()) throw std::invalid_argument("write_csv: no columns");
  if (static_cast<Index>(header.size()) != values.cols())
    throw std::invalid_argument("write_csv: " + std::to_string(header.size()) +
                                " column names for " + std::to_string(values.cols()) +
                                " columns of values");
  std::unordered_set<std::string> seen;
  std::string out;
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (!seen.insert(header[c]).second)
      throw std::invalid_argument("write_csv: duplicate column name '" + header[c] + "'");
    if (c > 0) out += ',';
    out += csv_name(header[c]);
  }
  out += '\n';
  // 32 characters hold any double in shortest round-trip form (at most 24 are needed).
  char number[32];
  for (Index i = 0; i < values.rows(); ++i) {
    for (Index j = 0; j < values.cols(); ++j) {
      if (j > 0) out += ',';
      const auto result = std::to_chars(number, number + sizeof number, values(i, j));
      out.append(number, result.ptr);
    }
    out += '\n';
  }
  return out;
}

void write_csv(const std::string& path, const std::vector<std::string>& header,
               const Eigen::Ref<const RowMatrix>& values) {
  write_file_atomic(path, csv_text(header, values));
}

}  // namespace smoothbeta
