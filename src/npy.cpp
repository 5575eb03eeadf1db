// The NumPy .npy format (numpy.lib.format), as numpy.save writes and numpy.load reads it:
//   magic          "\x93NUMPY", then the version: two bytes, major and minor
//   header length  uint16 little-endian (version 1.0), uint32 (versions 2.0 and 3.0)
//   header         an ASCII Python dict literal {'descr': '<f4', 'fortran_order': False,
//                  'shape': (H, W, C), }, padded with spaces and ending in '\n'
//   data           the values, raw, in C order
// We write version 1.0, padded so that the data start on a 64-byte boundary (numpy's choice:
// the data can then be memory-mapped with any alignment). We also read 2.0 and 3.0, which
// numpy falls back to when a header outgrows 64 KiB (or, for 3.0, needs UTF-8): they differ
// only in the width of the length field.
//
// Values are converted byte by byte, never dumped from memory, so the files are the same on
// any machine.
#include "smoothbeta/npy.hpp"

#include <charconv>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"

namespace smoothbeta {
namespace {

constexpr std::string_view kMagic{"\x93NUMPY", 6};
constexpr std::size_t kVersionSize = 2;
constexpr std::size_t kAlignment = 64;

// The dtype of each C++ type, and the unsigned integer of the same width its bits go through.
template <typename T>
struct Dtype;
template <>
struct Dtype<float> {
  using Bits = std::uint32_t;
  static constexpr const char* descr = "<f4";
};
template <>
struct Dtype<double> {
  using Bits = std::uint64_t;
  static constexpr const char* descr = "<f8";
};

// Python's repr of a tuple: "()", "(3,)", "(2, 3)".
std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string out = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) out += ", ";
    out += std::to_string(shape[i]);
  }
  if (shape.size() == 1) out += ',';
  return out + ")";
}

// The number of elements, or false if it (or its size in bytes) overflows std::size_t.
bool element_count(const std::vector<std::size_t>& shape, std::size_t item_size,
                   std::size_t& count) {
  count = 1;
  for (const std::size_t extent : shape) {
    if (extent != 0 && count > std::numeric_limits<std::size_t>::max() / extent) return false;
    count *= extent;
  }
  return count <= std::numeric_limits<std::size_t>::max() / item_size;
}

template <typename T>
std::string encode_values(const T* values, const std::vector<std::size_t>& shape) {
  std::size_t count = 0;
  if (!element_count(shape, sizeof(T), count))
    throw std::invalid_argument("write_npy: shape " + shape_text(shape) + " is too large");
  if (count > 0 && values == nullptr)
    throw std::invalid_argument("write_npy: no values for shape " + shape_text(shape));

  std::string header = std::string("{'descr': '") + Dtype<T>::descr +
                       "', 'fortran_order': False, 'shape': " + shape_text(shape) + ", }";
  constexpr std::size_t kLengthSize = 2;  // version 1.0
  const std::size_t unpadded = kMagic.size() + kVersionSize + kLengthSize + header.size() + 1;
  header.append((kAlignment - unpadded % kAlignment) % kAlignment, ' ');
  header += '\n';
  // Only thousands of dimensions could overflow the 16-bit length of version 1.0.
  if (header.size() > 0xFFFF)
    throw std::invalid_argument("write_npy: " + std::to_string(shape.size()) +
                                " dimensions do not fit in an .npy 1.0 header");

  std::string bytes(kMagic);
  bytes += '\x01';  // version 1.0
  bytes += '\x00';
  bytes += static_cast<char>(header.size() & 0xFFu);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  const std::size_t data_start = bytes.size();
  bytes.resize(data_start + count * sizeof(T));
  char* out = bytes.data() + data_start;
  for (std::size_t i = 0; i < count; ++i) {
    typename Dtype<T>::Bits bits = 0;
    std::memcpy(&bits, &values[i], sizeof bits);
    for (std::size_t b = 0; b < sizeof bits; ++b)
      *out++ = static_cast<char>((bits >> (8 * b)) & 0xFFu);
  }
  return bytes;
}

std::uint64_t unsigned_le(std::string_view bytes) {
  std::uint64_t value = 0;
  for (std::size_t b = bytes.size(); b-- > 0;)
    value = (value << 8) | static_cast<unsigned char>(bytes[b]);
  return value;
}

template <typename T>
void read_values(std::string_view data, std::vector<double>& values) {
  using Bits = typename Dtype<T>::Bits;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const Bits bits = static_cast<Bits>(unsigned_le(data.substr(i * sizeof(Bits), sizeof(Bits))));
    T value = 0;
    std::memcpy(&value, &bits, sizeof value);
    values[i] = static_cast<double>(value);
  }
}

// A damaged header may be long binary junk: only its start goes into a message.
constexpr std::size_t kHeaderShown = 120;

struct Header {
  std::string descr;
  bool fortran_order = false;
  std::vector<std::size_t> shape;
};

// A strict parser of the subset of Python literals an .npy header uses: a dict with exactly the
// keys 'descr' (a string), 'fortran_order' (True or False) and 'shape' (a tuple of
// non-negative integers), in any order, with an optional trailing comma. Anything else is an
// error that says where in the header it is, rather than a guess.
class HeaderParser {
 public:
  HeaderParser(std::string_view text, const std::string& path) : text_(text), path_(path) {}

  Header parse() {
    Header header;
    bool seen_descr = false, seen_order = false, seen_shape = false;
    expect('{', "the header to start with '{'");
    while (!accept('}')) {
      const std::size_t key_at = pos_;
      const std::string key = string_literal();
      expect(':', "':' after the key '" + key + "'");
      if (key == "descr") {
        mark_seen(seen_descr, key, key_at);
        header.descr = string_literal();
      } else if (key == "fortran_order") {
        mark_seen(seen_order, key, key_at);
        header.fortran_order = boolean();
      } else if (key == "shape") {
        mark_seen(seen_shape, key, key_at);
        header.shape = shape_tuple();
      } else {
        fail(key_at, "unexpected key '" + key + "' (the keys are descr, fortran_order, shape)");
      }
      if (!accept(',')) {
        expect('}', "',' or '}' after the value of '" + key + "'");
        break;
      }
    }
    skip_spaces();
    if (pos_ != text_.size()) fail(pos_, "unexpected text after the closing '}'");
    for (const auto& [name, seen] :
         {std::pair{"descr", seen_descr}, std::pair{"fortran_order", seen_order},
          std::pair{"shape", seen_shape}})
      if (!seen) fail(pos_, std::string("no '") + name + "' key");
    return header;
  }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  static bool is_digit(char c) { return c >= '0' && c <= '9'; }

  void skip_spaces() {
    while (pos_ < text_.size() && is_space(text_[pos_])) ++pos_;
  }
  bool accept(char c) {
    skip_spaces();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  void expect(char c, const std::string& what) {
    if (!accept(c)) fail(pos_, "expected " + what);
  }
  void mark_seen(bool& seen, const std::string& key, std::size_t at) {
    if (seen) fail(at, "the key '" + key + "' appears twice");
    seen = true;
  }

  // 'text' or "text"; escapes are never needed in a header, so a backslash is an error.
  std::string string_literal() {
    skip_spaces();
    const std::size_t start = pos_;
    if (pos_ >= text_.size() || (text_[pos_] != '\'' && text_[pos_] != '"'))
      fail(pos_, "expected a quoted string");
    const char quote = text_[pos_++];
    const std::size_t end = text_.find(quote, pos_);
    if (end == std::string_view::npos) fail(start, "unterminated string");
    const std::string_view body = text_.substr(pos_, end - pos_);
    if (body.find('\\') != std::string_view::npos)
      fail(start, "escape sequences are not supported");
    pos_ = end + 1;
    return std::string(body);
  }

  bool boolean() {
    if (take_word("True")) return true;
    if (take_word("False")) return false;
    fail(pos_, "expected True or False");
  }
  bool take_word(std::string_view word) {
    skip_spaces();
    if (text_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }

  std::size_t integer() {
    skip_spaces();
    const std::size_t start = pos_;
    while (pos_ < text_.size() && is_digit(text_[pos_])) ++pos_;
    if (pos_ == start) fail(start, "expected a non-negative integer");
    // Python itself rejects 012; a writer that produces it is broken.
    if (text_[start] == '0' && pos_ - start > 1) fail(start, "an integer with leading zeros");
    std::size_t value = 0;
    const auto result = std::from_chars(text_.data() + start, text_.data() + pos_, value);
    if (result.ec != std::errc()) fail(start, "a dimension too large for this machine");
    return value;
  }

  // "()", "(n,)" or "(n, m, ...)" with an optional trailing comma; "(n)" is not a tuple.
  std::vector<std::size_t> shape_tuple() {
    expect('(', "a shape tuple such as (2, 3)");
    std::vector<std::size_t> shape;
    if (accept(')')) return shape;
    for (;;) {
      shape.push_back(integer());
      if (accept(',')) {
        if (accept(')')) return shape;
      } else if (shape.size() == 1) {
        fail(pos_, "expected ',' after the single dimension: a 1-D shape is written (n,)");
      } else {
        expect(')', "',' or ')' in the shape");
        return shape;
      }
    }
  }

  // The header goes into the message so the user sees what is wrong.
  [[noreturn]] void fail(std::size_t at, const std::string& message) const {
    throw FileError(path_, "malformed .npy header at character " + std::to_string(at + 1) + ": " +
                               message + " (header: " + printable(text_, kHeaderShown) + ")");
  }

  std::string_view text_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

}  // namespace

std::string npy_bytes(const float* values, const std::vector<std::size_t>& shape) {
  return encode_values(values, shape);
}

std::string npy_bytes(const double* values, const std::vector<std::size_t>& shape) {
  return encode_values(values, shape);
}

void write_npy(const std::string& path, const float* values,
               const std::vector<std::size_t>& shape) {
  write_file_atomic(path, npy_bytes(values, shape));
}

void write_npy(const std::string& path, const double* values,
               const std::vector<std::size_t>& shape) {
  write_file_atomic(path, npy_bytes(values, shape));
}

NpyArray read_npy(const std::string& path) {
  const std::string contents = read_file(path);
  const std::string_view bytes(contents);
  if (bytes.substr(0, kMagic.size()) != kMagic)
    throw FileError(path, "not an .npy file (it does not start with \"\\x93NUMPY\")");
  if (bytes.size() < kMagic.size() + kVersionSize)
    throw FileError(path, "truncated .npy file: it ends inside the version");
  const int major = static_cast<unsigned char>(bytes[kMagic.size()]);
  const int minor = static_cast<unsigned char>(bytes[kMagic.size() + 1]);
  if (minor != 0 || major < 1 || major > 3)
    throw FileError(path, "unsupported .npy format version " + std::to_string(major) + "." +
                              std::to_string(minor) + " (1.0, 2.0 and 3.0 are read)");

  const std::size_t length_size = major == 1 ? 2 : 4;
  const std::size_t header_start = kMagic.size() + kVersionSize + length_size;
  if (bytes.size() < header_start)
    throw FileError(path, "truncated .npy file: it ends inside the header length");
  const std::uint64_t header_size =
      unsigned_le(bytes.substr(header_start - length_size, length_size));
  if (header_size > bytes.size() - header_start)
    throw FileError(path, "truncated .npy file: the header should have " +
                              std::to_string(header_size) + " bytes, the file has " +
                              std::to_string(bytes.size() - header_start) + " after the preamble");
  std::string_view text = bytes.substr(header_start, header_size);
  if (text.empty() || text.back() != '\n')
    throw FileError(path, "malformed .npy header: it does not end with a newline");
  text.remove_suffix(1);
  const Header header = HeaderParser(text, path).parse();

  NpyArray array;
  if (header.descr == "<f4") {
    array.is_float32 = true;
  } else if (header.descr == "<f8") {
    array.is_float32 = false;
  } else {
    throw FileError(path, "unsupported dtype '" + printable(header.descr, kHeaderShown) +
                              "': only little-endian float32 ('<f4') and float64 ('<f8') are read");
  }
  if (header.fortran_order)
    throw FileError(path,
                    "Fortran-ordered (column-major) arrays are not supported; save a C-ordered "
                    "one (numpy.ascontiguousarray)");

  // The sizes are checked against the file before anything is allocated for the values.
  const std::size_t item_size = array.is_float32 ? 4 : 8;
  const std::string_view data = bytes.substr(header_start + header_size);
  std::size_t count = 0;
  if (!element_count(header.shape, item_size, count))
    throw FileError(path,
                    "the shape " + shape_text(header.shape) + " is too large for this machine");
  const std::size_t needed = count * item_size;
  if (data.size() != needed)
    throw FileError(path, std::string(data.size() < needed ? "truncated" : "too long") +
                              ": the shape " + shape_text(header.shape) + " of " + header.descr +
                              " needs " + std::to_string(needed) + " bytes of data, the file has " +
                              std::to_string(data.size()));
  array.shape = header.shape;
  array.values.resize(count);
  if (array.is_float32)
    read_values<float>(data, array.values);
  else
    read_values<double>(data, array.values);
  return array;
}

}  // namespace smoothbeta
