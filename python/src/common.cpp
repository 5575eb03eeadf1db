#include "common.hpp"

#include <string>

namespace smoothbeta::python {

namespace {

// Whether numpy can turn this dtype into float64 without losing what the values mean: booleans,
// integers and floats (not complex numbers, strings, dates or objects).
bool is_real_kind(const py::dtype& dtype) {
  const char kind = dtype.kind();
  return kind == 'b' || kind == 'i' || kind == 'u' || kind == 'f';
}

py::array as_array(const py::handle& value, const char* name) {
  py::array array;
  try {
    array = py::array::ensure(value);
  } catch (py::error_already_set&) {
  }
  if (!array) {
    // Nested lists and other sequences: numpy decides what they hold.
    try {
      array = py::module_::import("numpy").attr("asarray")(value);
    } catch (py::error_already_set& e) {
      throw py::type_error(std::string(name) + " must be an array of real numbers (" + e.what() +
                           ")");
    }
  }
  if (!is_real_kind(array.dtype()))
    throw py::type_error(std::string(name) + " must hold real numbers, not dtype " +
                         std::string(py::str(array.dtype())));
  return array;
}

}  // namespace

Rows rows_arg(const py::handle& value, const char* name, int ndim) {
  py::array array = as_array(value, name);
  const int wanted = ndim < 0 ? 1 : ndim;
  if (array.ndim() != 2 && array.ndim() != wanted)
    throw py::value_error(std::string(name) + " must be a " + std::to_string(wanted) +
                          "-D array, not " + std::to_string(array.ndim()) + "-D");
  Rows rows;
  using Doubles = py::array_t<double, py::array::c_style>;
  rows.borrowed_ =
      py::isinstance<Doubles>(array) && (array.flags() & py::array::c_style) == py::array::c_style;
  if (!rows.borrowed_)
    array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  if (!array) throw py::error_already_set();
  rows.array_ = array;
  rows.data_ = static_cast<const double*>(array.data());
  if (array.ndim() == 2) {
    rows.rows_ = array.shape(0);
    rows.cols_ = array.shape(1);
  } else if (ndim < 0) {
    rows.rows_ = array.shape(0);
    rows.cols_ = 1;
  } else {
    rows.rows_ = 1;
    rows.cols_ = array.shape(0);
  }
  return rows;
}

VectorXd vector_arg(const py::handle& value, const char* name) {
  const py::array array = as_array(value, name);
  if (array.ndim() != 1)
    throw py::value_error(std::string(name) + " must be a 1-D array, not " +
                          std::to_string(array.ndim()) + "-D");
  const auto doubles = py::array_t<double, py::array::forcecast>::ensure(array);
  VectorXd out(doubles.shape(0));
  for (py::ssize_t i = 0; i < doubles.shape(0); ++i) out(i) = doubles.at(i);
  return out;
}

std::function<void(const std::string&)> progress_callback(const py::object& callback) {
  if (callback.is_none()) return {};
  if (!PyCallable_Check(callback.ptr()))
    throw py::type_error("progress must be a callable taking one str, or None");
  // Held in a shared_ptr whose deleter takes the GIL: the function may be copied and dropped
  // by C++ code running without it.
  auto held = std::shared_ptr<py::object>(new py::object(callback), [](py::object* p) {
    py::gil_scoped_acquire acquire;
    delete p;
  });
  return [held](const std::string& line) {
    py::gil_scoped_acquire acquire;
    (*held)(line);
  };
}

}  // namespace smoothbeta::python
