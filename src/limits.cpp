#include "smoothbeta/limits.hpp"

#include <cstdio>
#include <stdexcept>

namespace smoothbeta {
namespace {

InputLimits& limits() {
  static InputLimits value;
  return value;
}

}  // namespace

void InputLimits::validate() const {
  if (max_file_bytes == 0) throw std::invalid_argument("InputLimits::max_file_bytes must be > 0");
  if (max_image_pixels == 0)
    throw std::invalid_argument("InputLimits::max_image_pixels must be > 0");
  if (max_image_bytes == 0) throw std::invalid_argument("InputLimits::max_image_bytes must be > 0");
}

const InputLimits& input_limits() { return limits(); }

void set_input_limits(const InputLimits& value) {
  value.validate();
  limits() = value;
}

std::string size_text(std::uint64_t bytes) {
  static const char* const kUnits[] = {"bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024.0 && unit < 6) value /= 1024.0, ++unit;
  if (unit == 0) return std::to_string(bytes) + (bytes == 1 ? " byte" : " bytes");
  char text[64];
  std::snprintf(text, sizeof text, "%.1f %s (%llu bytes)", value, kUnits[unit],
                static_cast<unsigned long long>(bytes));
  return text;
}

}  // namespace smoothbeta
