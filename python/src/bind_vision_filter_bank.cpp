// vision/filter_bank.hpp: the descriptor bank of paper Sec. 5.2 and Fig. 4, 151 filters on the
// saturation channel. An H x W x 3 uint8 BGR image (or an H x W float32 saturation image) in,
// the H' x W' x 151 float32 responses out, without copies either way (vision_common.hpp);
// computed without the GIL, in parallel, and stopped by Ctrl-C between image rows. The feature
// sets beyond the paper (filter_bank.hpp's "rgbd", and features of the value, height and object
// channels by name) take a depth image beside the colour one (depth_arg).
#include <optional>
#include <stdexcept>

#include "vision_common.hpp"

namespace smoothbeta::python {

using vision::FilterBank;
using vision::FilterBankOptions;
using vision::LargeScaleMethod;

vision::LargeScaleMethod large_scale_arg(const std::string& name) {
  if (name == "exact") return LargeScaleMethod::kExact;
  if (name == "recursive") return LargeScaleMethod::kRecursive;
  throw py::value_error("large_scale must be 'exact' or 'recursive', not '" + name + "'");
}

const char* large_scale_name(vision::LargeScaleMethod method) {
  return method == LargeScaleMethod::kRecursive ? "recursive" : "exact";
}

vision::FilterBankOptions bank_options(SMOOTHBETA_BANK_PARAMS) {
  FilterBankOptions o;
  o.stride = stride;
  o.roi = roi_arg(roi);
  o.large_scale = large_scale_arg(large_scale);
  o.recursive_min_sigma = recursive_min_sigma;
  o.scales = std::move(scales);
  o.skews = std::move(skews);
  o.sobel_angles_deg = std::move(sobel_angles_deg);
  o.laplacian_spacings = std::move(laplacian_spacings);
  o.truncation = truncation;
  o.feature_set = feature_set;
  o.validate();
  return o;
}

const char* const kBankArgsDoc =
    "stride: keep every stride-th row and column of the region; roi: the region (x, y, width, "
    "height), None for the whole image (the filters still see the image around it); "
    "large_scale: 'exact' (every kernel a truncated FIR filter) or 'recursive' (Deriche's IIR "
    "filters from recursive_min_sigma up, close to but not the same as exact); scales, skews, "
    "sobel_angles_deg, laplacian_spacings, truncation: the filters' parameters "
    "(docs/FEATURES.md; the defaults give the 151 filters); feature_set: what an empty "
    "`features` computes, 'paper' (the 151 filters on saturation) or 'rgbd' (the same on "
    "saturation, value and height above the table: 453, the height ones needing depth).";

namespace {

// The responses' size for an image of rows x cols, to check an `out` array before the work.
std::pair<int, int> output_size(const FilterBankOptions& o, int rows, int cols) {
  const cv::Rect roi = o.roi.area() > 0 ? o.roi : cv::Rect(0, 0, cols, rows);
  return {(roi.height + o.stride - 1) / o.stride, (roi.width + o.stride - 1) / o.stride};
}

// None (no depth image), or the image's depth.
std::optional<Image> optional_depth(const py::object& depth, const Image& image) {
  if (depth.is_none()) return std::nullopt;
  return depth_arg(depth, "depth", image.mat().rows, image.mat().cols);
}

py::object compute(const FilterBank& bank, const ArrayLike& image_value, const py::object& out,
                   const py::object& depth_value) {
  const Image image = image_arg(image_value);
  const std::optional<Image> depth_image = optional_depth(depth_value, image);
  const cv::Mat depth = depth_image ? depth_image->mat() : cv::Mat();
  if (out.is_none()) {
    cv::Mat result;
    interruptible([&] {
      bank.compute_with_depth(image.mat(), depth, result);
      return 0;
    });
    return mat_to_array(std::move(result), true, false, true);
  }
  FeatureImage target = features_arg(out, "out", true);
  const auto [rows, cols] = output_size(bank.options(), image.mat().rows, image.mat().cols);
  const py::array& array = target.array();
  if (array.ndim() != 3 || array.shape(0) != rows || array.shape(1) != cols ||
      array.shape(2) != bank.size())
    throw py::value_error("out must have shape (" + std::to_string(rows) + ", " +
                          std::to_string(cols) + ", " + std::to_string(bank.size()) +
                          ") for this image, float32");
  cv::Mat& result = target.mat();
  const void* before = result.data;
  interruptible([&] {
    bank.compute_with_depth(image.mat(), depth, result);  // size and type match: in place
    return 0;
  });
  if (result.data != before) throw std::logic_error("FilterBank.compute reallocated `out`");
  return out;
}

int feature_index(const FilterBank& bank, const py::object& feature) {
  if (py::isinstance<py::str>(feature)) {
    const std::string name = feature.cast<std::string>();
    const auto& names = bank.names();
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == name) return static_cast<int>(i);
    throw py::value_error("the bank has no feature '" + name + "'");
  }
  return feature.cast<int>();
}

// One of the planes the bank filters (FilterBank::saturation, FilterBank::value), without the GIL.
py::object channel_of(const ArrayLike& image, cv::Mat (*plane)(const cv::Mat&)) {
  const Image img = image_arg(image);
  cv::Mat s;
  {
    py::gil_scoped_release release;
    s = plane(img.mat());
  }
  return mat_to_array(std::move(s));
}

}  // namespace

void bind_vision_filter_bank(py::module_& v) {
  py::class_<FilterBankOptions>(
      v, "FilterBankOptions",
      "The descriptor bank's options (FilterBank's keywords): which filters, on which pixels.")
      .def(py::init([](const std::vector<std::string>& features, SMOOTHBETA_BANK_PARAMS) {
             FilterBankOptions o = bank_options(SMOOTHBETA_BANK_VALUES);
             o.features = features;
             return o;
           }),
           py::kw_only(), py::arg("features") = std::vector<std::string>{}, SMOOTHBETA_BANK_ARGS,
           (std::string("features: the features to compute by name, in the output's order "
                        "(empty: all of them). ") +
            kBankArgsDoc)
               .c_str())
      .def_readwrite("features", &FilterBankOptions::features)
      .def_readwrite("stride", &FilterBankOptions::stride)
      .def_property(
          "roi", [](const FilterBankOptions& o) { return roi_value(o.roi); },
          [](FilterBankOptions& o, const py::object& roi) { o.roi = roi_arg(roi); },
          "(x, y, width, height), or None for the whole image.")
      .def_property(
          "large_scale", [](const FilterBankOptions& o) { return large_scale_name(o.large_scale); },
          [](FilterBankOptions& o, const std::string& s) { o.large_scale = large_scale_arg(s); },
          "'exact' or 'recursive'.")
      .def_readwrite("recursive_min_sigma", &FilterBankOptions::recursive_min_sigma)
      .def_readwrite("scales", &FilterBankOptions::scales)
      .def_readwrite("skews", &FilterBankOptions::skews)
      .def_readwrite("sobel_angles_deg", &FilterBankOptions::sobel_angles_deg)
      .def_readwrite("laplacian_spacings", &FilterBankOptions::laplacian_spacings)
      .def_readwrite("truncation", &FilterBankOptions::truncation)
      .def_readwrite("feature_set", &FilterBankOptions::feature_set,
                     "What an empty `features` computes: 'paper' or 'rgbd' "
                     "(feature_set_names()).")
      .def("validate", &FilterBankOptions::validate, "ValueError naming the bad option.")
      .def("__repr__", [](const py::object& self) {
        return fields_repr(
            self, "FilterBankOptions",
            {"features", "stride", "roi", "large_scale", "recursive_min_sigma", "scales", "skews",
             "sobel_angles_deg", "laplacian_spacings", "truncation", "feature_set"});
      });

  py::class_<FilterBank>(
      v, "FilterBank",
      "The visual descriptor bank (paper Sec. 5.2, Fig. 4): every pixel of an image becomes the "
      "responses of 151 linear filters on its saturation channel (Gaussians, half-Gaussians, "
      "Laplacians of Gaussians, anisotropic Gaussians and their Laplacians at 8 scales, Sobel "
      "derivatives, 5-point Laplacians; docs/FEATURES.md). Beyond the paper, feature_set "
      "'rgbd' runs the same filters on the value channel and on height above the table too "
      "(453 features), and `features` may name any channel's: 'value:log_s3', "
      "'height:gauss_s2', 'object:agauss_s4_k1' (the object mask of segment_object). Images "
      "are H x W x 3 uint8 arrays in OpenCV's B, G, R order (reverse an RGB array's last axis "
      "first: image[..., ::-1]), or H x W float32 saturation images in [0, 1]; the height and "
      "object features need a depth image too (compute's `depth`). A bank may be used from "
      "several threads.")
      .def(py::init([](const FilterBankOptions& options) { return FilterBank(options); }),
           py::arg("options"))
      .def(py::init([](const std::vector<std::string>& features, SMOOTHBETA_BANK_PARAMS) {
             FilterBankOptions o = bank_options(SMOOTHBETA_BANK_VALUES);
             o.features = features;
             return FilterBank(o);
           }),
           py::kw_only(), py::arg("features") = std::vector<std::string>{}, SMOOTHBETA_BANK_ARGS,
           (std::string("A bank of these options (FilterBankOptions); ValueError for an unknown "
                        "or repeated feature name or a bad option. features: the features to "
                        "compute by name, in the output's order, of any channel (empty: the "
                        "feature set's, 151 for 'paper', 453 for 'rgbd'); only the "
                        "filter passes they need are run, and each channel equals the full "
                        "bank's bit for bit. ") +
            kBankArgsDoc)
               .c_str())
      .def_property_readonly("size", &FilterBank::size, "The output's channels (151 by default).")
      .def("__len__", &FilterBank::size)
      .def_property_readonly("names", &FilterBank::names,
                             "The output's channels by name, in order.")
      .def_property_readonly("all_names", &FilterBank::all_names,
                             "Every feature these options define (what `features` may choose "
                             "from).")
      .def_property_readonly("options", &FilterBank::options)
      .def_property_readonly("needs_depth", &FilterBank::needs_depth,
                             "Whether compute needs a depth image (a feature of the height or "
                             "object channel is computed).")
      .def_static(
          "saturation",
          [](const ArrayLike& image) { return channel_of(image, &FilterBank::saturation); },
          py::arg("image"),
          "The saturation channel in [0, 1] (H x W float32) that the bank filters: OpenCV's "
          "HSV S channel / 255 for a BGR image, a copy of a float saturation image.")
      .def_static(
          "value", [](const ArrayLike& image) { return channel_of(image, &FilterBank::value); },
          py::arg("image"),
          "The value channel in [0, 1] (H x W float32) that the 'value:' features filter: the "
          "brightest of B, G, R / 255. ValueError for anything but an H x W x 3 uint8 image.")
      .def("compute", &compute, py::arg("image"), py::arg("out") = py::none(),
           py::arg("depth") = py::none(),
           "The responses: an H' x W' x size float32 array (H' = ceil(H / stride), W' = "
           "ceil(W / stride) of the region), each pixel's values contiguous, so that "
           "result.reshape(-1, size) is a matrix of model queries. The image is read where it "
           "lies (no copy) when each of its rows is contiguous in memory. `out`, if given, must "
           "be a C-contiguous float32 array of that shape, and is filled and returned (no "
           "allocation: for many images of one size). `depth`: the image's depth (H x W float32, "
           "NaN where missing; other float dtypes converted; read_depth), which the height and "
           "object features need (ValueError naming such a feature without it, or naming "
           "`depth` for another shape). Runs without the GIL, in parallel; "
           "Ctrl-C stops it with KeyboardInterrupt. smoothbeta.LimitError if the work would "
           "take more than input_limits().max_image_bytes (memory_for).")
      .def("memory_for", &FilterBank::memory_for, py::arg("rows"), py::arg("cols"),
           "The bytes compute allocates for an image of rows x cols (responses, intermediate "
           "planes, saturation), checked against input_limits().max_image_bytes.")
      .def(
          "kernel",
          [](const FilterBank& bank, const py::object& feature) {
            return mat_to_array(bank.kernel(feature_index(bank, feature)));
          },
          py::arg("feature"),
          "One feature's explicit 2-D kernel (float64, odd size, centred), by index or name: "
          "response(y, x) = sum over (v, u) of kernel[v, u] * saturation[y + v - r, x + u - r], "
          "borders reflected (OpenCV's BORDER_REFLECT_101).")
      .def(
          "contact_sheet",
          [](const FilterBank& bank, int cell) {
            cv::Mat sheet;
            {
              py::gil_scoped_release release;
              sheet = bank.contact_sheet(cell);
            }
            return mat_to_array(std::move(sheet));
          },
          py::arg("cell") = 72,
          "Every kernel in a grid of cell-pixel squares, named (H x W x 3 uint8 BGR): the "
          "picture of docs/FEATURES.md.")
      .def("__repr__", [](const FilterBank& b) {
        return "<FilterBank: " + std::to_string(b.size()) + " features, stride " +
               std::to_string(b.options().stride) + ", " +
               large_scale_name(b.options().large_scale) + ">";
      });

  v.def(
      "feature_names",
      [](const std::string& feature_set) {
        FilterBankOptions o;
        o.feature_set = feature_set;
        o.validate();
        return FilterBank(o).names();
      },
      py::arg("feature_set") = FilterBankOptions{}.feature_set,
      "The features of a feature set's bank, in its order: for 'paper' (the default) the 151 of "
      "`smoothbeta features --names`. ValueError for an unknown set.");
  v.def("feature_set_names", &vision::feature_set_names,
        "The named feature sets (FilterBank's feature_set): 'paper', 'rgbd'.");
  v.def(
      "every_feature_name",
      [](const FilterBankOptions& options) { return vision::every_feature_name(options); },
      py::arg("options") = FilterBankOptions{},
      "Every feature name of every channel (saturation, value:, height:, object:) with these "
      "filter options: what FilterBank's `features` may name.");
}

}  // namespace smoothbeta::python
