// vision/depth.hpp: depth images and the object of an RGB-D view. A depth image is an H x W
// float32 array, one value per pixel in the file's units (metres for Cornell), NaN where the
// camera saw nothing (depth_arg, vision_common.hpp); the table's surface is fitted robustly as a
// low-degree polynomial and the object segmented from height above it and colour. Every call
// runs without the GIL.
#include <cstdint>
#include <optional>

#include "smoothbeta/vision/depth.hpp"
#include "vision_common.hpp"

namespace smoothbeta::python {

using vision::SegmentOptions;
using vision::TableOptions;

namespace {

TableOptions table_options(int degree, int iterations, double min_band, int step) {
  TableOptions o;
  o.degree = degree;
  o.iterations = iterations;
  o.min_band = min_band;
  o.step = step;
  o.validate();
  return o;
}

// A mask: an H x W uint8 (nonzero: in the mask) or bool array, copied once unless it is
// C-contiguous uint8. TypeError for other dtypes, ValueError for other shapes.
py::array_t<std::uint8_t> mask_arg(const py::handle& value, const char* name) {
  if (value.is_none()) throw py::type_error(std::string(name) + " must be a mask, not None");
  py::array a;
  if (py::isinstance<py::array>(value)) {
    a = py::reinterpret_borrow<py::array>(value);
  } else {
    try {
      a = py::module_::import("numpy").attr("asarray")(value);
    } catch (py::error_already_set& e) {
      throw py::type_error(std::string(name) + " must be a numpy array (" + e.what() + ")");
    }
  }
  const std::string dtype = py::str(a.dtype());
  if (a.ndim() != 2)
    throw py::value_error(std::string(name) + " must be H x W, not " + std::to_string(a.ndim()) +
                          "-D");
  const char kind = a.dtype().kind();
  if (!(kind == 'b' || (kind == 'u' && a.itemsize() == 1)))
    throw py::type_error(std::string(name) + " must be uint8 (nonzero: in the mask) or bool, not " +
                         dtype);
  if (a.shape(0) == 0 || a.shape(1) == 0) throw py::value_error(std::string(name) + " is empty");
  auto m = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
  if (!m) throw py::error_already_set();
  return m;
}

}  // namespace

void bind_vision_depth(py::module_& v) {
  const TableOptions table{};
  const SegmentOptions segment{};

  v.def(
      "read_depth",
      [](const std::string& path) {
        cv::Mat depth;
        {
          py::gil_scoped_release release;
          depth = vision::read_depth(path);
        }
        return mat_to_array(std::move(depth));
      },
      py::arg("path"),
      "A depth file as an H x W float32 array in the file's units (metres for Cornell): a "
      "single-channel float TIFF, or for a name ending in '.npy' a 2-D float32 or float64 .npy "
      "file (numpy.save). Missing values (NaN, infinite, zero or negative) are NaN. "
      "smoothbeta.FileError naming the file if it cannot be read, has more than one channel, "
      "an integer type or no pixels.");

  v.def(
      "table_height",
      [](const ArrayLike& depth_value, int degree, int iterations, double min_band, int step) {
        const TableOptions o = table_options(degree, iterations, min_band, step);
        const Image depth = depth_arg(depth_value, "depth");
        cv::Mat height;
        {
          py::gil_scoped_release release;
          height = vision::table_height(depth.mat(), o);
        }
        return mat_to_array(std::move(height));
      },
      py::arg("depth"), py::kw_only(), py::arg("degree") = table.degree,
      py::arg("iterations") = table.iterations, py::arg("min_band") = table.min_band,
      py::arg("step") = table.step,
      "The height of every pixel above the table (H x W float32, depth units, positive toward "
      "the camera): the fitted surface minus the depth, 0 where the depth is missing. The "
      "surface is a polynomial of total degree `degree` (1..4) in the pixel's position, fitted "
      "by least squares on every step-th row and column, first on the lower half's pixels near "
      "the plane most of them lie near, then `iterations` - 1 times on the inliers (band "
      "max(min_band, 2.5 * median |residual|)), so the object, a wall or the floor do not pull "
      "it. The 'height:' features filter this plane. ValueError for a bad option, or too few "
      "valid pixels to fit.");

  v.def(
      "segment_object",
      [](const ArrayLike& image_value, const ArrayLike& depth_value, double min_height,
         double max_height, double below, double colour_distance, int min_area, double centre_scale,
         int degree, int iterations, double min_band, int step) {
        SegmentOptions o;
        o.table = table_options(degree, iterations, min_band, step);
        o.min_height = min_height;
        o.max_height = max_height;
        o.below = below;
        o.colour_distance = colour_distance;
        o.min_area = min_area;
        o.centre_scale = centre_scale;
        o.validate();
        const Image image = image_arg(image_value);
        if (image.mat().type() != CV_8UC3)
          throw py::type_error(
              "image must be an H x W x 3 uint8 colour image (B, G, R): the "
              "object is segmented by colour too");
        std::optional<Image> depth;
        if (!depth_value.value.is_none())
          depth = depth_arg(depth_value, "depth", image.mat().rows, image.mat().cols);
        cv::Mat mask;
        {
          py::gil_scoped_release release;
          mask = vision::segment_object(image.mat(), depth ? depth->mat() : cv::Mat(), o);
        }
        return mat_to_array(std::move(mask));
      },
      py::arg("image"), py::arg("depth"), py::kw_only(), py::arg("min_height") = segment.min_height,
      py::arg("max_height") = segment.max_height, py::arg("below") = segment.below,
      py::arg("colour_distance") = segment.colour_distance, py::arg("min_area") = segment.min_area,
      py::arg("centre_scale") = segment.centre_scale, py::arg("degree") = segment.table.degree,
      py::arg("iterations") = segment.table.iterations,
      py::arg("min_band") = segment.table.min_band, py::arg("step") = segment.table.step,
      "Which pixels show the object: an H x W uint8 mask, 1 on the object, 0 elsewhere (all 0 "
      "if nothing qualifies). `image` is H x W x 3 uint8 BGR, `depth` the same size "
      "(read_depth), or None for a photograph without depth: colour alone decides then, the "
      "table's colour fitted robustly to every pixel from the lower half up (less exact: a "
      "white object on a white table is lost). A pixel is a candidate if it stands more than "
      "min_height above the table "
      "(table_height, with degree, iterations, min_band, step) or its RGB in [0, 1] is more "
      "than colour_distance from the table's colour there, and it is neither more than `below` "
      "under the table nor max_height or more above it; where depth is missing colour alone "
      "decides. After an opening and a closing, of the 4-connected components that do not "
      "touch the border and have min_area pixels, the one of largest area * exp(-(d / s)^2) is "
      "the object (d from its box's centre to the image's, s = centre_scale times the "
      "diagonal). The 'object:' features filter this mask. ValueError for bad options or too "
      "few table pixels.");

  v.def(
      "mask_centroid",
      [](const ArrayLike& mask_value) -> py::object {
        const py::array_t<std::uint8_t> mask = mask_arg(mask_value, "mask");
        const cv::Mat m(static_cast<int>(mask.shape(0)), static_cast<int>(mask.shape(1)), CV_8UC1,
                        const_cast<std::uint8_t*>(mask.data()));
        std::optional<cv::Point2d> c;
        {
          py::gil_scoped_release release;
          c = vision::mask_centroid(m);
        }
        if (!c) return py::none();
        return py::make_tuple(c->x, c->y);
      },
      py::arg("mask"),
      "The centroid (x, y) = (column, row) of a mask's nonzero pixels (H x W uint8 or bool, as "
      "segment_object gives), or None for a mask with none.");
}

}  // namespace smoothbeta::python
