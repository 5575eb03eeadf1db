// vision/dataset.hpp: the view folder (docs/DATASET.md), the views of one object as `smoothbeta
// render` writes them and as a user writes them for real images (the data of the grasping
// experiments, paper Sec. 6.3). A loaded view's images are numpy arrays sharing the C++ memory.
#include "smoothbeta/vision/dataset.hpp"
#include "vision_common.hpp"

namespace smoothbeta::python {

using vision::LoadedView;
using vision::ViewRecord;
using vision::ViewSet;

namespace {

const ViewRecord& record_arg(const ViewSet& set, const py::object& view) {
  if (py::isinstance<ViewRecord>(view)) return view.cast<const ViewRecord&>();
  const auto i = view.cast<long long>();
  const auto n = static_cast<long long>(set.views.size());
  if (i < 0 || i >= n)
    throw py::index_error("view " + std::to_string(i) + ": the set has " + std::to_string(n) +
                          " views (0 to " + std::to_string(n - 1) + ")");
  return set.views[static_cast<std::size_t>(i)];
}

}  // namespace

// Also for the simulation's view trials (bind_sim_view_trial.cpp).
const ViewRecord& view_record_arg(const ViewSet& set, const py::object& view) {
  return record_arg(set, view);
}

LoadedView load_view_arg(const ViewSet& set, const ViewRecord& record) {
  py::gil_scoped_release release;
  return vision::load_view(set, record);
}

void bind_vision_dataset(py::module_& v) {
  py::class_<ViewRecord>(v, "ViewRecord",
                         "One entry of views.json: file names relative to the folder.")
      .def(py::init<>())
      .def_readwrite("index", &ViewRecord::index)
      .def_readwrite("image", &ViewRecord::image)
      .def_readwrite("mask", &ViewRecord::mask)
      .def_readwrite("probability", &ViewRecord::probability, "'' if none.")
      .def_readwrite("depth", &ViewRecord::depth, "'' if none.")
      .def_readwrite("segmentation", &ViewRecord::segmentation, "'' if none.")
      .def_readwrite("graspable", &ViewRecord::graspable, "Whether its mask has a grasp point.")
      .def_readwrite("camera", &ViewRecord::camera, "A ViewCamera, or None.")
      .def("__repr__", [](const ViewRecord& r) {
        return "<ViewRecord " + std::to_string(r.index) + ": " + r.image +
               (r.graspable ? ", graspable" : ", not graspable") + ">";
      });

  // Registered before ViewSet.load names it in its signature; its members follow below.
  py::class_<LoadedView> loaded(v, "LoadedView",
                                "A view's images as read-only numpy arrays sharing its memory; "
                                "None for those the view has not.");

  py::class_<ViewSet>(v, "ViewSet",
                      "A view folder: dir, the object's name and its views (a list of "
                      "ViewRecord; `views` gives a copy, so assign it back after changing it).")
      .def(py::init<>())
      .def_readwrite("dir", &ViewSet::dir)
      .def_readwrite("object", &ViewSet::object)
      .def_readwrite("views", &ViewSet::views)
      .def("__len__", [](const ViewSet& s) { return s.views.size(); })
      .def(
          "__getitem__",
          [](const ViewSet& s, long long i) {
            return record_arg(s, py::int_(i < 0 ? i + static_cast<long long>(s.views.size()) : i));
          },
          py::arg("view"))
      .def(
          "load",
          [](const ViewSet& s, const py::object& view) {
            return load_view_arg(s, record_arg(s, view));
          },
          py::arg("view"), "load_view(self, view).")
      .def("__repr__", [](const ViewSet& s) {
        return "<ViewSet " + s.object + ": " + std::to_string(s.views.size()) + " views in " +
               s.dir + ">";
      });

  loaded
      .def_property_readonly(
          "image", [](const LoadedView& l) { return mat_to_array(l.image, false, true); },
          "H x W x 3 uint8, B, G, R.")
      .def_property_readonly(
          "mask", [](const LoadedView& l) { return mat_to_array(l.mask, false, true); },
          "H x W uint8: 1 at a grasp point, 0 elsewhere.")
      .def_property_readonly(
          "probability",
          [](const LoadedView& l) { return mat_to_array(l.probability, false, true); },
          "H x W float32: the true success probability, or None.")
      .def_property_readonly(
          "depth", [](const LoadedView& l) { return mat_to_array(l.depth, false, true); },
          "H x W float32 metres along the optical axis (+inf: nothing seen), or None.")
      .def_property_readonly(
          "segmentation",
          [](const LoadedView& l) { return mat_to_array(l.segmentation, false, true); },
          "H x W float32 body ids (-1: nothing seen), or None.");

  v.def(
      "read_view_set",
      [](const std::string& dir) {
        py::gil_scoped_release release;
        return vision::read_view_set(dir);
      },
      py::arg("dir"),
      "Reads DIR/views.json. smoothbeta.FileError naming the file and the entry for anything "
      "malformed (missing keys, wrong types, missing files, a mask that disagrees with "
      "graspable).");
  v.def(
      "write_view_set",
      [](const ViewSet& set) {
        py::gil_scoped_release release;
        vision::write_view_set(set);
      },
      py::arg("set"),
      "Writes set.dir/views.json (atomically) for the views, whose files must be there.");
  v.def(
      "load_view",
      [](const ViewSet& set, const py::object& view) {
        return load_view_arg(set, record_arg(set, view));
      },
      py::arg("set"), py::arg("view"),
      "A view's image, mask and maps (a LoadedView); `view` a ViewRecord or its position in "
      "the set. smoothbeta.FileError naming the file if one cannot be read or sizes differ.");
}

}  // namespace smoothbeta::python
