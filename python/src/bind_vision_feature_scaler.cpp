// vision/feature_scaler.hpp: per-feature standardisation of the bank's responses, learned on some
// images and applied to others, so that training and test pixels are scaled alike and the
// model's precisions (Eq. 4-5) mean the same on both. Feature images are H x W x n float32
// arrays (or N x n: N pixels); apply changes its array in place.
#include <mutex>

#include "smoothbeta/vision/feature_scaler.hpp"
#include "vision_common.hpp"

namespace smoothbeta::python {

using vision::FeatureScaler;
using vision::FeatureStatistics;

namespace {

std::vector<double> doubles(const ArrayLike& value, const char* name) {
  const VectorXd v = vector_arg(value, name);
  return {v.data(), v.data() + v.size()};
}

// The sums are the object's: two threads adding to statistics at once take turns.
std::mutex& adding() {
  static std::mutex m;
  return m;
}

}  // namespace

void bind_vision_feature_scaler(py::module_& v) {
  py::class_<FeatureScaler>(
      v, "FeatureScaler",
      "The mean and standard deviation of each named feature: features <- (features - mean) / "
      "sd, channel by channel (a channel of sd 0 is only centred). The statistics are sums in "
      "double over the pixels in a fixed order, so they are the same on every run and equal to "
      "the command line's `features --fit-standardize`.")
      .def(py::init<>())
      .def(py::init([](std::vector<std::string> names, const ArrayLike& mean, const ArrayLike& sd) {
             return FeatureScaler(std::move(names), doubles(mean, "mean"), doubles(sd, "sd"));
           }),
           py::arg("names"), py::arg("mean"), py::arg("sd"))
      .def_static(
          "fit",
          [](const ArrayLike& features, std::vector<std::string> names) {
            const FeatureImage f = features_arg(features, "features", false);
            py::gil_scoped_release release;
            return FeatureScaler::fit(f.mat(), std::move(names));
          },
          py::arg("features"), py::arg("names"),
          "The mean and sd of every channel of `features` (H x W x n, or N x n) over all its "
          "pixels; `names`: the n channels' names (ValueError if the counts differ).")
      .def(
          "apply",
          [](const FeatureScaler& s, const py::object& features) {
            FeatureImage f = features_arg(features, "features", true);
            {
              py::gil_scoped_release release;
              s.apply(f.mat());
            }
            return features;
          },
          py::arg("features"),
          "Standardises `features` (a writable float32 H x W x n or N x n array, n = the "
          "scaler's features) in place, and returns it. ValueError if the channels differ.")
      .def("save", &FeatureScaler::save, py::arg("path"),
           "Writes the CSV file of `features --fit-standardize` (names, then a mean row and an "
           "sd row), atomically.",
           py::call_guard<py::gil_scoped_release>())
      .def("csv", &FeatureScaler::csv, "The CSV text save writes.")
      .def_static("load", &FeatureScaler::load, py::arg("path"),
                  "Reads a file save wrote; smoothbeta.FileError if it is malformed.",
                  py::call_guard<py::gil_scoped_release>())
      .def("standardization", &FeatureScaler::standardization, py::arg("names"),
           "The smoothbeta.Standardization of a model of these features (in its order), taken "
           "from this scaler by name; ValueError naming those it lacks.")
      .def_static("from_standardization", &FeatureScaler::from_standardization,
                  py::arg("standardization"), py::arg("names"),
                  "The scaler of a model's Standardization and its feature names.")
      .def_property_readonly("names", &FeatureScaler::names)
      .def_property_readonly("mean", &FeatureScaler::mean)
      .def_property_readonly("sd", &FeatureScaler::sd)
      .def("__len__", [](const FeatureScaler& s) { return s.names().size(); })
      .def("__repr__",
           [](const FeatureScaler& s) {
             return "<FeatureScaler of " + std::to_string(s.names().size()) + " features>";
           })
      .def(py::pickle(
          [](const FeatureScaler& s) { return py::make_tuple(s.names(), s.mean(), s.sd()); },
          [](const py::tuple& t) {
            if (t.size() != 3) throw std::invalid_argument("FeatureScaler: bad pickle");
            return FeatureScaler(t[0].cast<std::vector<std::string>>(),
                                 t[1].cast<std::vector<double>>(),
                                 t[2].cast<std::vector<double>>());
          }));

  py::class_<FeatureStatistics>(
      v, "FeatureStatistics",
      "Running sums of every channel of feature images, in double, pixel by pixel in a fixed "
      "order: the statistics of several images without keeping them. One image added gives "
      "exactly FeatureScaler.fit of it.")
      .def(py::init<>())
      .def(
          "add",
          [](FeatureStatistics& s, const FeatureStatistics& other) {
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(adding());
            s.add(other);
          },
          py::arg("other"),
          "Adds everything another FeatureStatistics holds (e.g. one filled in another thread "
          "or process): the same sums as adding its images here. ValueError if the channels "
          "differ.")
      .def(
          "add",
          [](FeatureStatistics& s, const ArrayLike& features) {
            const FeatureImage f = features_arg(features, "features", false);
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(adding());
            s.add(f.mat());
          },
          py::arg("features"),
          "Adds every pixel of `features` (H x W x n or N x n); ValueError if n differs from "
          "the images before.")
      .def_property_readonly("count", &FeatureStatistics::count, "Pixels added.")
      .def("scaler", &FeatureStatistics::scaler, py::arg("names"),
           "The FeatureScaler of everything added; ValueError if nothing was, or the names do "
           "not match the channels.");
}

}  // namespace smoothbeta::python
