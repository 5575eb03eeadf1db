// What the vision and simulation binding files share: numpy arrays as cv::Mat images and back,
// regions and pixels, and progress callbacks that may be called from OpenMP's threads.
//
// Images in (image_arg): an H x W x 3 uint8 array in OpenCV's B, G, R channel order (as
// cv::imread gives and vision::FilterBank reads; an RGB array from PIL or matplotlib needs
// image[..., ::-1] first), or an H x W float32 saturation image in [0, 1]. An array whose rows
// each lie contiguously in memory (every C-contiguous one, and crops of them) is viewed where it
// lies, without a copy, read-only arrays included; any other layout is copied once into a
// C-contiguous array that the argument keeps alive. A 2-D array of another float dtype is
// converted once to float32; other dtypes are a TypeError, other shapes a ValueError.
//
// Depth images in (depth_arg): an H x W float32 array, other float dtypes converted once.
//
// Images out (mat_to_array): the cv::Mat itself, held by a capsule that is the numpy array's
// base, so the pixels are never copied and live as long as the array does (a cv::Mat's data is
// reference-counted). A CV_32FC(151) response is H x W x 151 float32.
#pragma once

#include <functional>
#include <memory>
#include <mutex>
#include <opencv2/core.hpp>
#include <optional>
#include <string>

#include "common.hpp"
#include "smoothbeta/vision/dataset.hpp"
#include "smoothbeta/vision/image_pool.hpp"

namespace smoothbeta::python {

// An image argument as a cv::Mat header over numpy's memory, valid while this object lives.
class Image {
 public:
  const cv::Mat& mat() const noexcept { return mat_; }
  // Whether the pixels are the caller's own array's (no copy or conversion happened).
  bool borrowed() const noexcept { return borrowed_; }

 private:
  friend Image image_arg(const py::handle&, const char*);
  friend Image depth_arg(const py::handle&, const char*, int, int);
  py::array array_;  // keeps the memory alive
  cv::Mat mat_;
  bool borrowed_ = false;
};

// `value` as an image, as said at the top. TypeError or ValueError naming `name`.
Image image_arg(const py::handle& value, const char* name = "image");

// A depth image (vision/depth.hpp): an H x W float32 array, one value per pixel (NaN where
// missing), viewed where it lies when its rows are contiguous; other float dtypes and layouts are
// converted once to float32. With rows and cols (>= 0), it must have that shape (the colour
// image's). TypeError for other dtypes, ValueError for other shapes, naming `name`.
Image depth_arg(const py::handle& value, const char* name = "depth", int rows = -1, int cols = -1);

// Feature images (CV_32FC(n), 1 <= n <= 512): an H x W x n float32 array, or N x n (taken as
// N pixels of one column). With `writable`, the array itself must be float32, writable and
// with each row's values contiguous (it is changed in place: a conversion would change a copy);
// otherwise other real dtypes and layouts are converted once.
class FeatureImage {
 public:
  cv::Mat& mat() noexcept { return mat_; }
  const cv::Mat& mat() const noexcept { return mat_; }
  const py::array& array() const noexcept { return array_; }

 private:
  friend FeatureImage features_arg(const py::handle&, const char*, bool);
  py::array array_;
  cv::Mat mat_;
};
FeatureImage features_arg(const py::handle& value, const char* name, bool writable);

// The matrix as a numpy array without a copy (see the top). Several channels become the last
// axis; one channel gives a 2-D array unless `channel_axis` (feature images: H x W x n whatever
// n). `writable` false makes the array read-only (for the matrices an object keeps, which the
// caller should not change behind its back). An empty matrix gives None when `empty_is_none`.
py::object mat_to_array(cv::Mat mat, bool writable = true, bool empty_is_none = false,
                        bool channel_axis = false);

// A region: None (the whole image) or (x, y, width, height) as the command line's --roi.
cv::Rect roi_arg(const py::handle& value);
py::object roi_value(const cv::Rect& roi);  // None for an empty one

// A pixel given as a vision.Pixel or a (row, col) pair of integers.
vision::Pixel pixel_arg(const py::handle& value, const char* name = "pixel");

// smoothbeta.vision.PixelPool: a vision::PixelPool that numpy views of its features share, so
// that a view stays valid after the pool object is gone or reused. A pool passed as `out` or
// `workspace` is written in place only while no view of it lives; otherwise it is given new
// memory, and the views keep the old candidates (they never change under their holder).
struct PoolHandle {
  std::shared_ptr<vision::PixelPool> pool = std::make_shared<vision::PixelPool>();
  // The pool to write into: this one's, or a new one if a view holds it.
  vision::PixelPool& writable() {
    if (pool.use_count() > 1) pool = std::make_shared<vision::PixelPool>();
    return *pool;
  }
  // After a call into `written` failed half-way: an empty pool rather than a half-written one
  // (unless the handle has moved on to another pool meanwhile).
  void empty_if(const std::shared_ptr<vision::PixelPool>& written) {
    if (pool == written) pool = std::make_shared<vision::PixelPool>();
  }
};

// A progress callback for C++ code that may call it from an OpenMP thread or inside an OpenMP
// region, where an exception must not escape (it would end the process): the first exception
// the Python callable raises is kept, the later calls are skipped, and rethrow() raises it once
// the C++ call has returned. Made with the GIL held.
class SafeProgress {
 public:
  explicit SafeProgress(const py::object& callback);
  // Call with any arguments the callable takes; never throws.
  template <class... Args>
  void operator()(Args&&... args) const noexcept {
    if (!state_->callback) return;
    std::lock_guard<std::mutex> lock(state_->mutex);
    if (state_->raised) return;
    py::gil_scoped_acquire acquire;
    try {
      (*state_->callback)(std::forward<Args>(args)...);
    } catch (py::error_already_set& e) {
      state_->raised = std::move(e);
    } catch (const std::exception& e) {
      state_->raised_text = e.what();
    }
  }
  bool empty() const noexcept { return !state_->callback; }
  // Raises what the callable raised, if it did. With the GIL held.
  void rethrow() const;

 private:
  struct State {
    std::mutex mutex;
    std::unique_ptr<py::object> callback;
    std::optional<py::error_already_set> raised;
    std::optional<std::string> raised_text;
    ~State();
  };
  std::shared_ptr<State> state_;
};

// "exact" or "recursive" (ValueError otherwise), and back.
vision::LargeScaleMethod large_scale_arg(const std::string& name);
const char* large_scale_name(vision::LargeScaleMethod method);

// The filter bank's options other than `features` as keyword arguments, with the defaults of
// vision::FilterBankOptions: the parameters, the arguments and the values passed on, for the
// functions that take them (FilterBank, ImagePool, ask_image, ...).
#define SMOOTHBETA_BANK_PARAMS                                                                     \
  int stride, const py::object &roi, const std::string &large_scale, double recursive_min_sigma,   \
      std::vector<double> scales, std::vector<double> skews, std::vector<double> sobel_angles_deg, \
      std::vector<int> laplacian_spacings, double truncation, const std::string &feature_set
#define SMOOTHBETA_BANK_ARGS                                                                      \
  py::arg("stride") = ::smoothbeta::vision::FilterBankOptions{}.stride,                           \
  py::arg("roi") = py::none(),                                                                    \
  py::arg("large_scale") = ::smoothbeta::python::large_scale_name(                                \
      ::smoothbeta::vision::FilterBankOptions{}.large_scale),                                     \
  py::arg("recursive_min_sigma") = ::smoothbeta::vision::FilterBankOptions{}.recursive_min_sigma, \
  py::arg("scales") = ::smoothbeta::vision::FilterBankOptions{}.scales,                           \
  py::arg("skews") = ::smoothbeta::vision::FilterBankOptions{}.skews,                             \
  py::arg("sobel_angles_deg") = ::smoothbeta::vision::FilterBankOptions{}.sobel_angles_deg,       \
  py::arg("laplacian_spacings") = ::smoothbeta::vision::FilterBankOptions{}.laplacian_spacings,   \
  py::arg("truncation") = ::smoothbeta::vision::FilterBankOptions{}.truncation,                   \
  py::arg("feature_set") = ::smoothbeta::vision::FilterBankOptions{}.feature_set
#define SMOOTHBETA_BANK_VALUES                                                        \
  stride, roi, large_scale, recursive_min_sigma, std::move(scales), std::move(skews), \
      std::move(sobel_angles_deg), std::move(laplacian_spacings), truncation, feature_set
// The options of those arguments (features empty), checked (ValueError naming the bad one).
vision::FilterBankOptions bank_options(SMOOTHBETA_BANK_PARAMS);
// What the keyword arguments mean, for docstrings.
extern const char* const kBankArgsDoc;

// A view of a set: a ViewRecord, or its position in set.views (IndexError outside).
const vision::ViewRecord& view_record_arg(const vision::ViewSet& set, const py::object& view);
// vision::load_view without the GIL.
vision::LoadedView load_view_arg(const vision::ViewSet& set, const vision::ViewRecord& record);

// The binding files of vision/*.hpp, in the order bind_vision calls them.
void bind_vision_png(py::module_& v);  // png.hpp, image_header.hpp and read_image
void bind_vision_camera(py::module_& v);
void bind_vision_filter_bank(py::module_& v);
void bind_vision_feature_scaler(py::module_& v);
void bind_vision_depth(py::module_& v);
void bind_vision_image_pool(py::module_& v);
void bind_vision_image_session(py::module_& v);
void bind_vision_dataset(py::module_& v);

// The binding files of sim/*.hpp, in the order bind_sim calls them.
void bind_sim_objects(py::module_& s);
void bind_sim_world(py::module_& s);
void bind_sim_hand(py::module_& s);
void bind_sim_renderer(py::module_& s);
void bind_sim_ground_truth(py::module_& s);
void bind_sim_view_set(py::module_& s);
void bind_sim_view_trial(py::module_& s);

// Sets the fields of a default-constructed options struct from keyword arguments through its
// bound properties, so that every field of every options class is a keyword argument of its
// constructor with the struct's own default. An unknown name is a TypeError, as for a
// function. `Options` must be registered with pybind11 before this is called.
template <class Options>
Options options_from_kwargs(const py::kwargs& kwargs, const char* type_name) {
  Options options;
  py::object view = py::cast(&options, py::return_value_policy::reference);
  for (const auto& item : kwargs) {
    const std::string key = py::str(item.first);
    if (key.empty() || key[0] == '_' || !py::hasattr(py::type::of(view), key.c_str()))
      throw py::type_error(std::string(type_name) + "() got an unexpected keyword argument '" +
                           key + "'");
    view.attr(key.c_str()) = item.second;
  }
  return options;
}

// Sets __module__ of every class defined in `submodule` to `name` (the pure-Python module that
// re-exports them), so that pickle and help() name a module that can be imported.
void set_public_module(py::module_& submodule, const char* name);

// A repr "Name(field=value, ...)" of the fields listed, read through the bound properties.
std::string fields_repr(const py::object& self, const char* type_name,
                        std::initializer_list<const char*> fields);

// Gives a bound options struct (default-constructible, copyable, its fields bound as
// properties) the Python side of an options class: a constructor taking every field as a
// keyword argument (options_from_kwargs), a repr of the fields, pickling and copying through a
// dict of them, and a class docstring that lists the fields with their C++ defaults.
template <class Options>
void def_options(py::class_<Options>& cls, const char* type_name,
                 std::initializer_list<const char*> fields) {
  const std::vector<std::string> names(fields.begin(), fields.end());
  cls.def(py::init([type_name](const py::kwargs& kwargs) {
            return options_from_kwargs<Options>(kwargs, type_name);
          }),
          "Every field is a keyword argument (see the class's docstring for the defaults).");
  cls.def("__repr__", [type_name, names](const py::object& self) {
    std::string out = std::string(type_name) + "(";
    for (std::size_t i = 0; i < names.size(); ++i)
      out += (i ? ", " : "") + names[i] + "=" + std::string(py::repr(self.attr(names[i].c_str())));
    return out + ")";
  });
  cls.def(py::pickle(
      [names](const py::object& self) {
        py::dict d;
        for (const std::string& n : names) d[n.c_str()] = self.attr(n.c_str());
        return d;
      },
      [type_name](const py::dict& d) {
        py::kwargs kwargs;
        for (const auto& item : d) kwargs[item.first] = item.second;
        return options_from_kwargs<Options>(kwargs, type_name);
      }));
  const Options defaults;
  const py::object view = py::cast(&defaults, py::return_value_policy::reference);
  std::string doc = py::str(cls.attr("__doc__"));
  doc += "\n\nFields (keyword arguments of the constructor), with their defaults:";
  for (const std::string& n : names)
    doc += "\n  " + n + " = " + std::string(py::repr(view.attr(n.c_str())));
  cls.attr("__doc__") = doc;
}

}  // namespace smoothbeta::python
