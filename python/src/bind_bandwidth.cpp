// bandwidth.hpp: learning the precisions by leave-one-out (Sec. 3.3, Eq. 10). The options are
// keyword arguments whose defaults are BandwidthOptions' own; the search runs without the GIL
// and stops on Ctrl-C (KeyboardInterrupt) at its next poll, leaving the model's precisions as
// they were.
#include "common.hpp"
#include "smoothbeta/bandwidth.hpp"

namespace smoothbeta::python {

namespace {

VectorXd optional_vector(const ArrayLike& value, const char* name) {
  return value.value.is_none() ? VectorXd() : vector_arg(value, name);
}

BandwidthOptions make_options(const std::string& loss, const ArrayLike& initial_precision,
                              const ArrayLike& lower_bound, const ArrayLike& upper_bound,
                              int max_evaluations, double relative_tolerance, double max_seconds,
                              int restarts, std::uint64_t seed, const std::string& method,
                              Index held_out, Index warm_start_trials, const std::string& prior,
                              double strength_lower, bool balance_classes) {
  BandwidthOptions o;
  o.loss = parse_loss(loss);
  o.initial_precision = optional_vector(initial_precision, "initial_precision");
  o.lower_bound = optional_vector(lower_bound, "lower_bound");
  o.upper_bound = optional_vector(upper_bound, "upper_bound");
  o.max_evaluations = max_evaluations;
  o.relative_tolerance = relative_tolerance;
  o.max_seconds = max_seconds;
  o.restarts = restarts;
  o.seed = seed;
  o.method = parse_search_method(method);
  o.held_out = held_out;
  o.warm_start_trials = warm_start_trials;
  o.prior = parse_prior_mode(prior);
  o.strength_lower = strength_lower;
  o.balance_classes = balance_classes;
  return o;
}

// The keyword arguments of the options, with BandwidthOptions' defaults.
#define SMOOTHBETA_BANDWIDTH_ARGS                                                                \
  py::kw_only(), py::arg("loss") = to_string(BandwidthOptions{}.loss),                           \
                 py::arg("initial_precision") = py::none(), py::arg("lower_bound") = py::none(), \
                 py::arg("upper_bound") = py::none(),                                            \
                 py::arg("max_evaluations") = BandwidthOptions{}.max_evaluations,                \
                 py::arg("relative_tolerance") = BandwidthOptions{}.relative_tolerance,          \
                 py::arg("max_seconds") = BandwidthOptions{}.max_seconds,                        \
                 py::arg("restarts") = BandwidthOptions{}.restarts,                              \
                 py::arg("seed") = BandwidthOptions{}.seed,                                      \
                 py::arg("method") = to_string(BandwidthOptions{}.method),                       \
                 py::arg("held_out") = BandwidthOptions{}.held_out,                              \
                 py::arg("warm_start_trials") = BandwidthOptions{}.warm_start_trials,            \
                 py::arg("prior") = to_string(BandwidthOptions{}.prior),                         \
                 py::arg("strength_lower") = BandwidthOptions{}.strength_lower,                  \
                 py::arg("balance_classes") = BandwidthOptions{}.balance_classes

template <class Model>
void def_learn(py::module_& m) {
  m.def(
      "learn_precision",
      [](Model& model, const std::string& loss, const ArrayLike& initial_precision,
         const ArrayLike& lower_bound, const ArrayLike& upper_bound, int max_evaluations,
         double relative_tolerance, double max_seconds, int restarts, std::uint64_t seed,
         const std::string& method, Index held_out, Index warm_start_trials,
         const std::string& prior, double strength_lower, bool balance_classes) {
        const BandwidthOptions options =
            make_options(loss, initial_precision, lower_bound, upper_bound, max_evaluations,
                         relative_tolerance, max_seconds, restarts, seed, method, held_out,
                         warm_start_trials, prior, strength_lower, balance_classes);
        return interruptible([&] { return learn_precision(model, options); });
      },
      py::arg("model"), SMOOTHBETA_BANDWIDTH_ARGS,
      "Finds the precisions minimising the leave-one-out loss over w >= 0 (bound-constrained "
      "L-BFGS; features whose best precision is 0 are switched off exactly), sets them on the "
      "model and returns the search's summary. Precisions and bounds are in feature units; "
      "None: the defaults (bandwidth.hpp). `restarts` extra starts are drawn from `seed`. Needs "
      "at least 2 trials. `method`: 'exact', 'staged' (for many trials: an exact start on "
      "`warm_start_trials` of them, refined on `held_out` held-out trials predicted from all) or "
      "'auto' (exact up to 3000 trials). `prior`: 'fixed' (the model's, the paper's), "
      "'learned' (its parameters learned with the precisions, and under the pseudo-likelihood "
      "of trials with several counts the count weight too) or 'adaptive' (strength times a "
      "logistic regression's mean; bandwidth.hpp), set on the model, its strength at least "
      "`strength_lower`. `balance_classes`: weight the loss so that every outcome class "
      "counts for the same total (for rare successes). Runs without the GIL; "
      "Ctrl-C stops it with KeyboardInterrupt and the model keeps its precisions.");
}

}  // namespace

void bind_bandwidth(py::module_& m) {
  py::class_<BandwidthOptions>(m, "BandwidthOptions",
                               "The precision search's options (learn_precision's keywords), "
                               "as a learner keeps them.")
      .def(py::init([](const std::string& loss, const ArrayLike& initial_precision,
                       const ArrayLike& lower_bound, const ArrayLike& upper_bound,
                       int max_evaluations, double relative_tolerance, double max_seconds,
                       int restarts, std::uint64_t seed, const std::string& method, Index held_out,
                       Index warm_start_trials, const std::string& prior, double strength_lower,
                       bool balance_classes) {
             return make_options(loss, initial_precision, lower_bound, upper_bound, max_evaluations,
                                 relative_tolerance, max_seconds, restarts, seed, method, held_out,
                                 warm_start_trials, prior, strength_lower, balance_classes);
           }),
           SMOOTHBETA_BANDWIDTH_ARGS)
      .def_property(
          "loss", [](const BandwidthOptions& o) { return std::string(to_string(o.loss)); },
          [](BandwidthOptions& o, const std::string& loss) { o.loss = parse_loss(loss); })
      .def_readwrite("initial_precision", &BandwidthOptions::initial_precision)
      .def_readwrite("lower_bound", &BandwidthOptions::lower_bound)
      .def_readwrite("upper_bound", &BandwidthOptions::upper_bound)
      .def_readwrite("max_evaluations", &BandwidthOptions::max_evaluations)
      .def_readwrite("relative_tolerance", &BandwidthOptions::relative_tolerance)
      .def_readwrite("max_seconds", &BandwidthOptions::max_seconds)
      .def_readwrite("restarts", &BandwidthOptions::restarts)
      .def_readwrite("seed", &BandwidthOptions::seed)
      .def_property(
          "method", [](const BandwidthOptions& o) { return std::string(to_string(o.method)); },
          [](BandwidthOptions& o, const std::string& m) { o.method = parse_search_method(m); })
      .def_readwrite("held_out", &BandwidthOptions::held_out)
      .def_readwrite("warm_start_trials", &BandwidthOptions::warm_start_trials)
      .def_property(
          "prior", [](const BandwidthOptions& o) { return std::string(to_string(o.prior)); },
          [](BandwidthOptions& o, const std::string& p) { o.prior = parse_prior_mode(p); })
      .def_readwrite("prior_lower", &BandwidthOptions::prior_lower)
      .def_readwrite("prior_upper", &BandwidthOptions::prior_upper)
      .def_readwrite("weight_lower", &BandwidthOptions::weight_lower)
      .def_readwrite("weight_upper", &BandwidthOptions::weight_upper)
      .def_readwrite("strength_lower", &BandwidthOptions::strength_lower)
      .def_readwrite("balance_classes", &BandwidthOptions::balance_classes)
      .def("validate", &BandwidthOptions::validate, py::arg("dims"),
           "ValueError naming the bad option.");

  py::class_<BandwidthSummary>(m, "BandwidthSummary", "What a precision search found.")
      .def_readonly("precision", &BandwidthSummary::precision, "The result, in feature units.")
      .def_readonly("loss", &BandwidthSummary::loss, "The loss at `precision`.")
      .def_readonly("initial_loss", &BandwidthSummary::initial_loss, "The loss at the first start.")
      .def_readonly("evaluations", &BandwidthSummary::evaluations,
                    "Loss and gradient evaluations over all starts.")
      .def_readonly("iterations", &BandwidthSummary::iterations,
                    "Evaluations of the winning start.")
      .def_readonly("termination", &BandwidthSummary::termination,
                    "Why the winning start's search stopped.")
      .def_readonly("active", &BandwidthSummary::active, "Features with precision > 0.")
      .def_readonly("start_losses", &BandwidthSummary::start_losses,
                    "The final loss of every start, in order.")
      .def_property_readonly(
          "loss_name",
          [](const BandwidthSummary& s) { return std::string(to_string(s.loss_kind)); })
      .def_readonly("balanced", &BandwidthSummary::balanced,
                    "Whether the loss was weighted by class (balance_classes).")
      .def_property_readonly(
          "method", [](const BandwidthSummary& s) { return std::string(to_string(s.method)); },
          "'exact' or 'staged': how the search evaluated the loss.")
      .def_readonly("loss_rows", &BandwidthSummary::loss_rows,
                    "The trials `loss` averages over: all of them where it is exact.")
      .def_readonly("held_out", &BandwidthSummary::held_out,
                    "Staged: the held-out trials of its second stage (0 for exact).")
      .def_readonly("warm_start_trials", &BandwidthSummary::warm_start_trials,
                    "Staged: the trials of its first stage (0 for exact).")
      .def_readonly("held_out_loss", &BandwidthSummary::held_out_loss,
                    "Staged: the second stage's loss at the result.")
      .def_readonly("entered", &BandwidthSummary::entered,
                    "Staged: features switched on by its gradient checks.")
      .def_property_readonly(
          "prior_mode",
          [](const BandwidthSummary& s) { return std::string(to_string(s.prior_mode)); })
      .def_readonly("prior", &BandwidthSummary::prior,
                    "The prior's parameters at `precision` (learned, or the model's).")
      .def_readonly("count_weight", &BandwidthSummary::count_weight,
                    "The weight of every trial's counts at `precision` (learned, or the model's).")
      .def_readonly("prior_strength", &BandwidthSummary::prior_strength,
                    "The adaptive prior's strength (prior='adaptive'; else 0).")
      .def("brief_report", &BandwidthSummary::brief_report,
           "One line: the loss, its start, the evaluations, why it stopped, the active count.")
      .def("full_report", &BandwidthSummary::full_report, py::arg("feature_names"),
           "The brief report, then one line per active feature (name and precision).")
      .def("__repr__",
           [](const BandwidthSummary& s) { return "<BandwidthSummary: " + s.brief_report() + ">"; })
      .def(py::pickle(
          [](const BandwidthSummary& s) {
            return py::make_tuple(
                s.precision, s.loss, s.initial_loss, s.evaluations, s.iterations, s.termination,
                s.active, s.start_losses, std::string(to_string(s.loss_kind)),
                std::string(to_string(s.method)), s.loss_rows, s.held_out, s.warm_start_trials,
                s.held_out_loss, s.entered, std::string(to_string(s.prior_mode)), s.prior,
                s.count_weight, s.balanced);
          },
          [](const py::tuple& t) {
            // 9 entries: pickled before the staged search (issue 14), an exact search; 15:
            // before the learned prior, a fixed one; 18: before the class-balanced loss.
            if (t.size() != 9 && t.size() != 15 && t.size() != 18 && t.size() != 19)
              throw std::invalid_argument("not a pickled BandwidthSummary");
            BandwidthSummary s;
            s.precision = t[0].cast<VectorXd>();
            s.loss = t[1].cast<double>();
            s.initial_loss = t[2].cast<double>();
            s.evaluations = t[3].cast<int>();
            s.iterations = t[4].cast<int>();
            s.termination = t[5].cast<std::string>();
            s.active = t[6].cast<std::vector<Index>>();
            s.start_losses = t[7].cast<std::vector<double>>();
            s.loss_kind = parse_loss(t[8].cast<std::string>());
            if (t.size() >= 15) {
              s.method = parse_search_method(t[9].cast<std::string>());
              s.loss_rows = t[10].cast<Index>();
              s.held_out = t[11].cast<Index>();
              s.warm_start_trials = t[12].cast<Index>();
              s.held_out_loss = t[13].cast<double>();
              s.entered = t[14].cast<int>();
            }
            if (t.size() >= 18) {
              s.prior_mode = parse_prior_mode(t[15].cast<std::string>());
              s.prior = t[16].cast<VectorXd>();
              s.count_weight = t[17].cast<double>();
            }
            if (t.size() == 19) s.balanced = t[18].cast<bool>();
            return s;
          }));

  def_learn<SmoothedBeta>(m);
  def_learn<SmoothedDirichlet>(m);
  m.def("default_precision", &default_precision, py::arg("dims"),
        "3 / d for each of d standardised features: a typical kernel between two trials is then "
        "exp(-3) in any dimension.");
  m.def(
      "active_precision_report",
      [](const ArrayLike& precision, const std::vector<std::string>& names) {
        return active_precision_report(vector_arg(precision, "precision"), names);
      },
      py::arg("precision"), py::arg("feature_names") = std::vector<std::string>{});
}

}  // namespace smoothbeta::python
