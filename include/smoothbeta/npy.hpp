// NumPy .npy files (format version 1.0): how per-pixel feature arrays reach Python
// (`numpy.load`). Little-endian float32 or float64, C order.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace smoothbeta {

struct NpyArray {
  std::vector<std::size_t> shape;
  bool is_float32 = true;      // else float64
  std::vector<double> values;  // C order, converted to double
};

// Writes `values` (product of shape entries; an empty shape is a scalar) with the given shape,
// as dtype '<f4' from floats and '<f8' from doubles, in format 1.0 with the data aligned to 64
// bytes as numpy.save does, through write_file_atomic. std::invalid_argument if `values` is
// null while the shape holds values, or if the size overflows.
void write_npy(const std::string& path, const float* values, const std::vector<std::size_t>& shape);
void write_npy(const std::string& path, const double* values,
               const std::vector<std::size_t>& shape);
// The bytes write_npy writes, for a caller that writes several files as one (AtomicFiles).
std::string npy_bytes(const float* values, const std::vector<std::size_t>& shape);
std::string npy_bytes(const double* values, const std::vector<std::size_t>& shape);

// Reads an .npy (format 1.0, 2.0 or 3.0) of dtype '<f4' or '<f8', C order (FileError naming the
// file and the problem for anything else or a damaged file).
NpyArray read_npy(const std::string& path);

}  // namespace smoothbeta
