// Private to smoothbeta::sim: numbers and vectors written as MJCF attribute text, and the
// checks the options structs share.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace smoothbeta::sim::internal {

// Nine significant digits: a double written and read back differs by less than 1e-8 relative,
// far below any length or mass that matters here, and the text stays readable.
inline std::string num(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.9g", value);
  return text;
}

template <typename Derived>
std::string nums(const Eigen::MatrixBase<Derived>& values) {
  std::string text;
  for (Eigen::Index i = 0; i < values.size(); ++i) {
    if (i > 0) text += ' ';
    text += num(values(i));
  }
  return text;
}

// A colour (std::array in the public options, see docs/ARCHITECTURE.md "ABI"), as the above.
template <std::size_t N>
std::string nums(const std::array<double, N>& values) {
  return nums(Eigen::Map<const Eigen::Matrix<double, static_cast<int>(N), 1>>(values.data()));
}

// `name = value` for error messages.
inline std::string show(const std::string& name, double value) { return name + " = " + num(value); }

inline void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument(message);
}

inline void require_positive(double value, const std::string& name) {
  require(std::isfinite(value) && value > 0, show(name, value) + " must be finite and positive");
}

inline void require_non_negative(double value, const std::string& name) {
  require(std::isfinite(value) && value >= 0,
          show(name, value) + " must be finite and non-negative");
}

template <typename Derived>
void require_finite(const Eigen::MatrixBase<Derived>& values, const std::string& name) {
  require(values.allFinite(), name + " = (" + nums(values) + ") must be finite");
}

// A colour's components, each finite and in [0, 1].
template <std::size_t N>
void require_colour(const std::array<double, N>& rgba, const std::string& name) {
  for (const double c : rgba)
    require(std::isfinite(c) && c >= 0 && c <= 1,
            name + " = (" + nums(rgba) + ") must lie in [0, 1]");
}

}  // namespace smoothbeta::sim::internal
