// vision/*.hpp: the submodule smoothbeta._core.vision (re-exported as smoothbeta.vision): the
// descriptor bank of paper Sec. 5.2, feature scaling, depth images and the object's mask, image
// pools, sessions asked about images, view folders and image files. One binding file per header
// (bind_vision_*.cpp); the numpy <-> cv::Mat conversions they share are in vision_common.hpp.
#include <algorithm>
#include <opencv2/core.hpp>

#include "vision_common.hpp"

namespace smoothbeta::python {

void bind_vision(py::module_& m) {
  py::module_ v = m.def_submodule(
      "vision",
      "The descriptor bank (paper Sec. 5.2, Fig. 4) and images: colour images are H x W x 3 "
      "uint8 arrays in OpenCV's B, G, R order (an RGB array needs image[..., ::-1]), saturation "
      "images H x W float32 in [0, 1]; arrays whose rows are contiguous are read where they lie, "
      "others copied once. Results share the C++ memory (no copies).");
  // OpenCV's errors name its own source file over several lines: one line, as RuntimeError.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const cv::Exception& e) {
      std::string reason = e.err.empty() ? std::string(e.what()) : e.err;
      std::replace(reason.begin(), reason.end(), '\n', ' ');
      const std::string text =
          "OpenCV failed" + (e.func.empty() ? std::string() : " in " + e.func) + ": " + reason;
      PyErr_SetString(PyExc_RuntimeError, text.c_str());
    }
  });
  // Types before the functions whose signatures name them.
  bind_vision_png(v);
  bind_vision_camera(v);
  bind_vision_filter_bank(v);
  bind_vision_feature_scaler(v);
  bind_vision_depth(v);
  bind_vision_image_pool(v);
  bind_vision_image_session(v);
  bind_vision_dataset(v);
  // The classes say they live in smoothbeta.vision (python/smoothbeta/vision.py, which
  // re-exports them): this submodule cannot be imported by its dotted name, smoothbeta._core
  // being no package, and pickle imports a class's __module__ to find it again.
  set_public_module(v, "smoothbeta.vision");
}

}  // namespace smoothbeta::python
