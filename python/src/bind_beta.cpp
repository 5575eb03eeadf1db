// beta.hpp: the Beta and Dirichlet distributions (Eq. 1-2, Table 1), and seeds.hpp's streams.
#include "common.hpp"
#include "smoothbeta/beta.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::python {

void bind_beta(py::module_& m) {
  py::class_<BetaDist>(m, "BetaDist", "Be(p; alpha, beta), alpha > 0 and beta > 0.")
      .def(py::init<double, double>(), py::arg("alpha"), py::arg("beta"))
      .def_property_readonly("alpha", &BetaDist::alpha)
      .def_property_readonly("beta", &BetaDist::beta)
      .def("mean", &BetaDist::mean)
      .def("variance", &BetaDist::variance)
      .def("mode", &BetaDist::mode,
           "The location of the largest density (0, 1 or 0.5 where it is unbounded or flat).")
      .def("entropy", &BetaDist::entropy, "Differential entropy (Table 1).")
      .def("log_pdf", &BetaDist::log_pdf, py::arg("p"), "-inf outside [0, 1].")
      .def("cdf", &BetaDist::cdf, py::arg("p"))
      .def("quantile", &BetaDist::quantile, py::arg("q"))
      .def(
          "credible_interval",
          [](const BetaDist& d, double level) {
            const Interval i = d.credible_interval(level);
            return py::make_tuple(i.lower, i.upper);
          },
          py::arg("level") = 0.95,
          "The equal-tailed interval holding `level` of the mass, as (lower, upper).")
      .def(
          "sample",
          [](const BetaDist& d, std::size_t count, std::uint64_t seed) {
            const std::vector<double> draws = d.sample(count, seed);
            return py::array_t<double>(static_cast<py::ssize_t>(draws.size()), draws.data());
          },
          py::arg("count"), py::arg("seed") = 0,
          "`count` independent draws; the same seed gives the same draws on every platform.")
      .def("__repr__",
           [](const BetaDist& d) {
             return "BetaDist(alpha=" + py::repr(py::float_(d.alpha())).cast<std::string>() +
                    ", beta=" + py::repr(py::float_(d.beta())).cast<std::string>() + ")";
           })
      .def(py::pickle(
          [](const BetaDist& d) { return py::make_tuple(d.alpha(), d.beta()); },
          [](const py::tuple& t) { return BetaDist(t[0].cast<double>(), t[1].cast<double>()); }));

  py::class_<DirichletDist>(m, "DirichletDist",
                            "Dir(p; alpha_1..alpha_M), M >= 2, every alpha_j > 0 (Eq. 9).")
      .def(py::init(
               [](const ArrayLike& alpha) { return DirichletDist(vector_arg(alpha, "alpha")); }),
           py::arg("alpha"))
      .def_property_readonly("alpha", &DirichletDist::alpha)
      .def_property_readonly("classes", &DirichletDist::classes)
      .def("mean", &DirichletDist::mean)
      .def("variance", &DirichletDist::variance, "The marginal variance of each p_j.")
      .def("sample", &DirichletDist::sample, py::arg("count"), py::arg("seed") = 0,
           "`count` draws, one per row (count x M), each summing to 1.")
      .def(py::pickle([](const DirichletDist& d) { return py::make_tuple(d.alpha()); },
                      [](const py::tuple& t) { return DirichletDist(t[0].cast<VectorXd>()); }));

  m.def("mix64", &mix64, py::arg("x"), "SplitMix64's finaliser (seeds.hpp).");
  m.def("stream_seed", &stream_seed, py::arg("seed"), py::arg("index"),
        "The seed of stream `index` under `seed` (seeds.hpp): how every random choice of "
        "smoothbeta derives from one user seed.");
  m.def("uniform01", &uniform01, py::arg("seed"), py::arg("index"),
        "Draw `index` of stream `seed` as a uniform double in [0, 1).");
}

}  // namespace smoothbeta::python
