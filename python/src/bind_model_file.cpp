// model_file.hpp: model files (.sbm) and what they carry beside the model. Files are written
// atomically; a damaged or foreign file raises smoothbeta.FileError (an OSError) naming it.
#include "common.hpp"
#include "smoothbeta/model_file.hpp"

namespace smoothbeta::python {

namespace {

const char* kind_name(ModelKind kind) { return kind == ModelKind::kBeta ? "beta" : "dirichlet"; }

// The model of a loaded file as the Python type of its kind.
py::object model_object(const LoadedModel& loaded) {
  if (loaded.kind == ModelKind::kBeta) return py::cast(SmoothedBeta(loaded.engine));
  return py::cast(loaded.engine);
}

}  // namespace

void bind_model_file(py::module_& m) {
  m.attr("MODEL_FORMAT_VERSION") = kModelFormatVersion;

  py::class_<Standardization>(m, "Standardization",
                              "How raw features were scaled for the model: feature k is "
                              "(raw_k - mean[k]) / sd[k], or raw_k - mean[k] where sd[k] is 0.")
      .def(py::init([](const ArrayLike& mean, const ArrayLike& sd) {
             return Standardization{vector_arg(mean, "mean"), vector_arg(sd, "sd")};
           }),
           py::arg("mean"), py::arg("sd"))
      .def(py::init<>())
      .def_readwrite("mean", &Standardization::mean)
      .def_readwrite("sd", &Standardization::sd)
      .def("empty", &Standardization::empty)
      .def("validate", &Standardization::validate, py::arg("dims"));

  py::class_<ModelMetadata>(m, "ModelMetadata",
                            "What a model file says about how the precisions were chosen and "
                            "how the features were scaled.")
      .def(py::init([](double loss, const std::string& loss_name, bool learned,
                       const Standardization& standardization, const std::string& prior) {
             return ModelMetadata{loss, loss_name, learned, standardization, prior};
           }),
           py::kw_only(), py::arg("loss") = ModelMetadata{}.loss,
           py::arg("loss_name") = ModelMetadata{}.loss_name,
           py::arg("learned") = ModelMetadata{}.learned,
           py::arg("standardization") = Standardization{}, py::arg("prior") = std::string())
      .def_readwrite("loss", &ModelMetadata::loss,
                     "Leave-one-out loss at the saved precisions (NaN if unknown).")
      .def_readwrite("loss_name", &ModelMetadata::loss_name)
      .def_readwrite("learned", &ModelMetadata::learned,
                     "Whether the precisions came from the precision search.")
      .def_readwrite("standardization", &ModelMetadata::standardization)
      .def_readwrite("prior", &ModelMetadata::prior,
                     "How the prior was chosen: 'fixed', 'learned', or '' (files before "
                     "format version 3).");

  py::class_<LoadedModel>(m, "LoadedModel", "A model file's content.")
      .def_property_readonly("model", &model_object,
                             "A SmoothedBeta or a SmoothedDirichlet, as the file says.")
      .def_property_readonly("kind", [](const LoadedModel& l) { return kind_name(l.kind); })
      .def_readonly("metadata", &LoadedModel::metadata)
      .def_readonly("format_version", &LoadedModel::format_version);

  m.def(
      "save_model",
      [](const std::string& path, const SmoothedBeta& model, const ModelMetadata& metadata) {
        py::gil_scoped_release release;
        save_model(path, model, metadata);
      },
      py::arg("path"), py::arg("model"), py::arg("metadata") = ModelMetadata{},
      "Writes a model file atomically (the file is whole or absent, never half-written).");
  m.def(
      "save_model",
      [](const std::string& path, const SmoothedDirichlet& model, const ModelMetadata& metadata) {
        py::gil_scoped_release release;
        save_model(path, model, metadata);
      },
      py::arg("path"), py::arg("model"), py::arg("metadata") = ModelMetadata{});
  m.def(
      "load_model",
      [](const std::string& path) {
        py::gil_scoped_release release;
        return load_model(path);
      },
      py::arg("path"),
      "Reads a model file with its metadata. FileError (an OSError) if it is missing, "
      "truncated, damaged, not a model, or written by a newer smoothbeta.");
  m.def(
      "load",
      [](const std::string& path) {
        std::optional<LoadedModel> loaded;
        {
          py::gil_scoped_release release;
          loaded.emplace(load_model(path));
        }
        return model_object(*loaded);
      },
      py::arg("path"), "The model of a model file: a SmoothedBeta or a SmoothedDirichlet.");
  m.def(
      "model_from_bytes",
      [](const py::bytes& data) {
        std::string bytes = data;
        py::gil_scoped_release release;
        return deserialize_model(bytes, "<bytes>");
      },
      py::arg("data"), "A model file's content from its bytes (as to_bytes() gives them).");
}

}  // namespace smoothbeta::python
