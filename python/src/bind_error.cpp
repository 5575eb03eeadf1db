// error.hpp, limits.hpp and interrupt.hpp: how the library's exceptions reach Python.
//   std::invalid_argument  -> ValueError (pybind11's own rule), the message unchanged
//   smoothbeta::FileError  -> smoothbeta.FileError, a subclass of OSError, with the message and
//                             the attributes path, line and column (0: not applicable)
//   smoothbeta::LimitError -> smoothbeta.LimitError, a subclass of ValueError
//   smoothbeta::Interrupted escaping an interruptible call -> KeyboardInterrupt
#include "common.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/limits.hpp"

namespace smoothbeta::python {

void bind_error(py::module_& m) {
  // Created once and kept for the process's life, as Python's own exception types are.
  static PyObject* file_error =
      PyErr_NewExceptionWithDoc("smoothbeta.FileError",
                                "A file could not be read or written, or is not what it should "
                                "be. An OSError whose message names the file and, where known, "
                                "the line and column; also as the attributes path, line, column "
                                "(0 where not applicable).",
                                PyExc_OSError, nullptr);
  static PyObject* limit_error = PyErr_NewExceptionWithDoc(
      "smoothbeta.LimitError",
      "An input passed one of the size limits (smoothbeta.set_input_limits): a ValueError that "
      "says the size, the limit and how to raise it.",
      PyExc_ValueError, nullptr);
  m.attr("FileError") = py::handle(file_error);
  m.attr("LimitError") = py::handle(limit_error);

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FileError& e) {
      py::object error = py::reinterpret_borrow<py::object>(file_error)(e.what());
      error.attr("path") = e.path();
      error.attr("line") = e.line();
      error.attr("column") = e.column();
      PyErr_SetObject(file_error, error.ptr());
    } catch (const LimitError& e) {
      PyErr_SetString(limit_error, e.what());
    } catch (const Interrupted& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    }
  });

  py::class_<InputLimits>(m, "InputLimits",
                          "Size limits on what the library reads (limits.hpp): files, images.")
      .def(py::init<>())
      .def_readwrite("max_file_bytes", &InputLimits::max_file_bytes)
      .def_readwrite("max_image_pixels", &InputLimits::max_image_pixels)
      .def_readwrite("max_image_bytes", &InputLimits::max_image_bytes)
      .def("__repr__", [](const InputLimits& l) {
        return "InputLimits(max_file_bytes=" + std::to_string(l.max_file_bytes) +
               ", max_image_pixels=" + std::to_string(l.max_image_pixels) +
               ", max_image_bytes=" + std::to_string(l.max_image_bytes) + ")";
      });
  m.def("input_limits", &input_limits, "The limits in force (a copy).");
  m.def("set_input_limits", &set_input_limits, py::arg("limits"),
        "Replaces the limits (not while another thread reads a file or an image).");
}

}  // namespace smoothbeta::python
