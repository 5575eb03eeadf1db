#include "smoothbeta/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include "smoothbeta/error.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

// Files are written with std::ofstream, not write_csv, so the reader is tested on its own.
std::string write_text(const std::string& text, const std::string& name = "in.csv") {
  const std::string path = testing::temp_dir("csv") + "/" + name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::uint64_t bits_of(double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof bits);
  return bits;
}

// Reads `text` and expects a FileError at `line`:`column` whose message holds `fragment`.
void expect_error(const std::string& text, std::size_t line, std::size_t column,
                  const std::string& fragment, const CsvReadOptions& options = {}) {
  const std::string path = write_text(text);
  try {
    read_csv(path, options);
    ADD_FAILURE() << "no error for:\n" << text;
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), path);
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_EQ(e.column(), column) << e.what();
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path + ":", 0), 0u) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

// Names no query file could match (issue 11: a UTF-16 file gave a feature named "\xff\xfe\0u").
TEST(ReadCsv, Utf16TextAndControlBytesInNamesAreRefused) {
  expect_error(std::string("\xFF\xFEu\0,\0v\0\n", 9) + "1,2\n", 1, 1, "UTF-16");
  expect_error(std::string("\xFE\xFF\0u\n1\n", 7), 1, 1, "UTF-16");
  expect_error(std::string("a,b\x01c\n1,2\n"), 1, 2, "control byte");
  expect_error(std::string("a,\"b\tc\"\n1,2\n"), 1, 2, "control byte");
}

TEST(ReadCsv, HeaderAndRows) {
  const CsvTable t = read_csv(write_text("a,b,c\n1,2.5,-3e2\n4,5,6\n"));
  ASSERT_EQ(t.header, (std::vector<std::string>{"a", "b", "c"}));
  ASSERT_EQ(t.values.rows(), 2);
  ASSERT_EQ(t.values.cols(), 3);
  EXPECT_EQ(t.values(0, 1), 2.5);
  EXPECT_EQ(t.values(0, 2), -300.0);
  EXPECT_EQ(t.values(1, 0), 4.0);
  EXPECT_EQ(t.column("b"), 1);
  EXPECT_EQ(t.column("z"), -1);
}

TEST(ReadCsv, SpacesCrlfBlankLinesBomAndPlusSign) {
  const CsvTable t = read_csv(write_text("\xEF\xBB\xBF x , y\r\n\r\n  1 ,\t+2 \r\n   \n.5,7.\r\n"));
  ASSERT_EQ(t.header, (std::vector<std::string>{"x", "y"}));
  ASSERT_EQ(t.values.rows(), 2);
  EXPECT_EQ(t.values(0, 0), 1.0);
  EXPECT_EQ(t.values(0, 1), 2.0);
  EXPECT_EQ(t.values(1, 0), 0.5);
  EXPECT_EQ(t.values(1, 1), 7.0);
  EXPECT_EQ(t.row_lines, (std::vector<std::size_t>{3, 5}));  // blank lines still count
}

TEST(ReadCsv, QuotedNamesMayHoldCommasAndQuotes) {
  const CsvTable t = read_csv(write_text("\"a,b\", \"say \"\"hi\"\"\" ,c\n1,2,3\n"));
  EXPECT_EQ(t.header, (std::vector<std::string>{"a,b", "say \"hi\"", "c"}));
}

TEST(ReadCsv, HeaderOnlyGivesNoRows) {
  const CsvTable t = read_csv(write_text("successes,failures,x\n\n"));
  EXPECT_EQ(t.header.size(), 3u);
  EXPECT_EQ(t.values.rows(), 0);
  EXPECT_EQ(t.values.cols(), 3);
}

TEST(ReadCsv, NoFinalNewline) {
  const CsvTable t = read_csv(write_text("a\n1\n2"));
  EXPECT_EQ(t.values.rows(), 2);
  EXPECT_EQ(t.values(1, 0), 2.0);
}

TEST(ReadCsv, NotANumber) {
  expect_error("a,b\n1,2\n3,1.5x\n", 3, 2, "column 'b': '1.5x' is not a number");
  expect_error("a,b\n1,abc\n", 2, 2, "column 'b': 'abc' is not a number");
  expect_error("a,b\n1,2\n\n ,4\n", 4, 1, "column 'a': empty field, expected a number");
  expect_error("a,b\n1,\n", 2, 2, "empty field");
  expect_error("a,b\n0x10,1\n", 2, 1, "'0x10' is not a number");
  expect_error("a,b\n1 2,1\n", 2, 1, "'1 2' is not a number");
  expect_error("a,b\n++1,1\n", 2, 1, "'++1' is not a number");
  expect_error("a,b\n1,1e400\n", 2, 2, "'1e400' is out of the range of a double");
}

TEST(ReadCsv, NonFiniteRejectedUnlessAllowed) {
  expect_error("a,b\n1,nan\n", 2, 2, "column 'b': 'nan' is not a finite number");
  expect_error("a,b\n-inf,1\n", 2, 1, "'-inf' is not a finite number");
  expect_error("a,b\n1,2\n1,Infinity\n", 3, 2, "not a finite number");
  CsvReadOptions allow;
  allow.allow_non_finite = true;
  const CsvTable t = read_csv(write_text("a,b\nnan,-inf\n"), allow);
  EXPECT_TRUE(std::isnan(t.values(0, 0)));
  EXPECT_EQ(t.values(0, 1), -std::numeric_limits<double>::infinity());
}

TEST(ReadCsv, RaggedRowsSayExpectedAndFound) {
  expect_error("a,b,c\n1,2,3\n1,2\n", 3, 0, "expected 3 fields (as many as header names), found 2");
  expect_error("a,b\n1,2,3\n", 2, 0, "expected 2 fields (as many as header names), found 3");
  expect_error("a,b\n1,2,\n", 2, 0, "found 3");
}

TEST(ReadCsv, BadHeaders) {
  expect_error("a,,c\n1,2,3\n", 1, 2, "empty column name");
  expect_error("a,b,a\n1,2,3\n", 1, 3, "duplicate column name 'a'");
  expect_error("\n\n x , y , x\n", 3, 3, "duplicate column name 'x'");
  expect_error("1,2\n3,4\n", 1, 0, "holds numbers, not a header row");
  expect_error("0,0,1\n", 1, 0, "holds numbers");  // before the duplicate 0 is noticed
  expect_error("\"a,b\n1\n", 1, 1, "unterminated double quote");
  expect_error("\"a\"b,c\n1,2\n", 1, 1, "unexpected text after a closing double quote");
}

TEST(ReadCsv, EmptyOrMissingFile) {
  expect_error("", 0, 0, "empty file: expected a header row");
  expect_error("\n  \r\n\n", 0, 0, "empty file");
  const std::string missing = testing::temp_dir("csv") + "/missing.csv";
  try {
    read_csv(missing);
    FAIL() << "expected FileError";
  } catch (const FileError& e) {
    EXPECT_EQ(e.path(), missing);
    EXPECT_NE(std::string(e.what()).find("No such file"), std::string::npos) << e.what();
  }
}

TEST(ParseNumber, SameSyntaxAsTheReader) {
  double v = 0.0;
  EXPECT_TRUE(parse_number(" +2.5e1 ", v));
  EXPECT_EQ(v, 25.0);
  EXPECT_TRUE(parse_number("inf", v));
  EXPECT_TRUE(std::isinf(v));
  for (const char* bad : {"", " ", "1.5x", "abc", "1,2", "--1", "1e999", "0x1p3"})
    EXPECT_FALSE(parse_number(bad, v)) << bad;
}

TEST(WriteCsv, RandomDoublesRoundTripBitExactly) {
  // Random bit patterns cover subnormals, huge and tiny exponents and -0; NaN and infinity are
  // replaced, as the default reader rejects them.
  std::mt19937_64 rng(20120901);
  RowMatrix values(300, 7);
  for (Index i = 0; i < values.rows(); ++i) {
    for (Index j = 0; j < values.cols(); ++j) {
      const std::uint64_t bits = rng();
      double v = 0.0;
      std::memcpy(&v, &bits, sizeof v);
      if (!std::isfinite(v)) v = std::ldexp(static_cast<double>(bits >> 11), -53);
      values(i, j) = v;
    }
  }
  values(0, 0) = -0.0;
  values(0, 1) = std::numeric_limits<double>::denorm_min();
  values(0, 2) = std::numeric_limits<double>::max();
  values(0, 3) = std::numeric_limits<double>::lowest();
  values(0, 4) = 0.1;
  values(0, 5) = 1.0 / 3.0;
  values(0, 6) = 123456789.0;

  const std::vector<std::string> header{"a", "b", "c", "d", "e", "f", "g"};
  const std::string path = testing::temp_dir("csv") + "/round.csv";
  write_csv(path, header, values);
  const CsvTable t = read_csv(path);
  ASSERT_EQ(t.header, header);
  ASSERT_EQ(t.values.rows(), values.rows());
  ASSERT_EQ(t.values.cols(), values.cols());
  for (Index i = 0; i < values.rows(); ++i)
    for (Index j = 0; j < values.cols(); ++j)
      ASSERT_EQ(bits_of(t.values(i, j)), bits_of(values(i, j))) << i << "," << j;
}

TEST(WriteCsv, ShortestFormAndAwkwardNames) {
  RowMatrix values(1, 4);
  values << 0.1, 2.0, -1e-300, 1e21;
  const std::vector<std::string> header{"plain", "with,comma", "with \"quote\"", " padded "};
  const std::string path = testing::temp_dir("csv") + "/names.csv";
  write_csv(path, header, values);
  std::ifstream in(path);
  std::string first, second;
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(first, "plain,\"with,comma\",\"with \"\"quote\"\"\",\" padded \"");
  EXPECT_EQ(second, "0.1,2,-1e-300,1e+21");
  EXPECT_EQ(read_csv(path).header, header);
}

TEST(WriteCsv, NonFiniteValuesReadBackWhenAllowed) {
  RowMatrix values(1, 2);
  values << std::numeric_limits<double>::infinity(), std::nan("");
  const std::string path = testing::temp_dir("csv") + "/nonfinite.csv";
  write_csv(path, {"a", "b"}, values);
  EXPECT_THROW(read_csv(path), FileError);
  CsvReadOptions allow;
  allow.allow_non_finite = true;
  const CsvTable t = read_csv(path, allow);
  EXPECT_TRUE(std::isinf(t.values(0, 0)));
  EXPECT_TRUE(std::isnan(t.values(0, 1)));
}

TEST(WriteCsv, ZeroRowsAndBadArguments) {
  const std::string dir = testing::temp_dir("csv");
  write_csv(dir + "/empty.csv", {"a", "b"}, RowMatrix(0, 2));
  EXPECT_EQ(read_csv(dir + "/empty.csv").values.rows(), 0);
  EXPECT_THROW(write_csv(dir + "/x.csv", {"a"}, RowMatrix(1, 2)), std::invalid_argument);
  EXPECT_THROW(write_csv(dir + "/x.csv", {}, RowMatrix(1, 0)), std::invalid_argument);
  EXPECT_THROW(write_csv(dir + "/x.csv", {"a", "a"}, RowMatrix(1, 2)), std::invalid_argument);
  EXPECT_THROW(write_csv(dir + "/x.csv", {"a", ""}, RowMatrix(1, 2)), std::invalid_argument);
  EXPECT_THROW(write_csv(dir + "/x.csv", {"a\nb"}, RowMatrix(1, 1)), std::invalid_argument);
  EXPECT_THROW(write_csv(dir + "/no/such/dir.csv", {"a"}, RowMatrix(1, 1)), FileError);
}

}  // namespace
}  // namespace smoothbeta
