#include "smoothbeta/npy.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "smoothbeta/error.hpp"
#include "test_util.hpp"

namespace smoothbeta {
namespace {

namespace fs = std::filesystem;
using Shape = std::vector<std::size_t>;

// Files are read and written here with the standard library, not with the code under test.
std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// An .npy file built by hand around `dict`: the magic, the version, the header length (2 bytes
// for version 1, 4 otherwise), the dict padded with spaces to `align` bytes and a newline.
std::string npy_bytes(const std::string& dict, const std::string& data, int major = 1,
                      std::size_t align = 64) {
  const std::size_t length_size = major == 1 ? 2 : 4;
  std::string header = dict;
  while ((6 + 2 + length_size + header.size() + 1) % align != 0) header += ' ';
  header += '\n';
  std::string out = std::string("\x93NUMPY", 6) + static_cast<char>(major) + '\0';
  for (std::size_t b = 0; b < length_size; ++b)
    out += static_cast<char>((header.size() >> (8 * b)) & 0xFF);
  return out + header + data;
}

std::string f4_dict(const std::string& shape) {
  return "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape + ", }";
}

// Little-endian float32 bytes of 1.0 and -2.0.
const std::string kOneMinusTwo("\x00\x00\x80\x3F\x00\x00\x00\xC0", 8);

std::vector<float> ramp(std::size_t n) {
  std::vector<float> v(n);
  for (std::size_t i = 0; i < n; ++i) v[i] = 0.25f * static_cast<float>(i) - 3.0f;
  return v;
}

class NpyTest : public ::testing::Test {
 protected:
  std::string file(const std::string& name) const { return dir_ + "/" + name; }
  // read_npy of `bytes` must fail with a FileError that names the file and holds `fragment`.
  void expect_error(const std::string& bytes, const std::string& fragment) const {
    const std::string path = file("bad.npy");
    spit(path, bytes);
    try {
      read_npy(path);
      ADD_FAILURE() << "no error; expected one about: " << fragment;
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), path);
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos)
          << "message: " << e.what() << "\nexpected: " << fragment;
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << "not one line";
    }
  }

  std::string dir_ = testing::temp_dir("npy");
};

// --- round trips ---------------------------------------------------------------------------------

TEST_F(NpyTest, Float32ThreeDimensionalRoundTrip) {
  const Shape shape{3, 4, 5};
  const std::vector<float> values = ramp(60);
  write_npy(file("a.npy"), values.data(), shape);
  const NpyArray a = read_npy(file("a.npy"));
  EXPECT_TRUE(a.is_float32);
  EXPECT_EQ(a.shape, shape);
  ASSERT_EQ(a.values.size(), values.size());
  for (std::size_t i = 0; i < values.size(); ++i) EXPECT_EQ(a.values[i], values[i]) << i;
}

TEST_F(NpyTest, SpecialValuesSurviveBitForBit) {
  const float f_inf = std::numeric_limits<float>::infinity();
  const std::vector<float> f{-0.0f,
                             f_inf,
                             -f_inf,
                             std::numeric_limits<float>::denorm_min(),
                             std::numeric_limits<float>::max(),
                             std::nanf("")};
  write_npy(file("f.npy"), f.data(), {f.size()});
  const NpyArray a = read_npy(file("f.npy"));
  for (std::size_t i = 0; i + 1 < f.size(); ++i) EXPECT_EQ(a.values[i], f[i]) << i;
  EXPECT_TRUE(std::signbit(a.values[0]));
  EXPECT_TRUE(std::isnan(a.values.back()));

  // Doubles that no float holds: a float64 file must keep every bit.
  const std::vector<double> d{0.1, 1e300, -1e-310, 1.0 / 3.0, -0.0};
  write_npy(file("d.npy"), d.data(), {d.size()});
  const NpyArray b = read_npy(file("d.npy"));
  EXPECT_FALSE(b.is_float32);
  EXPECT_EQ(b.shape, Shape{d.size()});
  EXPECT_EQ(b.values, d);
  EXPECT_TRUE(std::signbit(b.values.back()));
}

TEST_F(NpyTest, OneDimensionalAndScalarShapes) {
  const std::vector<double> d{1.5, 2.5, 3.5};
  write_npy(file("v.npy"), d.data(), {3});
  EXPECT_NE(slurp(file("v.npy")).find("'shape': (3,), "), std::string::npos);
  EXPECT_EQ(read_npy(file("v.npy")).shape, Shape{3});

  const double scalar = 7.0;  // shape (): one value, the empty product
  write_npy(file("s.npy"), &scalar, {});
  EXPECT_NE(slurp(file("s.npy")).find("'shape': (), "), std::string::npos);
  const NpyArray s = read_npy(file("s.npy"));
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(s.values, std::vector<double>{7.0});
}

TEST_F(NpyTest, EmptyArraysHaveOnlyAPreamble) {
  for (const Shape& shape : {Shape{0}, Shape{2, 0, 3}, Shape{0, 151}}) {
    write_npy(file("e.npy"), static_cast<const float*>(nullptr), shape);
    EXPECT_EQ(fs::file_size(file("e.npy")) % 64, 0u);
    const NpyArray a = read_npy(file("e.npy"));
    EXPECT_EQ(a.shape, shape);
    EXPECT_TRUE(a.values.empty());
  }
}

// --- the bytes
// ------------------------------------------------------------------------------------

TEST_F(NpyTest, ExactBytesOfATinyFile) {
  const std::vector<float> f{1.0f, -2.0f};
  write_npy(file("f.npy"), f.data(), {2});
  // 10 bytes of preamble + 57 of dict + 60 spaces + '\n' = 128; 118 = 0x76 = 'v'.
  const std::string expected = std::string("\x93NUMPY\x01\x00\x76\x00", 10) +
                               "{'descr': '<f4', 'fortran_order': False, 'shape': (2,), }" +
                               std::string(60, ' ') + "\n" + kOneMinusTwo;
  EXPECT_EQ(slurp(file("f.npy")), expected);

  const double one = 1.0;
  write_npy(file("d.npy"), &one, {1, 1});
  const std::string expected_d = std::string("\x93NUMPY\x01\x00\x76\x00", 10) +
                                 "{'descr': '<f8', 'fortran_order': False, 'shape': (1, 1), }" +
                                 std::string(58, ' ') + "\n" +
                                 std::string("\x00\x00\x00\x00\x00\x00\xF0\x3F", 8);
  EXPECT_EQ(slurp(file("d.npy")), expected_d);
}

TEST_F(NpyTest, DataStartOnA64ByteBoundary) {
  // Shapes whose text has every length mod 64 nearby, so that the padding takes all values.
  for (std::size_t n = 1; n < 100000000000; n = n * 10 + 7) {
    for (const Shape& shape : {Shape{0, n}, Shape{n, 0, 151}, Shape{0, n, n, n}}) {
      write_npy(file("p.npy"), static_cast<const double*>(nullptr), shape);
      const std::string bytes = slurp(file("p.npy"));
      ASSERT_EQ(bytes.size() % 64, 0u);
      const std::size_t header_size =
          static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
      EXPECT_EQ(10 + header_size, bytes.size());
      EXPECT_EQ(bytes.back(), '\n');
      const char before = bytes[bytes.size() - 2];  // padding, or none needed
      EXPECT_TRUE(before == ' ' || before == '}') << before;
    }
  }
}

// --- writing errors ----------------------------------------------------------------------------

TEST_F(NpyTest, WriteRejectsMissingValuesAndOverflowingShapes) {
  const std::size_t huge = std::numeric_limits<std::size_t>::max();
  EXPECT_THROW(write_npy(file("w.npy"), static_cast<const float*>(nullptr), {2, 3}),
               std::invalid_argument);
  const float one = 1.0f;
  EXPECT_THROW(write_npy(file("w.npy"), &one, {huge / 2, 3}), std::invalid_argument);
  EXPECT_THROW(write_npy(file("w.npy"), &one, {huge / 4 + 1}), std::invalid_argument);  // bytes
  EXPECT_FALSE(fs::exists(file("w.npy")));
}

TEST_F(NpyTest, WriteFailuresAreFileErrorsAndLeaveNothing) {
  const float one = 1.0f;
  EXPECT_THROW(write_npy(file("no/such/folder.npy"), &one, {1}), FileError);
  EXPECT_THROW(write_npy(dir_, &one, {1}), FileError);  // a folder
  spit(file("keep.npy"), "precious");
  EXPECT_THROW(write_npy(file("keep.npy"), static_cast<const float*>(nullptr), {1}),
               std::invalid_argument);
  EXPECT_EQ(slurp(file("keep.npy")), "precious");
}

// --- reading what other writers write ----------------------------------------------------------

TEST_F(NpyTest, ReadsHeadersInOtherSpellings) {
  const std::vector<std::string> dicts{
      // numpy >= 1.23: spaces after '}' so the first dimension can grow in place
      f4_dict("(2,)") + std::string(20, ' '),
      "{'shape': (2,), 'fortran_order': False, 'descr': '<f4'}",  // any order, no final comma
      "{\"descr\": \"<f4\", \"fortran_order\": False, \"shape\": (2,)}",  // double quotes
      "{ 'descr' : '<f4' ,'fortran_order':False,'shape':( 2 , ) , }",
  };
  for (const std::string& dict : dicts) {
    spit(file("o.npy"), npy_bytes(dict, kOneMinusTwo));
    const NpyArray a = read_npy(file("o.npy"));
    EXPECT_EQ(a.shape, Shape{2}) << dict;
    EXPECT_EQ(a.values, (std::vector<double>{1.0, -2.0})) << dict;
  }
  // (2, 1,): a trailing comma after several dimensions is still a tuple.
  spit(file("t.npy"), npy_bytes(f4_dict("(2, 1,)"), kOneMinusTwo));
  EXPECT_EQ(read_npy(file("t.npy")).shape, (Shape{2, 1}));
}

TEST_F(NpyTest, ReadsOtherVersionsAndAlignments) {
  for (const int major : {2, 3}) {
    spit(file("v.npy"), npy_bytes(f4_dict("(2,)"), kOneMinusTwo, major));
    EXPECT_EQ(read_npy(file("v.npy")).values, (std::vector<double>{1.0, -2.0})) << major;
  }
  // numpy before 1.9 aligned the data to 16 bytes only.
  spit(file("16.npy"), npy_bytes(f4_dict("(2,)"), kOneMinusTwo, 1, 16));
  EXPECT_EQ(read_npy(file("16.npy")).shape, Shape{2});
}

// --- reading errors -----------------------------------------------------------------------------

TEST_F(NpyTest, MissingEmptyAndForeignFiles) {
  expect_error("", "not an .npy file");
  expect_error("a,b\n1,2\n", "not an .npy file");
  expect_error(std::string("\x93NUMP", 5), "not an .npy file");
  EXPECT_THROW(read_npy(file("missing.npy")), FileError);
  try {
    read_npy(file("missing.npy"));
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos) << e.what();
  }
}

TEST_F(NpyTest, TruncatedPreambles) {
  const std::string good = npy_bytes(f4_dict("(2,)"), kOneMinusTwo);
  expect_error(good.substr(0, 7), "ends inside the version");
  expect_error(good.substr(0, 9), "ends inside the header length");
  expect_error(good.substr(0, 60), "the header should have 118 bytes");
  expect_error(npy_bytes(f4_dict("(2,)"), "", 2).substr(0, 11), "ends inside the header length");
}

TEST_F(NpyTest, UnsupportedVersions) {
  for (const auto& [major, minor] :
       {std::pair{0, 0}, std::pair{1, 1}, std::pair{4, 0}, std::pair{255, 255}}) {
    std::string bytes = npy_bytes(f4_dict("(2,)"), kOneMinusTwo);
    bytes[6] = static_cast<char>(major);
    bytes[7] = static_cast<char>(minor);
    expect_error(bytes, "unsupported .npy format version " + std::to_string(major) + "." +
                            std::to_string(minor));
  }
}

TEST_F(NpyTest, UnsupportedDtypesAndOrder) {
  for (const std::string descr : {">f4", ">f8", "<i4", "|b1", "<f2", "f4", "<c8", ""}) {
    expect_error(npy_bytes("{'descr': '" + descr + "', 'fortran_order': False, 'shape': (2,), }",
                           kOneMinusTwo),
                 "unsupported dtype '" + descr + "'");
  }
  expect_error(npy_bytes("{'descr': '<f4', 'fortran_order': True, 'shape': (2,), }", kOneMinusTwo),
               "Fortran-ordered");
}

TEST_F(NpyTest, MalformedHeaders) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"['descr', '<f4']", "expected the header to start with '{'"},
      {"{'descr': '<f4', 'shape': (2,), }", "no 'fortran_order' key"},
      {"{'descr': '<f4', 'fortran_order': False}", "no 'shape' key"},
      {"{}", "no 'descr' key"},
      {f4_dict("(2,)").substr(0, 55) + "'extra': 1, }", "unexpected key 'extra'"},
      {"{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, 'shape': (2,)}",
       "the key 'descr' appears twice"},
      {f4_dict("(2)"), "a 1-D shape is written (n,)"},
      {f4_dict("2,"), "expected a shape tuple"},
      {f4_dict("(-2,)"), "expected a non-negative integer"},
      {f4_dict("(1.5,)"), "expected ',' after the single dimension"},
      {f4_dict("(02,)"), "leading zeros"},
      {f4_dict("(2, 1 3)"), "',' or ')' in the shape"},
      {f4_dict("(99999999999999999999999,)"), "too large"},
      {"{'descr': '<f4', 'fortran_order': 0, 'shape': (2,)}", "expected True or False"},
      {"{'descr': <f4, 'fortran_order': False, 'shape': (2,)}", "expected a quoted string"},
      {"{'descr: '<f4', 'fortran_order': False, 'shape': (2,)}", "expected ':' after the key"},
      {"{'descr': '<f4\\x', 'fortran_order': False, 'shape': (2,)}", "escape sequences"},
      {"{'descr': '<f4' 'fortran_order': False, 'shape': (2,)}", "',' or '}' after the value"},
      {f4_dict("(2,)") + " junk", "unexpected text after the closing '}'"},
      {"{'descr", "unterminated string"},
  };
  for (const auto& [dict, fragment] : cases) {
    SCOPED_TRACE(dict);
    expect_error(npy_bytes(dict, kOneMinusTwo), fragment);
  }
  // The header must end in a newline (the hand-made padding would add one: build it directly).
  expect_error(std::string("\x93NUMPY\x01\x00\x06\x00", 10) + "{}    ",
               "does not end with a newline");
  // Binary junk in the header is shown printable (error.hpp: line breaks as spaces, other
  // control bytes as \xNN), so the message stays one line.
  expect_error(npy_bytes("{\n\x01\x02", ""), "(header: { \\x01\\x02");
  expect_error(npy_bytes("{'de\nscr': '<f4'}", ""), "unexpected key 'de scr'");
  expect_error(npy_bytes("{'descr': '<\nf4', 'fortran_order': False, 'shape': ()}", ""),
               "unsupported dtype '< f4'");
}

TEST_F(NpyTest, DataSizeMustMatchTheShape) {
  expect_error(npy_bytes(f4_dict("(3,)"), kOneMinusTwo),
               "truncated: the shape (3,) of <f4 needs 12 bytes of data, the file has 8");
  expect_error(npy_bytes(f4_dict("(1,)"), kOneMinusTwo), "too long: the shape (1,) of <f4");
  expect_error(npy_bytes(f4_dict("(0,)"), kOneMinusTwo), "too long");
  expect_error(npy_bytes(f4_dict("(2,)"), kOneMinusTwo.substr(0, 7)), "truncated");
  // A shape that claims terabytes: an error about the size, not an attempt to allocate them.
  expect_error(npy_bytes(f4_dict("(1000000, 1000000, 1000000)"), kOneMinusTwo),
               "needs 4000000000000000000 bytes");
  expect_error(npy_bytes(f4_dict("(4294967296, 4294967296, 4)"), kOneMinusTwo),
               "is too large for this machine");
}

// --- numpy itself -------------------------------------------------------------------------------

constexpr const char* kPython = "/usr/bin/python3";

bool have_numpy() {
  return std::system((std::string(kPython) + " -c 'import numpy' >/dev/null 2>&1").c_str()) == 0;
}

// Runs `script` with /usr/bin/python3, the folder as its argument; true if it exits with 0.
bool run_python(const std::string& dir, const std::string& script) {
  const std::string path = dir + "/check.py";
  spit(path, script);
  return std::system((std::string(kPython) + " " + path + " " + dir).c_str()) == 0;
}

TEST_F(NpyTest, NumpyLoadsOurFiles) {
  if (!have_numpy()) GTEST_SKIP() << kPython << " cannot import numpy";
  const std::vector<float> f = ramp(2 * 3 * 151);
  write_npy(file("f.npy"), f.data(), {2, 3, 151});
  const std::vector<double> d{0.1, -1e300, 2.5};
  write_npy(file("d.npy"), d.data(), {3});
  write_npy(file("e.npy"), static_cast<const float*>(nullptr), {0, 4});
  EXPECT_TRUE(run_python(dir_, R"(
import sys
import numpy as np
d = sys.argv[1]
f = np.load(d + "/f.npy")
assert f.shape == (2, 3, 151) and f.dtype == np.float32, (f.shape, f.dtype)
assert f[0, 0, 0] == -3.0 and f[0, 0, 1] == -2.75 and f[1, 2, 150] == 0.25 * 905 - 3
assert np.load(d + "/f.npy", mmap_mode="r").offset % 64 == 0
v = np.load(d + "/d.npy")
assert v.shape == (3,) and v.dtype == np.float64 and list(v) == [0.1, -1e300, 2.5], v
e = np.load(d + "/e.npy")
assert e.shape == (0, 4) and e.dtype == np.float32, e.shape
)"));
}

TEST_F(NpyTest, WeLoadNumpysFiles) {
  if (!have_numpy()) GTEST_SKIP() << kPython << " cannot import numpy";
  ASSERT_TRUE(run_python(dir_, R"(
import sys
import numpy as np
d = sys.argv[1]
np.save(d + "/f.npy", np.arange(24, dtype=np.float32).reshape(2, 3, 4) / 8)
np.save(d + "/d.npy", np.array([0.1, -0.0, 1e-310]))
np.save(d + "/s.npy", np.float64(4.5))
np.save(d + "/e.npy", np.zeros((0, 3), dtype=np.float32))
with open(d + "/v2.npy", "wb") as out:
    np.lib.format.write_array(out, np.array([1.0, -2.0], dtype=np.float32), version=(2, 0))
np.save(d + "/fortran.npy", np.asfortranarray(np.ones((2, 3))))
np.save(d + "/int.npy", np.arange(3))
)"));
  const NpyArray f = read_npy(file("f.npy"));
  EXPECT_TRUE(f.is_float32);
  EXPECT_EQ(f.shape, (Shape{2, 3, 4}));
  for (std::size_t i = 0; i < 24; ++i) EXPECT_EQ(f.values[i], static_cast<double>(i) / 8) << i;
  EXPECT_EQ(read_npy(file("d.npy")).values, (std::vector<double>{0.1, -0.0, 1e-310}));
  const NpyArray s = read_npy(file("s.npy"));
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(s.values, std::vector<double>{4.5});
  EXPECT_EQ(read_npy(file("e.npy")).shape, (Shape{0, 3}));
  EXPECT_EQ(read_npy(file("v2.npy")).values, (std::vector<double>{1.0, -2.0}));
  EXPECT_THROW(read_npy(file("fortran.npy")), FileError);
  EXPECT_THROW(read_npy(file("int.npy")), FileError);
}

}  // namespace
}  // namespace smoothbeta
