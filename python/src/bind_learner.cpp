// learner.hpp: the active-learning loop as one object: ask where to try next (Eq. 11), tell
// what happened (durable in the store on return), relearn the precisions (Eq. 10) on a schedule.
#include "asked_pools.hpp"
#include "common.hpp"
#include "smoothbeta/learner.hpp"

namespace smoothbeta::python {

namespace {

// The learner with the pools its asks cached (asked_pools.hpp).
struct LearnerHandle {
  ActiveLearner learner;
  AskedPools pools;
};

}  // namespace

void bind_learner(py::module_& m) {
  py::class_<LearnerOptions>(m, "LearnerOptions", "The learner's schedule and choices.")
      .def(py::init([](Index relearn_every, bool relearn_in_tell, const BandwidthOptions& bandwidth,
                       const std::string& batch, double lease_seconds, std::size_t max_cached_pools,
                       std::uint64_t seed) {
             LearnerOptions o;
             o.relearn_every = relearn_every;
             o.relearn_in_tell = relearn_in_tell;
             o.bandwidth = bandwidth;
             o.batch = batch_arg(batch);
             o.lease_seconds = lease_seconds;
             o.max_cached_pools = max_cached_pools;
             o.seed = seed;
             o.validate();
             return o;
           }),
           py::kw_only(), py::arg("relearn_every") = LearnerOptions{}.relearn_every,
           py::arg("relearn_in_tell") = LearnerOptions{}.relearn_in_tell,
           py::arg("bandwidth") = BandwidthOptions{}, py::arg("batch") = "greedy",
           py::arg("lease_seconds") = LearnerOptions{}.lease_seconds,
           py::arg("max_cached_pools") = LearnerOptions{}.max_cached_pools,
           py::arg("seed") = LearnerOptions{}.seed)
      .def_readonly("relearn_every", &LearnerOptions::relearn_every)
      .def_readonly("relearn_in_tell", &LearnerOptions::relearn_in_tell)
      .def_readonly("bandwidth", &LearnerOptions::bandwidth)
      .def_readonly("lease_seconds", &LearnerOptions::lease_seconds)
      .def_readonly("max_cached_pools", &LearnerOptions::max_cached_pools)
      .def_readonly("seed", &LearnerOptions::seed);

  py::class_<Choice>(m, "Choice", "A candidate handed out by an ask.")
      .def_readonly("trial", &Choice::trial, "The reservation's id, for tell().")
      .def_readonly("index", &Choice::index, "The pool row.")
      .def_readonly("score", &Choice::score, "The criterion's value when it was chosen.")
      .def("__repr__", [](const Choice& c) {
        return "Choice(trial=" + std::to_string(c.trial) + ", index=" + std::to_string(c.index) +
               ", score=" + py::repr(py::float_(c.score)).cast<std::string>() + ")";
      });
  py::class_<TellResult>(m, "TellResult", "What a tell did.")
      .def_readonly("trial", &TellResult::trial)
      .def_readonly("status", &TellResult::status)
      .def_readonly("search", &TellResult::search,
                    "The precision search this tell ran (None if none).");

  py::class_<LearnerHandle>(
      m, "ActiveLearner",
      "Ask where to try next, tell what happened, never lose a trial: every trial is in the "
      "store before tell() returns, and a learner built on a store that holds trials rebuilds "
      "its model from them. Every random choice derives from options.seed (learner.hpp).")
      .def(py::init([](const SmoothedBeta& model, const Criterion& criterion,
                       const LearnerOptions& options, std::shared_ptr<TrialStore> store) {
             py::gil_scoped_release release;
             return std::make_unique<LearnerHandle>(
                 LearnerHandle{ActiveLearner(model, criterion, options, std::move(store)), {}});
           }),
           py::arg("model"), py::arg("criterion") = Criterion::expected_improvement(),
           py::arg("options") = LearnerOptions{}, py::arg("store") = nullptr,
           "model: the features, prior and starting precisions (and first trials, if the store "
           "is empty); store: None for a MemoryTrialStore.")
      .def(
          "ask",
          [](LearnerHandle& h, const py::object& pool, Index count, const py::object& where) {
            bool once = false;
            const auto rows = h.pools.rows(pool, once);
            const AskHooks hooks = ask_hooks(where);
            std::vector<Choice> out =
                interruptible([&] { return h.learner.ask(*rows, count, hooks); });
            h.pools.used(rows, once, h.learner);
            return out;
          },
          py::arg("pool"), py::arg("count") = 1, py::arg("where") = py::none(),
          "Chooses, reserves and returns `count` candidates of `pool` (a Pool, whose posterior "
          "stays cached between asks, or an array, used once). `where`: a function of the pool "
          "row giving what the reservation records (JSON text).")
      .def(
          "tell",
          [](LearnerHandle& h, TrialId trial, double successes, double failures) {
            return interruptible([&] { return h.learner.tell(trial, successes, failures); });
          },
          py::arg("trial"), py::arg("successes"), py::arg("failures"),
          "The outcome of an asked trial, durable on return; the same again is a no-op.")
      .def(
          "tell",
          [](LearnerHandle& h, const ArrayLike& x, double successes, double failures,
             const std::string& where) {
            const VectorXd point = vector_arg(x, "x");
            return interruptible([&] { return h.learner.tell(point, successes, failures, where); });
          },
          py::arg("x"), py::arg("successes"), py::arg("failures"), py::arg("where") = "",
          "A trial made without asking.")
      .def("relearn_due", [](const LearnerHandle& h) { return h.learner.relearn_due(); })
      .def("relearn",
           [](LearnerHandle& h) { return interruptible([&] { return h.learner.relearn(); }); })
      .def("sync",
           [](LearnerHandle& h) {
             py::gil_scoped_release release;
             h.learner.sync();
           })
      .def_property_readonly(
          "model", [](const LearnerHandle& h) { return h.learner.model(); },
          "A copy of the model now.")
      .def_property_readonly("criterion",
                             [](const LearnerHandle& h) { return h.learner.criterion(); })
      .def_property_readonly("options", [](const LearnerHandle& h) { return h.learner.options(); })
      .def_property_readonly("last_search",
                             [](const LearnerHandle& h) { return h.learner.last_search(); })
      .def_property_readonly("searched_at",
                             [](const LearnerHandle& h) { return h.learner.searched_at(); });
}

}  // namespace smoothbeta::python
