// What every binding file of the compiled module smoothbeta._core shares: numpy arrays in
// without copies, long calls without the GIL and with Ctrl-C, Python callbacks for progress.
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <string>
#include <utility>

#include "smoothbeta/interrupt.hpp"
#include "smoothbeta/kernel.hpp"

namespace smoothbeta::python {

namespace py = pybind11;

// An argument that numpy makes an array of (an ndarray, a list, a scalar): what rows_arg and
// vector_arg take. Its own type only so that signatures, help() and the .pyi stubs say
// numpy.typing.ArrayLike rather than object.
struct ArrayLike {
  py::object value;
  operator const py::object&() const noexcept { return value; }
};

}  // namespace smoothbeta::python

namespace pybind11::detail {
template <>
struct type_caster<smoothbeta::python::ArrayLike> {
  PYBIND11_TYPE_CASTER(smoothbeta::python::ArrayLike, const_name("numpy.typing.ArrayLike"));
  bool load(handle src, bool) {
    if (!src) return false;
    value.value = reinterpret_borrow<object>(src);
    return true;
  }
  static handle cast(const smoothbeta::python::ArrayLike& a, return_value_policy, handle) {
    return a.value.inc_ref();
  }
};
}  // namespace pybind11::detail

namespace smoothbeta::python {

// A numpy array seen as an Eigen matrix of doubles. A C-contiguous float64 array (read-only
// ones too) is mapped where it lies; anything else of real numbers (other dtypes, Fortran order,
// strides, nested lists) is converted once, into an array this object keeps alive. The map is
// valid while this object lives.
class Rows {
 public:
  Eigen::Map<const RowMatrix> view() const { return {data_, rows_, cols_}; }
  Index rows() const noexcept { return rows_; }
  Index cols() const noexcept { return cols_; }
  // Whether the numbers are those of the caller's own array (no conversion happened).
  bool borrowed() const noexcept { return borrowed_; }

 private:
  friend Rows rows_arg(const py::handle&, const char*, int);
  py::array array_;
  const double* data_ = nullptr;
  Index rows_ = 0, cols_ = 0;
  bool borrowed_ = false;
};

// `value` as rows of numbers: 2-D (ndim 2), or with ndim 1 a single row (ndim = 1) or a column
// (ndim = -1: a 1-D array of n values is n rows of one column, as for counts). TypeError
// naming `name` for non-numbers, ValueError for another number of dimensions.
Rows rows_arg(const py::handle& value, const char* name, int ndim = 2);

// A 1-D array of doubles (copied into Eigen; for the short vectors of options and points).
VectorXd vector_arg(const py::handle& value, const char* name);

// Runs `body` with the GIL released, with interrupt.hpp's check installed: every poll takes the
// GIL back for a moment and runs Python's signal handlers (PyErr_CheckSignals), so that Ctrl-C
// (or any signal whose handler raises) stops the computation at its next poll, within
// kInterruptPollSeconds plus one unit of work; the exception the handler raised (normally
// KeyboardInterrupt) is then raised from here. Must be called with the GIL held.
template <class Body>
auto interruptible(Body&& body) -> decltype(body()) {
  std::optional<py::error_already_set> raised;
  const auto check = [&raised]() {
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() == 0) return false;
    raised.emplace();  // takes the exception the handler set
    return true;
  };
  try {
    py::gil_scoped_release release;
    InterruptScope scope(check);
    return body();
  } catch (const Interrupted&) {
    if (raised) throw std::move(*raised);
    throw;
  }
}

// A Python callable (or None) as a function of one line of progress text, called with the GIL
// taken for the call. An exception from the callable passes through the C++ caller as
// py::error_already_set and is raised again in Python.
std::function<void(const std::string&)> progress_callback(const py::object& callback);

// The binding files, one per public header, in the order module.cpp calls them (a type is
// registered before the functions that name it in their signatures).
void bind_error(py::module_& m);
void bind_beta(py::module_& m);
void bind_kernel(py::module_& m);
void bind_model(py::module_& m);
void bind_loo_loss(py::module_& m);
void bind_bandwidth(py::module_& m);
void bind_model_file(py::module_& m);
void bind_acquisition(py::module_& m);
void bind_active(py::module_& m);
void bind_control(py::module_& m);
void bind_store(py::module_& m);
void bind_learner(py::module_& m);
void bind_session(py::module_& m);
void bind_vision(py::module_& m);  // vision/*.hpp (bind_vision_*.cpp)
void bind_sim(py::module_& m);     // sim/*.hpp (bind_sim_*.cpp), when built with the world
void bind_experiments(py::module_& m);

}  // namespace smoothbeta::python
