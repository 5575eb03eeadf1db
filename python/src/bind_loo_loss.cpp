// loo_loss.hpp: the leave-one-out losses of Sec. 3.3 (Eq. 10, footnote 1), named by the strings
// the command line takes ("least-squares", "pseudo-likelihood").
#include <optional>
#include <vector>

#include "common.hpp"
#include "smoothbeta/loo_loss.hpp"

namespace smoothbeta::python {

namespace {

VectorXd model_prior(const SmoothedBeta& m) { return Eigen::Vector2d(m.alpha0(), m.beta0()); }
VectorXd model_prior(const SmoothedDirichlet& m) { return m.prior(); }

template <class Model>
void def_loss(py::module_& m) {
  m.def(
      "loo_loss",
      [](const Model& model, const ArrayLike& precision, const std::string& loss, bool gradient,
         const std::optional<std::vector<Index>>& held_out, const ArrayLike& prior,
         std::optional<double> count_weight) {
        const VectorXd p = vector_arg(precision, "precision");
        const Loss kind = parse_loss(loss);
        const std::vector<Index> rows = held_out ? *held_out : std::vector<Index>{};
        if (held_out && rows.empty())
          throw std::invalid_argument("held_out: an empty list (None: every trial)");
        if (prior.value.is_none() && !count_weight)
          return interruptible([&] { return loo_loss(model, p, kind, gradient, rows); });
        const VectorXd a =
            prior.value.is_none() ? VectorXd(model_prior(model)) : vector_arg(prior, "prior");
        const double c = count_weight.value_or(model.count_weight());
        return interruptible([&] { return loo_loss(model, p, a, c, kind, gradient, rows); });
      },
      py::arg("model"), py::arg("precision"), py::arg("loss") = to_string(Loss::kLeastSquares),
      py::arg("gradient") = false, py::arg("held_out") = py::none(), py::kw_only(),
      py::arg("prior") = py::none(), py::arg("count_weight") = py::none(),
      "The leave-one-out loss of the model's trials at `precision` (the model's own precision "
      "is not used): a mean over the n trials, so it does not grow with n. With gradient=True "
      "also its analytic gradient. `held_out`: the trials (increasing indices) whose losses are "
      "averaged, each still predicted from all others (None: all; a random subset estimates "
      "the loss of many trials cheaply). `prior` (M values) and `count_weight`: evaluate at "
      "these instead of the model's (issue 15); the gradient then also has `prior_gradient` and "
      "`weight_gradient`. Needs at least 2 trials.");
}

}  // namespace

void bind_loo_loss(py::module_& m) {
  py::class_<LossValue>(m, "LossValue", "A loss and, when asked for, its gradient.")
      .def_readonly("value", &LossValue::value)
      .def_readonly("gradient", &LossValue::gradient,
                    "d loss / d precision in feature units (empty unless asked for).")
      .def_readonly("prior_gradient", &LossValue::prior_gradient,
                    "d loss / d prior parameter (with `prior` or `count_weight` given).")
      .def_readonly("weight_gradient", &LossValue::weight_gradient,
                    "d loss / d count weight (with `prior` or `count_weight` given).")
      .def("__repr__", [](const LossValue& v) {
        return "LossValue(value=" + py::repr(py::float_(v.value)).cast<std::string>() + ")";
      });
  m.attr("LOSSES") =
      py::make_tuple(to_string(Loss::kLeastSquares), to_string(Loss::kPseudoLikelihood));
  def_loss<SmoothedBeta>(m);
  def_loss<SmoothedDirichlet>(m);
}

}  // namespace smoothbeta::python
