// experiments/: the paper's sine (Sec. 6.1) and controller (Sec. 6.2) experiments, as
// `smoothbeta experiment sine|controller` runs them: seeded, CSV files and figures into a folder,
// a progress line per step through an optional callback, and Ctrl-C between steps and inside
// every precision search. The grasping experiments need folders of views and the simulated
// hand's oracle, which the command line sets up (`smoothbeta experiment grasp-*`).
#include <ostream>
#include <streambuf>

#include "common.hpp"

#ifdef SMOOTHBETA_PYTHON_HAVE_EXPERIMENTS
#include "controller.hpp"
#include "sine.hpp"
#endif

namespace smoothbeta::python {

#ifdef SMOOTHBETA_PYTHON_HAVE_EXPERIMENTS
namespace {

// An ostream that hands every whole line to a function (the experiments write progress to an
// ostream, the command line's stderr).
class LineBuffer : public std::streambuf {
 public:
  explicit LineBuffer(std::function<void(const std::string&)> line) : line_(std::move(line)) {}

 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return 0;
    if (c == '\n') {
      const std::string line = std::move(text_);
      text_.clear();
      line_(line);
    } else {
      text_.push_back(static_cast<char>(c));
    }
    return c;
  }

 private:
  std::function<void(const std::string&)> line_;
  std::string text_;
};

experiments::ExperimentOptions experiment_options(const std::string& out_dir, int runs, int queries,
                                                  std::uint64_t seed, bool plots) {
  experiments::ExperimentOptions o;
  o.out_dir = out_dir;
  o.runs = runs;
  o.queries = queries;
  o.seed = seed;
  o.plots = plots;
  return o;
}

// Runs `body(options)` with progress lines to `progress` (None: none), interruptibly.
template <class Body>
void run_with_progress(experiments::ExperimentOptions options, const py::object& progress,
                       Body&& body) {
  const auto callback = progress_callback(progress);
  LineBuffer buffer(callback);
  std::ostream stream(&buffer);
  // An exception from the callback passes through the stream (which would otherwise swallow it
  // into its badbit) and ends the run.
  stream.exceptions(std::ios::badbit);
  if (callback) options.progress = &stream;
  interruptible([&] {
    body(options);
    return 0;
  });
}

#define SMOOTHBETA_EXPERIMENT_ARGS                                                              \
  py::arg("out_dir"), py::kw_only(), py::arg("runs") = 0, py::arg("queries") = 0,               \
                                     py::arg("seed") = experiments::ExperimentOptions{}.seed,   \
                                     py::arg("plots") = experiments::ExperimentOptions{}.plots, \
                                     py::arg("progress") = py::none()

}  // namespace
#endif

void bind_experiments(py::module_& m) {
#ifdef SMOOTHBETA_PYTHON_HAVE_EXPERIMENTS
  py::module_ e = m.def_submodule(
      "experiments", "The paper's sine and controller experiments (smoothbeta experiment).");
  const experiments::SineOptions sine;
  e.def(
      "run_sine",
      [](const std::string& out_dir, int runs, int queries, std::uint64_t seed, bool plots,
         const py::object& progress, double c, double precision, int relearn_every) {
        experiments::SineOptions s;
        s.c = c;
        s.precision = precision;
        s.relearn_every = relearn_every;
        run_with_progress(experiment_options(out_dir, runs, queries, seed, plots), progress,
                          [&](const experiments::ExperimentOptions& o) { run_sine(o, s); });
      },
      SMOOTHBETA_EXPERIMENT_ARGS, py::arg("c") = sine.c, py::arg("precision") = sine.precision,
      py::arg("relearn_every") = sine.relearn_every,
      "Sec. 6.1 (Figs. 1, 2, 5, 6): p(x) = (1 + sin(c x)) / 2 learned by each criterion; runs "
      "and queries 0 take the experiment's defaults. Writes its CSV files (and figures unless "
      "plots=False) into out_dir, as `smoothbeta experiment sine` does.");
  const experiments::ControllerOptions controller;
  e.def(
      "run_controller",
      [](const std::string& out_dir, int runs, int queries, std::uint64_t seed, bool plots,
         const py::object& progress, double precision, int relearn_every) {
        experiments::ControllerOptions c;
        c.precision = precision;
        c.relearn_every = relearn_every;
        run_with_progress(experiment_options(out_dir, runs, queries, seed, plots), progress,
                          [&](const experiments::ExperimentOptions& o) { run_controller(o, c); });
      },
      SMOOTHBETA_EXPERIMENT_ARGS, py::arg("precision") = controller.precision,
      py::arg("relearn_every") = controller.relearn_every,
      "Sec. 6.2 (Fig. 7): learning controller parameters (Eq. 14), as `smoothbeta experiment "
      "controller` does.");
#else
  (void)m;
#endif
}

}  // namespace smoothbeta::python
