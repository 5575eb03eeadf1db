// model.hpp: the smoothed Beta model (Eq. 6-8) and its Dirichlet form (Eq. 9). Queries pass
// without copies and are computed without the GIL; the posterior's arrays are views of memory
// the returned object owns. Models pickle and copy through the versioned bytes of model files
// (model_file.hpp), so a pickle is also a valid .sbm file's content.
#include <chrono>
#include <sstream>

#include "common.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/model_file.hpp"

namespace smoothbeta::python {

namespace {

// The adaptive prior as a dict (None without one): strength, features, center, scale,
// coefficients ((M - 1) x (features + 1)), penalty, and where the regression is trusted:
// reach, base (M rates) and reference (r x features; None for all three when trusted
// everywhere).
py::object adaptive_dict(const AdaptivePrior* a) {
  if (a == nullptr) return py::none();
  py::dict d;
  d["strength"] = a->strength;
  d["features"] = a->mean.features;
  d["center"] = a->mean.center;
  d["scale"] = a->mean.scale;
  d["coefficients"] = a->mean.coefficients;
  d["penalty"] = a->mean.lambda;
  const bool everywhere = a->mean.reference.rows() == 0;
  d["reach"] = everywhere ? py::object(py::none()) : py::cast(a->mean.reach);
  d["base"] = everywhere ? py::object(py::none()) : py::cast(a->mean.base);
  d["reference"] = everywhere ? py::object(py::none()) : py::cast(a->mean.reference);
  return std::move(d);
}

constexpr const char* kAdaptivePriorDoc =
    "The adaptive prior (learn_precision(prior='adaptive')) as a dict: strength, features, "
    "center, scale, coefficients, penalty, and where its regression is trusted: reach, base "
    "(the classes' overall rates, the prior mean far from every trial) and reference (the "
    "standardised features of the trials it was fitted to); None with a constant prior.";

// The prior at each row of `queries` (m x M), for both models' prior_at.
RowMatrix prior_rows(const SmoothedDirichlet& engine, const ArrayLike& queries) {
  const Rows q = rows_arg(queries, "queries");
  return engine.prior_at(q.view());
}

}  // namespace

namespace {

py::bytes to_bytes(const SmoothedDirichlet& engine, ModelKind kind) {
  std::string bytes;
  {
    py::gil_scoped_release release;
    bytes = serialize_model(engine, kind, {});
  }
  return py::bytes(bytes);
}

LoadedModel from_bytes(const py::bytes& data, const char* source) {
  std::string bytes = data;
  py::gil_scoped_release release;
  return deserialize_model(bytes, source);
}

SmoothedBeta beta_from_bytes(const py::bytes& data) {
  LoadedModel loaded = from_bytes(data, "<bytes>");
  if (loaded.kind != ModelKind::kBeta)
    throw std::invalid_argument("the bytes hold a Dirichlet model, not a beta model");
  return SmoothedBeta(std::move(loaded.engine));
}

SmoothedDirichlet dirichlet_from_bytes(const py::bytes& data) {
  LoadedModel loaded = from_bytes(data, "<bytes>");
  if (loaded.kind != ModelKind::kDirichlet)
    throw std::invalid_argument("the bytes hold a beta model, not a Dirichlet model");
  return std::move(loaded.engine);
}

std::string shape_text(const char* type, Index size, Index dims) {
  std::ostringstream out;
  out << type << "(" << size << (size == 1 ? " trial" : " trials") << ", " << dims
      << (dims == 1 ? " feature" : " features") << ")";
  return out.str();
}

// The credible interval of every point, as two arrays; GIL released, polled for Ctrl-C.
py::tuple intervals(const BetaPosterior& p, double level) {
  VectorXd lower(p.size()), upper(p.size());
  interruptible([&] {
    for (Index i = 0; i < p.size(); ++i) {
      if ((i & 1023) == 0) throw_if_interrupted();
      const Interval in = p.at(i).credible_interval(level);
      lower(i) = in.lower;
      upper(i) = in.upper;
    }
    return 0;
  });
  return py::make_tuple(py::cast(std::move(lower)), py::cast(std::move(upper)));
}

}  // namespace

void bind_model(py::module_& m) {
  py::class_<BetaPosterior>(m, "BetaPosterior",
                            "The Beta posterior Be(alpha_i, beta_i) at each of m query points "
                            "(Eq. 7-8). alpha and beta are read-only views of its own memory.")
      .def(py::init([](const ArrayLike& alpha, const ArrayLike& beta) {
             BetaPosterior p{vector_arg(alpha, "alpha"), vector_arg(beta, "beta")};
             if (p.alpha.size() != p.beta.size())
               throw std::invalid_argument("alpha and beta must have the same length");
             return p;
           }),
           py::arg("alpha"), py::arg("beta"))
      .def_property_readonly(
          "alpha", [](const BetaPosterior& p) -> const VectorXd& { return p.alpha; },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "beta", [](const BetaPosterior& p) -> const VectorXd& { return p.beta; },
          py::return_value_policy::reference_internal)
      .def("__len__", &BetaPosterior::size)
      .def("at", &BetaPosterior::at, py::arg("i"), "Point i's posterior as a BetaDist.")
      .def("mean", &BetaPosterior::mean, "alpha / (alpha + beta): the predicted success.")
      .def("variance", &BetaPosterior::variance)
      .def("interval", &intervals, py::arg("level") = 0.95,
           "The equal-tailed credible interval of every point holding `level` of its mass, as "
           "(lower, upper) arrays.");

  py::class_<SmoothedDirichlet>(
      m, "SmoothedDirichlet",
      "The Dirichlet posterior of M outcome classes over d features (Eq. 9): at a query x, "
      "alpha_j(x) = prior_j + sum_i K(x, x_i) counts_ij.")
      .def(py::init([](const ArrayLike& precision, const ArrayLike& prior) {
             return SmoothedDirichlet(vector_arg(precision, "precision"),
                                      vector_arg(prior, "prior"));
           }),
           py::arg("precision"), py::arg("prior"),
           "An empty model (the prior everywhere): d precisions >= 0, M >= 2 prior parameters.")
      .def(py::init([](const ArrayLike& trials, const ArrayLike& counts, const ArrayLike& precision,
                       const ArrayLike& prior) {
             return SmoothedDirichlet(
                 rows_arg(trials, "trials").view(), rows_arg(counts, "counts").view(),
                 vector_arg(precision, "precision"), vector_arg(prior, "prior"));
           }),
           py::arg("trials"), py::arg("counts"), py::arg("precision"), py::arg("prior"),
           "trials: n x d finite features; counts: n x M, >= 0, every row summing to > 0.")
      .def(
          "add",
          [](SmoothedDirichlet& self, const ArrayLike& x, const ArrayLike& counts) {
            const Rows xs = rows_arg(x, "x", 1), cs = rows_arg(counts, "counts", 1);
            self.add(xs.view(), cs.view());
          },
          py::arg("x"), py::arg("counts"),
          "Appends trials: x (n x d, or d values for one) with their counts (n x M, or M). "
          "Every row is checked first, so a bad one leaves the model as it was.")
      .def(
          "posterior",
          [](const SmoothedDirichlet& self, const ArrayLike& queries, Index query_tile) {
            const Rows q = rows_arg(queries, "queries");
            KernelSumOptions options;
            options.query_tile = query_tile;
            return interruptible([&] { return self.posterior(q.view(), options); });
          },
          py::arg("queries"), py::arg("query_tile") = KernelSumOptions{}.query_tile,
          "The m x M Dirichlet parameters at each query row (m x d).")
      .def_property_readonly("dims", &SmoothedDirichlet::dims)
      .def_property_readonly("classes", &SmoothedDirichlet::classes)
      .def_property_readonly("size", &SmoothedDirichlet::size)
      .def("__len__", &SmoothedDirichlet::size)
      .def_property_readonly("trials", &SmoothedDirichlet::trials,
                             py::return_value_policy::reference_internal,
                             "The n x d trials (a read-only view of the model's memory).")
      .def_property_readonly("counts", &SmoothedDirichlet::counts,
                             py::return_value_policy::reference_internal)
      .def_property(
          "precision", [](const SmoothedDirichlet& s) { return s.precision(); },
          [](SmoothedDirichlet& s, const ArrayLike& p) {
            s.set_precision(vector_arg(p, "precision"));
          },
          "The kernel's precisions w_k = 1 / bandwidth_k^2 (0 switches a feature off).")
      .def_property_readonly("prior", &SmoothedDirichlet::prior)
      .def_property_readonly("count_weight", &SmoothedDirichlet::count_weight,
                             "The weight of every trial's counts in Eq. 7 (1: the paper's model).")
      .def_property_readonly(
          "adaptive_prior",
          [](const SmoothedDirichlet& s) { return adaptive_dict(s.adaptive_prior()); },
          kAdaptivePriorDoc)
      .def("prior_at", &prior_rows, py::arg("queries"), "The prior at each query row (m x M).")
      .def(
          "set_prior",
          [](SmoothedDirichlet& s, const ArrayLike& prior, double count_weight) {
            s.set_prior(vector_arg(prior, "prior"), count_weight);
          },
          py::arg("prior"), py::arg("count_weight") = 1.0,
          "M prior parameters > 0 and a count weight in (0, 2^53] (ValueError otherwise).")
      .def_property("feature_names", &SmoothedDirichlet::feature_names,
                    &SmoothedDirichlet::set_feature_names)
      .def(
          "to_bytes", [](const SmoothedDirichlet& s) { return to_bytes(s, ModelKind::kDirichlet); },
          "The model as a model file's bytes (model_file.hpp).")
      .def_static("from_bytes", &dirichlet_from_bytes, py::arg("data"))
      .def("__repr__",
           [](const SmoothedDirichlet& s) {
             return shape_text("SmoothedDirichlet", s.size(), s.dims());
           })
      .def(py::pickle([](const SmoothedDirichlet& s) { return to_bytes(s, ModelKind::kDirichlet); },
                      [](const py::bytes& b) { return dirichlet_from_bytes(b); }));

  py::class_<SmoothedBeta>(
      m, "SmoothedBeta",
      "The binary model of Eq. 6-8: at a query x the posterior of the success probability is "
      "Be(alpha0 + sum_i K(x, x_i) S_i, beta0 + sum_i K(x, x_i) U_i), S and U the successes and "
      "failures of trial i, K the kernel of Eq. 4-5.")
      .def(py::init([](const ArrayLike& precision, double alpha0, double beta0) {
             return SmoothedBeta(vector_arg(precision, "precision"), alpha0, beta0);
           }),
           py::arg("precision"), py::arg("alpha0") = 1.0, py::arg("beta0") = 1.0,
           "An empty model (the prior everywhere): d precisions >= 0, prior Be(alpha0, beta0).")
      .def(py::init([](const ArrayLike& trials, const ArrayLike& successes,
                       const ArrayLike& failures, const ArrayLike& precision, double alpha0,
                       double beta0) {
             return SmoothedBeta(rows_arg(trials, "trials").view(),
                                 vector_arg(successes, "successes"),
                                 vector_arg(failures, "failures"),
                                 vector_arg(precision, "precision"), alpha0, beta0);
           }),
           py::arg("trials"), py::arg("successes"), py::arg("failures"), py::arg("precision"),
           py::arg("alpha0") = 1.0, py::arg("beta0") = 1.0,
           "trials: n x d finite features; successes, failures: n counts >= 0 (real, so "
           "fractional counts are allowed), each trial's sum > 0.")
      .def(
          "add",
          [](SmoothedBeta& self, const ArrayLike& x, const ArrayLike& successes,
             const ArrayLike& failures) {
            const Rows xs = rows_arg(x, "x", 1);
            // Two numbers: one trial. Arrays: one count per row of x.
            const bool one = py::array::ensure(successes.value).ndim() == 0 &&
                             py::array::ensure(failures.value).ndim() == 0;
            if (one) {
              if (xs.rows() != 1)
                throw std::invalid_argument(
                    "x has " + std::to_string(xs.rows()) +
                    " rows: give successes and failures as arrays of one count per row");
              self.add(xs.view().row(0).transpose(), successes.value.cast<double>(),
                       failures.value.cast<double>());
            } else {
              self.add(xs.view(), vector_arg(successes, "successes"),
                       vector_arg(failures, "failures"));
            }
          },
          py::arg("x"), py::arg("successes"), py::arg("failures"),
          "Appends trials without refitting: x (n x d) with arrays of n successes and failures, "
          "or one trial (d values) with two numbers. Every row is checked first, so a bad one "
          "leaves the model as it was.")
      .def(
          "posterior",
          [](const SmoothedBeta& self, const ArrayLike& queries, Index query_tile) {
            const Rows q = rows_arg(queries, "queries");
            KernelSumOptions options;
            options.query_tile = query_tile;
            return interruptible([&] { return self.posterior(q.view(), options); });
          },
          py::arg("queries"), py::arg("query_tile") = KernelSumOptions{}.query_tile,
          "The posterior at each query row (m x d; a C-contiguous float64 array is read where it "
          "lies). Computed without the GIL, in parallel, the same whatever the thread count.")
      .def(
          "posterior_at",
          [](const SmoothedBeta& self, const ArrayLike& x) {
            return self.posterior_at(vector_arg(x, "x"));
          },
          py::arg("x"), "The posterior at one point, as a BetaDist.")
      .def_property_readonly("dims", &SmoothedBeta::dims)
      .def_property_readonly("size", &SmoothedBeta::size)
      .def("__len__", &SmoothedBeta::size)
      .def_property_readonly("alpha0", &SmoothedBeta::alpha0)
      .def_property_readonly("beta0", &SmoothedBeta::beta0)
      .def_property_readonly("count_weight", &SmoothedBeta::count_weight,
                             "The weight of every trial's counts in Eq. 7 (1: the paper's model).")
      .def_property_readonly(
          "adaptive_prior", [](const SmoothedBeta& s) { return adaptive_dict(s.adaptive_prior()); },
          kAdaptivePriorDoc)
      .def(
          "prior_at",
          [](const SmoothedBeta& s, const ArrayLike& queries) {
            return prior_rows(s.engine(), queries);
          },
          py::arg("queries"),
          "The prior at each query row (m x 2: alpha, beta; with an adaptive prior r m(x) and "
          "r (1 - m(x)), else alpha0 and beta0 everywhere).")
      .def("set_prior", &SmoothedBeta::set_prior, py::arg("alpha0"), py::arg("beta0"),
           py::arg("count_weight") = 1.0,
           "Be(alpha0, beta0), both > 0, and a count weight in (0, 2^53] (ValueError otherwise).")
      .def_property_readonly("trials", &SmoothedBeta::trials,
                             py::return_value_policy::reference_internal,
                             "The n x d trials (a read-only view of the model's memory).")
      .def_property_readonly("successes", &SmoothedBeta::successes)
      .def_property_readonly("failures", &SmoothedBeta::failures)
      .def_property(
          "precision", [](const SmoothedBeta& s) { return s.precision(); },
          [](SmoothedBeta& s, const ArrayLike& p) { s.set_precision(vector_arg(p, "precision")); },
          "The kernel's precisions w_k = 1 / bandwidth_k^2 (0 switches a feature off).")
      .def_property("feature_names", &SmoothedBeta::feature_names, &SmoothedBeta::set_feature_names,
                    "The d features' names (x0, x1, ... unless set): saved with the model.")
      .def(
          "to_bytes", [](const SmoothedBeta& s) { return to_bytes(s.engine(), ModelKind::kBeta); },
          "The model as a model file's bytes (model_file.hpp).")
      .def_static("from_bytes", &beta_from_bytes, py::arg("data"))
      .def("__repr__",
           [](const SmoothedBeta& s) { return shape_text("SmoothedBeta", s.size(), s.dims()); })
      .def(py::pickle([](const SmoothedBeta& s) { return to_bytes(s.engine(), ModelKind::kBeta); },
                      [](const py::bytes& b) { return beta_from_bytes(b); }));

  // For bench/python_overhead.py: the seconds of each of `repeats` posterior calls made from
  // C++ on the same memory, the reference the Python call's overhead is measured against
  // (interruptibly: with the Ctrl-C check installed, as the Python call has it).
  m.def(
      "_time_posterior",
      [](const SmoothedBeta& model, const ArrayLike& queries, int repeats, bool interruptibly) {
        const Rows q = rows_arg(queries, "queries");
        std::vector<double> seconds;
        const auto run = [&] {
          for (int r = 0; r < repeats; ++r) {
            const auto start = std::chrono::steady_clock::now();
            const BetaPosterior p = model.posterior(q.view());
            seconds.push_back(
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
            if (p.size() != q.rows()) throw std::logic_error("posterior of the wrong size");
          }
          return 0;
        };
        if (interruptibly) {
          interruptible(run);
        } else {
          py::gil_scoped_release release;
          run();
        }
        return seconds;
      },
      py::arg("model"), py::arg("queries"), py::arg("repeats") = 1,
      py::arg("interruptibly") = false);
}

}  // namespace smoothbeta::python
