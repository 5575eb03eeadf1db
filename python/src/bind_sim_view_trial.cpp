// sim/view_trial.hpp: a simulated grasp at a pixel of a view (`smoothbeta try`): the pixel's 3-D
// point, from the view's depth and pinhole camera, is the target of the protocol of Sec. 5.1 in
// a world of the view's object. The robot's side of a session's ask/tell loop.
#ifdef SMOOTHBETA_PYTHON_HAVE_SIM  // compiled only with the simulated world (python/CMakeLists.txt)
#include "sim_common.hpp"
#include "smoothbeta/sim/view_trial.hpp"

namespace smoothbeta::python {

using namespace smoothbeta::sim;

namespace {

GraspResult try_at(ViewTrialsBox& box, const vision::ViewRecord& view,
                   const vision::LoadedView& data, int row, int col, std::uint64_t seed,
                   const std::string& object) {
  py::gil_scoped_release release;
  std::lock_guard<std::mutex> lock(box.mutex);
  return box.trials.try_grasp(view, data, row, col, seed, object);
}

}  // namespace

void bind_sim_view_trial(py::module_& s) {
  s.def(
      "view_point",
      [](const vision::PinholeCamera& camera, const ArrayLike& depth, int row, int col) {
        const Image d = image_arg(depth, "depth");
        if (d.mat().type() != CV_32FC1) throw py::type_error("depth must be an H x W float array");
        if (row < 0 || col < 0 || row >= d.mat().rows || col >= d.mat().cols)
          throw py::index_error("pixel (" + std::to_string(row) + ", " + std::to_string(col) +
                                ") is outside the depth image");
        return view_point(camera, d.mat(), row, col);
      },
      py::arg("camera"), py::arg("depth"), py::arg("row"), py::arg("col"),
      "The world point seen at (row, col): the camera's unproject at the depth there; all NaN "
      "where the depth is not finite.");

  py::class_<ViewTrialsBox>(
      s, "ViewTrials",
      "Simulated grasps at pixels of rendered views. Worlds are built once per object and kept, "
      "so keep one ViewTrials for many trials.")
      .def(py::init([](const py::object& hand, const py::object& grasp, const py::object& world) {
             RenderViewsOptions o;
             o.hand = options_or_default<HandOptions>(hand);
             o.grasp = options_or_default<GraspOptions>(grasp);
             o.world = options_or_default<WorldOptions>(world);
             return std::make_unique<ViewTrialsBox>(std::move(o));
           }),
           py::kw_only(), py::arg("hand") = py::none(), py::arg("grasp") = py::none(),
           py::arg("world") = py::none(),
           "The scene's hand, protocol and world (None: the defaults, as `smoothbeta try`).")
      .def(py::init([](const RenderViewsOptions& o) { return std::make_unique<ViewTrialsBox>(o); }),
           py::arg("options"), "Only the options' hand, grasp and world are used.")
      .def_property_readonly("options", [](const ViewTrialsBox& b) { return b.trials.options(); })
      .def_static("can_try", &ViewTrials::can_try, py::arg("view"), py::arg("data"),
                  "Whether a view carries what a trial needs: a camera with its pinhole part "
                  "and object, and a depth image.")
      .def(
          "try_grasp",
          [](ViewTrialsBox& box, const vision::ViewRecord& view, const vision::LoadedView& data,
             int row, int col, std::uint64_t seed,
             const std::string& object) { return try_at(box, view, data, row, col, seed, object); },
          py::arg("view"), py::arg("data"), py::arg("row"), py::arg("col"), py::arg("seed"),
          py::arg("object") = "",
          "One grasp at pixel (row, col) of a view (a vision.ViewRecord and its "
          "vision.LoadedView), in a world of `object` or, when '', of the object its camera "
          "names. A pixel that shows nothing is a failure without a trial (outcome 'not "
          "lifted', target None, steps 0). The same arguments and seed give the same result, "
          "and the same as `smoothbeta try`. ValueError if the view has no pinhole camera or "
          "depth, no object is known, or the pixel is outside the image.")
      .def(
          "try_grasp",
          [](ViewTrialsBox& box, const vision::ViewSet& set, const py::object& view, int row,
             int col, std::uint64_t seed, const std::string& object) {
            const vision::ViewRecord& record = view_record_arg(set, view);
            const vision::LoadedView data = load_view_arg(set, record);
            return try_at(box, record, data, row, col, seed, object);
          },
          py::arg("views"), py::arg("view"), py::arg("row"), py::arg("col"), py::arg("seed"),
          py::arg("object") = "",
          "The same for view `view` (its position, or a ViewRecord) of a vision.ViewSet, loaded "
          "for the call: `smoothbeta try --views DIR --view V --pixel ROW,COL --seed S`.");
}

}  // namespace smoothbeta::python

#endif  // SMOOTHBETA_PYTHON_HAVE_SIM
