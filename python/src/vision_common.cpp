// numpy <-> cv::Mat for the vision and simulation bindings (vision_common.hpp).
#include "vision_common.hpp"

#include <climits>
#include <cstdint>
#include <sstream>
#include <string>

namespace smoothbeta::python {

namespace {

std::string shape_text(const py::array& a) {
  std::ostringstream out;
  out << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) out << (i ? ", " : "") << a.shape(i);
  out << (a.ndim() == 1 ? ",)" : ")");
  return out.str();
}

std::string dtype_text(const py::array& a) { return py::str(a.dtype()); }

py::array as_array(const py::handle& value, const char* name) {
  py::array array;
  if (py::isinstance<py::array>(value)) return py::reinterpret_borrow<py::array>(value);
  try {
    array = py::module_::import("numpy").attr("asarray")(value);
  } catch (py::error_already_set& e) {
    throw py::type_error(std::string(name) + " must be a numpy array (" + e.what() + ")");
  }
  return array;
}

// Whether cv::Mat can take the array as it lies, as `rows` x `cols` pixels of `channels` values
// with these strides (bytes): each row's values contiguous (only the step from one row to the
// next may be larger), positive strides, aligned for the element type. The stride of an axis of
// length 1 does not matter.
bool layout_fits(const py::array& a, py::ssize_t rows, py::ssize_t cols, py::ssize_t channels,
                 py::ssize_t row_stride, py::ssize_t col_stride, py::ssize_t channel_stride) {
  const py::ssize_t item = a.itemsize();
  if (reinterpret_cast<std::uintptr_t>(a.data()) % item != 0) return false;
  if (channels > 1 && channel_stride != item) return false;
  if (cols > 1 && col_stride != item * channels) return false;
  return rows == 1 || (row_stride >= cols * channels * item && row_stride % item == 0);
}

// The step cv::Mat is given: the array's row stride, or for a single row the row's bytes.
std::size_t row_step(const py::array& a, int rows, int cols, int channels, py::ssize_t stride) {
  return rows == 1 ? static_cast<std::size_t>(cols) * channels * a.itemsize()
                   : static_cast<std::size_t>(stride);
}

// The array's int sizes, or ValueError (OpenCV's sizes are ints).
int int_size(py::ssize_t n, const char* name) {
  if (n > INT_MAX)
    throw py::value_error(std::string(name) + " is too large for OpenCV (" + std::to_string(n) +
                          " > " + std::to_string(INT_MAX) + " along an axis)");
  return static_cast<int>(n);
}

// cv::Mat takes a non-const pointer; the bindings never write through an input image (only
// FeatureScaler.apply writes, into an array checked to be writable).
cv::Mat wrap(const py::array& a, int rows, int cols, int type, py::ssize_t row_stride) {
  return cv::Mat(rows, cols, type, const_cast<void*>(a.data()),
                 row_step(a, rows, cols, CV_MAT_CN(type), row_stride));
}

// The OpenCV depth of a dtype OpenCV reads as it lies, or -1 (byte-swapped ones included).
int cv_depth(const py::dtype& dtype) {
  if (!dtype.attr("isnative").cast<bool>()) return -1;
  const char kind = dtype.kind();
  const auto size = dtype.itemsize();
  if (kind == 'u' && size == 1) return CV_8U;
  if (kind == 'i' && size == 1) return CV_8S;
  if (kind == 'u' && size == 2) return CV_16U;
  if (kind == 'i' && size == 2) return CV_16S;
  if (kind == 'i' && size == 4) return CV_32S;
  if (kind == 'f' && size == 4) return CV_32F;
  if (kind == 'f' && size == 8) return CV_64F;
  return -1;
}

py::dtype numpy_dtype(int depth) {
  switch (depth) {
    case CV_8U:
      return py::dtype::of<std::uint8_t>();
    case CV_8S:
      return py::dtype::of<std::int8_t>();
    case CV_16U:
      return py::dtype::of<std::uint16_t>();
    case CV_16S:
      return py::dtype::of<std::int16_t>();
    case CV_32S:
      return py::dtype::of<std::int32_t>();
    case CV_32F:
      return py::dtype::of<float>();
    case CV_64F:
      return py::dtype::of<double>();
    default:
      throw std::logic_error("mat_to_array: OpenCV depth " + std::to_string(depth));
  }
}

}  // namespace

Image image_arg(const py::handle& value, const char* name) {
  if (value.is_none()) throw py::type_error(std::string(name) + " must be an image, not None");
  py::array a = as_array(value, name);
  const std::string what =
      std::string(name) + " (shape " + shape_text(a) + ", dtype " + dtype_text(a) + ")";
  Image image;
  if (a.ndim() == 3) {
    if (a.shape(2) != 3)
      throw py::value_error(what +
                            " must be H x W x 3 (8-bit B, G, R) or H x W (float32 "
                            "saturation); it has " +
                            std::to_string(a.shape(2)) + " channels" +
                            (a.shape(2) == 4 ? " (drop the alpha channel)" : ""));
    if (cv_depth(a.dtype()) != CV_8U)
      throw py::type_error(what +
                           ": a colour image must be uint8 with channels B, G, R in "
                           "0..255 (from floats in [0, 1]: (x * 255).round()"
                           ".astype(numpy.uint8))");
  } else if (a.ndim() == 2) {
    if (a.dtype().kind() != 'f')
      throw py::type_error(what +
                           ": a 2-D image is a saturation image of floats in [0, 1] "
                           "(float32); give a colour image as H x W x 3 uint8 (B, G, R)");
  } else {
    throw py::value_error(what +
                          " must be H x W x 3 (8-bit B, G, R) or H x W (float32 "
                          "saturation), not " +
                          std::to_string(a.ndim()) + "-D");
  }
  if (a.shape(0) == 0 || a.shape(1) == 0) throw py::value_error(what + " is empty");
  const int rows = int_size(a.shape(0), name), cols = int_size(a.shape(1), name);
  const bool colour = a.ndim() == 3;
  const bool as_is = colour || cv_depth(a.dtype()) == CV_32F;  // no conversion of the values
  image.borrowed_ = as_is && layout_fits(a, rows, cols, colour ? 3 : 1, a.strides(0), a.strides(1),
                                         colour ? a.strides(2) : a.itemsize());
  if (!image.borrowed_) {
    // Copied (and for other float dtypes converted to float32) once, into C order.
    if (colour)
      a = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
    else
      a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!a) throw py::error_already_set();
  }
  image.array_ = a;
  image.mat_ = wrap(a, rows, cols, colour ? CV_8UC3 : CV_32FC1, a.strides(0));
  return image;
}

Image depth_arg(const py::handle& value, const char* name, int rows, int cols) {
  if (value.is_none()) throw py::type_error(std::string(name) + " must be a depth image, not None");
  py::array a = as_array(value, name);
  const std::string what =
      std::string(name) + " (shape " + shape_text(a) + ", dtype " + dtype_text(a) + ")";
  if (a.ndim() != 2)
    throw py::value_error(what + " must be H x W (one depth value per pixel), not " +
                          std::to_string(a.ndim()) + "-D");
  if (a.dtype().kind() != 'f')
    throw py::type_error(what + " must hold floats (float32, NaN where missing), not " +
                         dtype_text(a));
  if (a.shape(0) == 0 || a.shape(1) == 0) throw py::value_error(what + " is empty");
  const int r = int_size(a.shape(0), name), c = int_size(a.shape(1), name);
  if (rows >= 0 && (r != rows || c != cols))
    throw py::value_error(what + " must have the image's shape (" + std::to_string(rows) + ", " +
                          std::to_string(cols) + ")");
  Image image;
  image.borrowed_ = cv_depth(a.dtype()) == CV_32F &&
                    layout_fits(a, r, c, 1, a.strides(0), a.strides(1), a.itemsize());
  if (!image.borrowed_) {
    a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!a) throw py::error_already_set();
  }
  image.array_ = a;
  image.mat_ = wrap(a, r, c, CV_32FC1, a.strides(0));
  return image;
}

FeatureImage features_arg(const py::handle& value, const char* name, bool writable) {
  py::array a = as_array(value, name);
  const std::string what =
      std::string(name) + " (shape " + shape_text(a) + ", dtype " + dtype_text(a) + ")";
  if (a.ndim() != 3 && a.ndim() != 2)
    throw py::value_error(what + " must be H x W x n (feature images) or N x n, not " +
                          std::to_string(a.ndim()) + "-D");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    throw py::type_error(what + " must hold real numbers");
  const py::ssize_t n = a.shape(a.ndim() - 1);
  if (n < 1 || n > CV_CN_MAX)
    throw py::value_error(what + ": OpenCV takes 1 to " + std::to_string(CV_CN_MAX) +
                          " channels, not " + std::to_string(n));
  const int rows = int_size(a.shape(0), name);
  const int cols = a.ndim() == 3 ? int_size(a.shape(1), name) : 1;
  if (rows == 0 || cols == 0) throw py::value_error(what + " is empty");
  // N x n: N pixels of one column, whose column stride is never used.
  const py::ssize_t item = a.itemsize();
  const auto fits = [&](const py::array& b) {
    return cv_depth(b.dtype()) == CV_32F &&
           layout_fits(b, rows, cols, n, b.strides(0), b.ndim() == 3 ? b.strides(1) : n * item,
                       b.strides(b.ndim() - 1));
  };
  if (writable) {
    if (cv_depth(a.dtype()) != CV_32F)
      throw py::type_error(what + " must be float32 (native byte order): it is changed in place");
    if (!fits(a))
      throw py::value_error(what +
                            ": changed in place, so each row's values must lie "
                            "contiguously (numpy.ascontiguousarray first)");
    if (!a.writeable()) throw py::value_error(what + " is read-only: it is changed in place");
  } else if (!fits(a)) {
    a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(a);
    if (!a) throw py::error_already_set();
  }
  FeatureImage f;
  f.array_ = a;
  f.mat_ = wrap(a, rows, cols, CV_32FC(static_cast<int>(n)), a.strides(0));
  return f;
}

py::object mat_to_array(cv::Mat mat, bool writable, bool empty_is_none, bool channel_axis) {
  if (mat.empty() && empty_is_none) return py::none();
  if (mat.dims > 2) throw std::logic_error("mat_to_array: a matrix of more than 2 dimensions");
  const int channels = mat.channels();
  const py::dtype dtype = numpy_dtype(mat.depth());
  std::vector<py::ssize_t> shape{mat.rows, mat.cols};
  std::vector<py::ssize_t> strides{static_cast<py::ssize_t>(mat.step[0]),
                                   static_cast<py::ssize_t>(mat.elemSize())};
  if (channels > 1 || channel_axis) {
    shape.push_back(channels);
    strides.push_back(static_cast<py::ssize_t>(mat.elemSize1()));
  }
  void* data = mat.data;
  // The capsule owns a header of the matrix, and so a reference to its data.
  py::capsule owner(new cv::Mat(std::move(mat)), [](void* p) { delete static_cast<cv::Mat*>(p); });
  py::array array(dtype, shape, strides, data, owner);
  if (!writable) array.attr("setflags")(py::arg("write") = false);
  return std::move(array);
}

cv::Rect roi_arg(const py::handle& value) {
  if (value.is_none()) return {};
  std::vector<long long> v;
  try {
    v = value.cast<std::vector<long long>>();
  } catch (const py::cast_error&) {
    throw py::type_error("roi must be None or (x, y, width, height), four integers");
  }
  if (v.size() != 4)
    throw py::value_error("roi must be (x, y, width, height), not " + std::to_string(v.size()) +
                          " numbers");
  for (long long x : v)
    if (x < 0 || x > INT_MAX)
      throw py::value_error("roi: (x, y, width, height) must be integers from 0 to " +
                            std::to_string(INT_MAX));
  if (v[2] == 0 || v[3] == 0)
    throw py::value_error("roi: width and height must be >= 1 (None: the whole image)");
  return {static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]),
          static_cast<int>(v[3])};
}

py::object roi_value(const cv::Rect& roi) {
  if (roi.area() == 0) return py::none();
  return py::make_tuple(roi.x, roi.y, roi.width, roi.height);
}

vision::Pixel pixel_arg(const py::handle& value, const char* name) {
  if (py::isinstance<vision::Pixel>(value)) return value.cast<vision::Pixel>();
  std::vector<long long> v;
  try {
    v = value.cast<std::vector<long long>>();
  } catch (const py::cast_error&) {
    v.clear();
  }
  if (v.size() != 2)
    throw py::type_error(std::string(name) + " must be a Pixel or (row, col), two integers");
  for (long long x : v)
    if (x < INT_MIN || x > INT_MAX)
      throw py::value_error(std::string(name) + ": row and col must fit in an int");
  return {static_cast<int>(v[0]), static_cast<int>(v[1])};
}

SafeProgress::SafeProgress(const py::object& callback) : state_(std::make_shared<State>()) {
  if (callback.is_none()) return;
  if (!PyCallable_Check(callback.ptr()))
    throw py::type_error("progress must be a callable, or None");
  state_->callback = std::make_unique<py::object>(callback);
}

SafeProgress::State::~State() {
  py::gil_scoped_acquire acquire;
  callback.reset();
  raised.reset();
}

void SafeProgress::rethrow() const {
  std::lock_guard<std::mutex> lock(state_->mutex);
  if (state_->raised) {
    py::error_already_set e = std::move(*state_->raised);
    state_->raised.reset();
    throw e;
  }
  if (state_->raised_text) throw std::runtime_error(*state_->raised_text);
}

void set_public_module(py::module_& submodule, const char* name) {
  const py::str own = submodule.attr("__name__");
  for (const auto& item : submodule.attr("__dict__").cast<py::dict>()) {
    const py::handle value = item.second;
    if (PyType_Check(value.ptr()) && py::str(value.attr("__module__")).equal(own))
      value.attr("__module__") = name;
  }
}

std::string fields_repr(const py::object& self, const char* type_name,
                        std::initializer_list<const char*> fields) {
  std::string out = std::string(type_name) + "(";
  bool first = true;
  for (const char* f : fields) {
    out += (first ? "" : ", ") + std::string(f) + "=" + std::string(py::repr(self.attr(f)));
    first = false;
  }
  return out + ")";
}

}  // namespace smoothbeta::python
