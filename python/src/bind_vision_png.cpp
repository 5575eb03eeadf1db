// vision/png.hpp and vision/image_header.hpp: reading images as the library does. read_image is
// what the command line's images go through (a file's declared size checked against the pixel
// limit before a byte is decoded, then OpenCV's decoders), so that Python reads the same pixels
// as `smoothbeta features --image`; read_png decodes plain PNG with libpng, the same pixels.
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "smoothbeta/error.hpp"
#include "smoothbeta/vision/image_header.hpp"
#include "smoothbeta/vision/image_read.hpp"
#include "smoothbeta/vision/png.hpp"
#include "vision_common.hpp"

namespace smoothbeta::python {

namespace {

// As the command line's read_image (apps/cli_image_read.cpp), without its capture of the
// decoders' messages on the standard error: FileError for a missing file, a folder, an unknown
// format, a header past the pixel limit, or an image that does not decode.
cv::Mat read_image(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw FileError(path, "is a folder, not an image");
  if (!std::filesystem::exists(path, ec)) throw FileError(path, "cannot open: no such file");
  // Both readers check the size the header declares against the pixel limit before decoding
  // (read_png from IHDR, imread_within_limits for every format, also while OpenCV decodes).
  if (vision::is_png_file(path) && vision::png_is_plain(path)) return vision::read_png(path);
  if (!cv::haveImageReader(path))
    throw FileError(path, "not an image format OpenCV can read (PNG, JPEG, TIFF, BMP, ...)");
  const cv::Mat image = vision::imread_within_limits(path, cv::IMREAD_COLOR);
  if (image.empty()) throw FileError(path, "cannot decode the image (damaged or truncated?)");
  return image;
}

}  // namespace

void bind_vision_png(py::module_& v) {
  v.def(
      "read_image",
      [](const std::string& path) {
        cv::Mat image;
        {
          py::gil_scoped_release release;
          image = read_image(path);
        }
        return mat_to_array(std::move(image));
      },
      py::arg("path"),
      "An image file as an H x W x 3 uint8 array in B, G, R order (alpha dropped, grey "
      "repeated), the pixels cv::imread(path, IMREAD_COLOR) and the command line read. Plain "
      "PNG is decoded with libpng, other formats with OpenCV's codecs. smoothbeta.FileError "
      "naming the file if it is missing, of an unknown format, declares more pixels than "
      "input_limits().max_image_pixels (in its header, or to OpenCV's decoder: every format is "
      "held to the limit), is a DICOM file, or does not decode.");
  v.def(
      "read_png",
      [](const std::string& path) {
        cv::Mat image;
        {
          py::gil_scoped_release release;
          image = vision::read_png(path);
        }
        return mat_to_array(std::move(image));
      },
      py::arg("path"),
      "A PNG file decoded with libpng as H x W x 3 uint8 BGR (png_is_plain kinds only); "
      "smoothbeta.FileError with libpng's reason otherwise.");
  v.def("is_png_file", &vision::is_png_file, py::arg("path"),
        "Whether the file starts with the PNG signature (False if it cannot be read).");
  v.def("png_is_plain", &vision::png_is_plain, py::arg("path"),
        "Whether read_png decodes this PNG itself (8 bits per sample, palettes, grey below 8 "
        "bits); False for a file that is not a readable PNG.");
  v.def(
      "declared_size",
      [](const std::string& path) -> py::object {
        const std::optional<vision::DeclaredSize> s = vision::declared_size(path);
        if (!s) return py::none();
        return py::make_tuple(s->width, s->height);
      },
      py::arg("path"),
      "(width, height) from the header of a PNG, JPEG, BMP or PNM file without decoding it; "
      "None for another format or a header too damaged to say. FileError if it cannot be "
      "opened.");
  v.def("check_declared_size", &vision::check_declared_size, py::arg("path"),
        "smoothbeta.FileError naming the file, its size and the limit if its header declares "
        "more than input_limits().max_image_pixels pixels.");
}

}  // namespace smoothbeta::python
