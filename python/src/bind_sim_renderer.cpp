// sim/renderer.hpp: off-screen rendering of a World (paper Sec. 6.3: each view gives the image
// the features are computed on, here with its depth and segmentation too), MuJoCo's renderer in
// an OSMesa software context. Views follow OpenCV's conventions: rows from the top, rgb in B, G,
// R order (what vision.FilterBank takes), depth in metres along the optical axis.
#ifdef SMOOTHBETA_PYTHON_HAVE_SIM  // compiled only with the simulated world (python/CMakeLists.txt)
#include "sim_common.hpp"

namespace smoothbeta::python {

using namespace smoothbeta::sim;

void bind_sim_renderer(py::module_& s) {
  py::class_<RendererOptions> options(s, "RendererOptions", "Image size and drawing settings.");
  options.def_readwrite("width", &RendererOptions::width)
      .def_readwrite("height", &RendererOptions::height)
      .def_readwrite("multisamples", &RendererOptions::multisamples,
                     "Anti-aliasing of the RGB image (0: none).")
      .def_readwrite("shadows", &RendererOptions::shadows)
      .def_readwrite("geom_groups", &RendererOptions::geom_groups,
                     "MuJoCo's geom groups 0-5 drawn (the hand is group 3, hidden).")
      .def("validate", &RendererOptions::validate);
  def_options(options, "RendererOptions",
              {"width", "height", "multisamples", "shadows", "geom_groups"});

  py::class_<View>(s, "View",
                   "One rendered view and its camera. rgb: H x W x 3 uint8 B, G, R; depth: H x W "
                   "float32 metres along the optical axis, +inf for background; segmentation: "
                   "H x W int32 body ids, -1 for none (read-only arrays sharing the view's "
                   "memory).")
      .def_property_readonly("rgb", [](const View& v) { return mat_to_array(v.rgb, false); })
      .def_property_readonly("depth", [](const View& v) { return mat_to_array(v.depth, false); })
      .def_property_readonly("segmentation",
                             [](const View& v) { return mat_to_array(v.segmentation, false); })
      .def_readonly("camera", &View::camera, "The orbit camera that saw it.")
      .def_readonly("intrinsics", &View::intrinsics, "K.")
      .def_readonly("rotation", &View::rotation, "World from camera.")
      .def_readonly("position", &View::position, "The optical centre, world.")
      .def_property_readonly("width", &View::width)
      .def_property_readonly("height", &View::height)
      .def("ray", &View::ray, py::arg("row"), py::arg("col"),
           "The world direction through (row, col), scaled to 1 along the optical axis.")
      .def("unproject", &View::unproject, py::arg("row"), py::arg("col"), py::arg("depth"))
      .def(
          "point",
          [](const View& v, int row, int col) {
            if (row < 0 || col < 0 || row >= v.height() || col >= v.width())
              throw py::index_error("pixel (" + std::to_string(row) + ", " + std::to_string(col) +
                                    ") is outside the " + std::to_string(v.width()) + " x " +
                                    std::to_string(v.height()) + " view");
            return v.point(row, col);
          },
          py::arg("row"), py::arg("col"),
          "The world point seen at the pixel (all NaN for background).")
      .def("project", &View::project, py::arg("point"),
           "(row, col, depth) where a world point appears (continuous; depth <= 0: behind).")
      .def("pinhole", &View::pinhole, "The camera as a view folder records it.");

  py::class_<RendererBox>(s, "Renderer",
                          "An OSMesa OpenGL context and MuJoCo's GPU-side copy of one world. "
                          "Creating one costs tens of milliseconds: keep it and render many "
                          "views. Deterministic: the same state and camera give the same "
                          "bytes.")
      .def(py::init([](const RendererOptions& o) {
             py::gil_scoped_release release;
             return std::make_unique<RendererBox>(o);
           }),
           py::arg("options"))
      .def(py::init([](const py::kwargs& kwargs) {
             const RendererOptions o = options_from_kwargs<RendererOptions>(kwargs, "Renderer");
             py::gil_scoped_release release;
             return std::make_unique<RendererBox>(o);
           }),
           "Renderer(width=640, height=480, multisamples=4, shadows=True, geom_groups=...): the "
           "fields of RendererOptions as keywords. RuntimeError if no OpenGL context can be made.")
      .def_property_readonly("options", [](const RendererBox& r) { return r.renderer.options(); })
      .def(
          "render",
          [](RendererBox& r, WorldBox& w, const vision::OrbitCamera& camera) {
            py::gil_scoped_release release;
            std::scoped_lock lock(r.mutex, w.mutex);
            return r.renderer.render(w.world, camera);
          },
          py::arg("world"), py::arg("camera"),
          "The world as it is now, seen from `camera` (a Camera): a View. Without the GIL.");
}

}  // namespace smoothbeta::python

#endif  // SMOOTHBETA_PYTHON_HAVE_SIM
