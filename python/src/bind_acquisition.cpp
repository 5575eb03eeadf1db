// acquisition.hpp: the active-learning criteria (Sec. 4, Table 1, Eq. 12-13). A criterion can
// be given by name wherever one is taken ("ei", "ucb:0.9", ...), as on the command line.
#include "common.hpp"
#include "smoothbeta/acquisition.hpp"

namespace smoothbeta::python {

void bind_acquisition(py::module_& m) {
  py::class_<Criterion>(m, "Criterion",
                        "The value I(alpha, beta) of trying a point whose success probability "
                        "has the posterior Be(alpha, beta) (Table 1). Made from a name "
                        "(Criterion('ei')) or by the static constructors.")
      .def(py::init(&parse_criterion), py::arg("name"),
           "By name: random, mean, entropy, variance, ei (Eq. 12), ei-extreme (Eq. 13), "
           "thompson, ucb (level 0.95) or ucb:<level>.")
      .def_static("random", &Criterion::random, "A constant: the seeded tie-break picks.")
      .def_static("mean", &Criterion::mean, "alpha / (alpha + beta): exploitation (Eq. 14).")
      .def_static("entropy", &Criterion::entropy, "The Beta's differential entropy (Table 1).")
      .def_static("variance", &Criterion::variance, "The Beta's variance (Table 1).")
      .def_static("expected_improvement", &Criterion::expected_improvement,
                  "mean * variance (Eq. 12).")
      .def_static("extreme_improvement", &Criterion::extreme_improvement,
                  "|mean - 0.5| * variance (Eq. 13).")
      .def_static("thompson", &Criterion::thompson, "One seeded draw from Be(alpha, beta).")
      .def_static("upper_bound", &Criterion::upper_bound, py::arg("level") = 0.95,
                  "The `level` quantile of Be(alpha, beta).")
      .def_static("custom", &Criterion::custom, py::arg("name"), py::arg("function"),
                  "A function of (alpha, beta) -> float, called in the order of the points "
                  "(it may keep state). A NaN it returns is a ValueError.")
      .def_property_readonly("name", &Criterion::name)
      .def_property_readonly("level", &Criterion::level)
      .def_property_readonly("is_random_draw", &Criterion::is_random_draw)
      .def("__call__", &Criterion::operator(), py::arg("alpha"), py::arg("beta"),
           py::arg("seed") = 0, py::arg("index") = 0,
           "I at one Be(alpha, beta); (seed, index) choose a random criterion's draw.")
      .def(
          "score",
          [](const Criterion& c, const ArrayLike& alpha, const ArrayLike& beta,
             std::uint64_t seed) {
            const VectorXd a = vector_arg(alpha, "alpha"), b = vector_arg(beta, "beta");
            if (c.kind() == CriterionKind::kCustom) return c.score(a, b, seed);  // needs the GIL
            py::gil_scoped_release release;
            return c.score(a, b, seed);
          },
          py::arg("alpha"), py::arg("beta"), py::arg("seed") = 0,
          "I at every point i, point i drawing (thompson) from stream (seed, i).")
      .def("__repr__", [](const Criterion& c) { return "Criterion('" + c.name() + "')"; })
      .def(py::pickle(
          [](const Criterion& c) {
            if (c.kind() == CriterionKind::kCustom)
              throw py::type_error("a custom criterion cannot be pickled");
            return c.name();
          },
          [](const std::string& name) { return parse_criterion(name); }));
  py::implicitly_convertible<py::str, Criterion>();
  m.def("parse_criterion", &parse_criterion, py::arg("text"));
  m.def("criterion_names", &criterion_names, "The criteria's names, as Criterion(name) takes.");
}

}  // namespace smoothbeta::python
