// vision/image_session.hpp: a session (session.hpp) asked about images and told about pixels, as
// `smoothbeta session ask --image` and `session tell --image --pixel` do. The ask builds the
// image's pool for the model as it is after a due relearning (Eq. 10), under the session's lock,
// and chooses by the session's criterion (Sec. 4); it runs without the GIL and Ctrl-C rolls it
// back (KeyboardInterrupt, nothing reserved).
#include <nlohmann/json.hpp>

#include "session_handle.hpp"
#include "smoothbeta/vision/image_session.hpp"
#include "vision_common.hpp"

namespace smoothbeta::python {

using vision::ImageChoice;
using vision::Pixel;

namespace {

// The `where` the command line records for a pixel of an image (cli_session_image.cpp), so
// that sessions written from Python and from the shell read alike; without an image name only
// the pixel.
std::string pixel_json(const std::optional<std::string>& image, Pixel p) {
  nlohmann::ordered_json where;
  if (image) where["image"] = *image;
  where["row"] = p.row;
  where["col"] = p.col;
  return where.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

// `where` as a function of the pixel: None, an image's name, or a callable(Pixel) -> str
// (called with the GIL taken; what it raises ends the ask, which is then rolled back).
std::function<std::string(Pixel)> where_function(const py::object& where) {
  if (where.is_none()) return [](Pixel p) { return pixel_json(std::nullopt, p); };
  if (py::isinstance<py::str>(where)) {
    const std::string image = where.cast<std::string>();
    return [image](Pixel p) { return pixel_json(image, p); };
  }
  if (!PyCallable_Check(where.ptr()))
    throw py::type_error("where must be None, an image's name (str) or a callable(Pixel) -> str");
  auto held = std::shared_ptr<py::object>(new py::object(where), [](py::object* p) {
    py::gil_scoped_acquire acquire;
    delete p;
  });
  return [held](Pixel p) {
    py::gil_scoped_acquire acquire;
    return (*held)(p).cast<std::string>();
  };
}

std::optional<double> optional_lease(const py::object& lease) {
  if (lease.is_none()) return std::nullopt;
  return lease.cast<double>();
}

const char* const kWhereDoc =
    "where: what the trial records as its place: None ({\"row\": r, \"col\": c}), an image's "
    "name or path ({\"image\": where, \"row\": r, \"col\": c}, as the command line writes), or a "
    "callable(Pixel) -> str giving the JSON text itself.";

}  // namespace

void bind_vision_image_session(py::module_& v) {
  py::class_<ImageChoice>(v, "ImageChoice",
                          "A pixel an ask chose and reserved: tell the session its outcome "
                          "with session.tell(choice.trial, successes, failures).")
      .def_readonly("trial", &ImageChoice::trial, "The reservation's id.")
      .def_readonly("pixel", &ImageChoice::pixel, "Full-resolution.")
      .def_property_readonly("row", [](const ImageChoice& c) { return c.pixel.row; })
      .def_property_readonly("col", [](const ImageChoice& c) { return c.pixel.col; })
      .def_readonly("score", &ImageChoice::score, "The criterion's value when chosen.")
      .def("__repr__", [](const ImageChoice& c) {
        return "ImageChoice(trial=" + std::to_string(c.trial) + ", pixel=(" +
               std::to_string(c.pixel.row) + ", " + std::to_string(c.pixel.col) +
               "), score=" + std::string(py::repr(py::float_(c.score))) + ")";
      });

  v.def(
      "fit_standardization",
      [](const ArrayLike& image, const std::vector<std::string>& names) {
        const Image img = image_arg(image);
        return interruptible([&] { return vision::fit_standardization(img.mat(), names); });
      },
      py::arg("image"), py::arg("feature_names"),
      "The mean and sd of each named bank feature over every pixel of the image (a "
      "smoothbeta.Standardization), as `features --fit-standardize` computes them.");

  v.def(
      "pixel_features",
      [](const ArrayLike& image, const std::vector<std::string>& names,
         const Standardization& standardization, const py::object& pixel) {
        const Image img = image_arg(image);
        const Pixel p = pixel_arg(pixel);
        return interruptible(
            [&] { return vision::pixel_features(img.mat(), names, standardization, p); });
      },
      py::arg("image"), py::arg("feature_names"), py::arg("standardization"), py::arg("pixel"),
      "Every named feature at one pixel, standardised (pass smoothbeta.Standardization() for "
      "raw responses): bit for bit the pixel's row of an image pool. ValueError outside the "
      "image.");

  v.def(
      "ask_image",
      [](SessionHandle& handle, const ArrayLike& image, Index count,
         const py::object& lease_seconds, const py::object& where, const py::object& workspace,
         SMOOTHBETA_BANK_PARAMS) {
        Session& session = handle.get();
        vision::ImagePoolOptions options;
        options.bank = bank_options(SMOOTHBETA_BANK_VALUES);
        options.validate();
        const Image img = image_arg(image);
        const std::function<std::string(Pixel)> where_of = where_function(where);
        const std::optional<double> lease = optional_lease(lease_seconds);
        std::shared_ptr<vision::PixelPool> pool;
        if (!workspace.is_none()) {
          PoolHandle& ws = workspace.cast<PoolHandle&>();
          ws.writable();
          pool = ws.pool;
        }
        try {
          return interruptible([&] {
            return vision::ask_image(session, img.mat(), options, count, lease, where_of,
                                     pool.get());
          });
        } catch (...) {
          if (pool) workspace.cast<PoolHandle&>().empty_if(pool);
          throw;
        }
      },
      py::arg("session"), py::arg("image"), py::arg("count") = 1, py::kw_only(),
      py::arg("lease_seconds") = py::none(), py::arg("where") = py::none(),
      py::arg("workspace") = py::none(), SMOOTHBETA_BANK_ARGS,
      (std::string(
           "Chooses and reserves `count` pixels of the image (H x W x 3 uint8 BGR, or H x W "
           "float32 saturation) for the session: every stride-th pixel of the region is a "
           "candidate, described by the session's features (which must be the bank's, "
           "feature_names()) standardised as the session says; a session without a "
           "standardisation takes it from this image and stores it with the reservations. "
           "Relearns the precisions first when due. Returns a list of ImageChoice; each "
           "reservation holds every feature of its pixel. lease_seconds: the reservation's "
           "lease (None: the session's). workspace: a PixelPool kept between calls, so that a "
           "loop over images of one size allocates the pool once. ValueError if count exceeds "
           "the candidates left. Without the GIL; Ctrl-C rolls the ask back "
           "(KeyboardInterrupt). ") +
       kWhereDoc + " " + kBankArgsDoc)
          .c_str());

  v.def(
      "tell_pixel",
      [](SessionHandle& handle, const ArrayLike& image, const py::object& pixel, double successes,
         double failures, const py::object& where) {
        Session& session = handle.get();
        const Image img = image_arg(image);
        const Pixel p = pixel_arg(pixel);
        const std::string where_text = where_function(where)(p);
        return interruptible([&] {
          return vision::tell_pixel(session, img.mat(), p, successes, failures, where_text);
        });
      },
      py::arg("session"), py::arg("image"), py::arg("pixel"), py::arg("successes"),
      py::arg("failures"), py::arg("where") = py::none(),
      (std::string("A trial made without asking, at a pixel of the image: its features "
                   "standardised as the session says (ValueError if it has no "
                   "standardisation yet). Durable on return. ") +
       kWhereDoc)
          .c_str());
}

}  // namespace smoothbeta::python
