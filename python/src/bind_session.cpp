// session.hpp: a durable ask/tell session in an SQLite file, shared by processes. A with-block
// (or close()) ends the session's connection before the object goes.
#include "common.hpp"
#include "session_handle.hpp"
#include "smoothbeta/session.hpp"

namespace smoothbeta::python {

namespace {

SessionOptions session_options(const std::string& criterion, Index relearn_every,
                               double lease_seconds, const std::string& batch,
                               const std::string& loss, std::uint64_t seed,
                               double busy_timeout_seconds, double yield_seconds) {
  SessionOptions o;
  o.criterion = criterion;
  o.relearn_every = relearn_every;
  o.lease_seconds = lease_seconds;
  o.batch = batch_arg(batch);
  o.loss = parse_loss(loss);
  o.seed = seed;
  o.store = sqlite_options(false, busy_timeout_seconds, yield_seconds);
  o.validate();
  return o;
}

#define SMOOTHBETA_SESSION_ARGS                                                         \
  py::kw_only(), py::arg("criterion") = SessionOptions{}.criterion,                     \
      py::arg("relearn_every") = SessionOptions{}.relearn_every,                        \
      py::arg("lease_seconds") = SessionOptions{}.lease_seconds,                        \
      py::arg("batch") = "greedy", py::arg("loss") = to_string(SessionOptions{}.loss), \
      py::arg("seed") = SessionOptions{}.seed, SMOOTHBETA_SQLITE_ARGS

}  // namespace

void bind_session(py::module_& m) {
  py::class_<SessionStatus>(m, "SessionStatus", "What a session holds now.")
      .def_readonly("trials", &SessionStatus::trials)
      .def_readonly("successes", &SessionStatus::successes)
      .def_readonly("failures", &SessionStatus::failures)
      .def_readonly("pending", &SessionStatus::pending)
      .def_readonly("features", &SessionStatus::features)
      .def_readonly("precision", &SessionStatus::precision)
      .def_readonly("active", &SessionStatus::active)
      .def_readonly("loss", &SessionStatus::loss)
      .def_readonly("loss_name", &SessionStatus::loss_name)
      .def_readonly("learned", &SessionStatus::learned)
      .def_readonly("searched_at", &SessionStatus::searched_at)
      .def_readonly("relearn_due", &SessionStatus::relearn_due)
      .def_readonly("criterion", &SessionStatus::criterion)
      .def_readonly("relearn_every", &SessionStatus::relearn_every)
      .def_readonly("seed", &SessionStatus::seed)
      .def_readonly("lease_seconds", &SessionStatus::lease_seconds);

  py::class_<SessionHandle>(
      m, "Session",
      "A durable ask/tell session (session.hpp): the learner's trials and settings live in an "
      "SQLite file, so a run survives a crash and several processes can share it. The same "
      "file works with `smoothbeta session` on the command line.")
      .def_static(
          "create",
          [](const std::string& path, const SmoothedBeta& model, const std::string& criterion,
             Index relearn_every, double lease_seconds, const std::string& batch,
             const std::string& loss, std::uint64_t seed, double busy_timeout_seconds,
             double yield_seconds, const std::optional<Standardization>& standardization) {
            const SessionOptions o =
                session_options(criterion, relearn_every, lease_seconds, batch, loss, seed,
                                busy_timeout_seconds, yield_seconds);
            py::gil_scoped_release release;
            return std::make_unique<SessionHandle>(Session::create(
                path, model, o, standardization ? *standardization : Standardization{}));
          },
          py::arg("path"), py::arg("model"), SMOOTHBETA_SESSION_ARGS,
          py::arg("standardization") = py::none(),
          "A new session file (FileError if it exists) for `model`: its features' names, prior "
          "and precisions; its trials, if any, become the log's first.")
      .def_static(
          "create",
          [](const std::string& path, const std::vector<std::string>& feature_names,
             const std::string& criterion, Index relearn_every, double lease_seconds,
             const std::string& batch, const std::string& loss, std::uint64_t seed,
             double busy_timeout_seconds, double yield_seconds) {
            const SessionOptions o =
                session_options(criterion, relearn_every, lease_seconds, batch, loss, seed,
                                busy_timeout_seconds, yield_seconds);
            py::gil_scoped_release release;
            return std::make_unique<SessionHandle>(Session::create(path, feature_names, o));
          },
          py::arg("path"), py::arg("feature_names"), SMOOTHBETA_SESSION_ARGS,
          "A new session over features of these names, prior Be(1, 1), precisions "
          "default_precision(d).")
      .def_static(
          "open",
          [](const std::string& path, bool read_only, double busy_timeout_seconds,
             double yield_seconds) {
            const SqliteStoreOptions o =
                sqlite_options(read_only, busy_timeout_seconds, yield_seconds);
            py::gil_scoped_release release;
            return std::make_unique<SessionHandle>(Session::open(path, o));
          },
          py::arg("path"), py::kw_only(), py::arg("read_only") = false, SMOOTHBETA_SQLITE_ARGS,
          "An existing session, its model rebuilt from the log.")
      .def(
          "ask",
          [](SessionHandle& h, const py::object& pool, Index count,
             const std::optional<double>& lease_seconds, const py::object& where) {
            Session& s = h.get();
            bool once = false;
            const auto rows = h.pools.rows(pool, once);
            const AskHooks hooks = ask_hooks(where);
            std::vector<Choice> out =
                interruptible([&] { return s.ask(*rows, count, lease_seconds, hooks); });
            h.pools.used(rows, once, s.learner());
            return out;
          },
          py::arg("pool"), py::arg("count") = 1, py::arg("lease_seconds") = py::none(),
          py::arg("where") = py::none(),
          "Chooses, reserves and returns `count` candidates of `pool` (rows: the session's "
          "features in order; a Pool stays cached between asks), relearning first if due.")
      .def(
          "tell",
          [](SessionHandle& h, TrialId trial, double successes, double failures) {
            Session& s = h.get();
            py::gil_scoped_release release;
            return s.tell(trial, successes, failures);
          },
          py::arg("trial"), py::arg("successes"), py::arg("failures"),
          "The outcome of an asked trial, durable on return; the same again is a no-op.")
      .def(
          "tell",
          [](SessionHandle& h, const ArrayLike& x, double successes, double failures,
             const std::string& where) {
            Session& s = h.get();
            const VectorXd point = vector_arg(x, "x");
            py::gil_scoped_release release;
            return s.tell(point, successes, failures, where);
          },
          py::arg("x"), py::arg("successes"), py::arg("failures"), py::arg("where") = "",
          "A trial made without asking (the session's features, in order).")
      .def("status",
           [](SessionHandle& h) {
             Session& s = h.get();
             py::gil_scoped_release release;
             return s.status();
           })
      .def(
          "export_trials",
          [](SessionHandle& h, const std::string& csv_path) {
            Session& s = h.get();
            py::gil_scoped_release release;
            s.export_trials(csv_path);
          },
          py::arg("csv_path"), "The trials as the CSV `smoothbeta fit` reads (atomically).")
      .def_property_readonly(
          "model",
          [](SessionHandle& h) {
            Session& s = h.get();
            py::gil_scoped_release release;
            return s.model();
          },
          "A copy of the model now (trials told by other processes included).")
      .def("metadata",
           [](SessionHandle& h) {
             Session& s = h.get();
             py::gil_scoped_release release;
             return s.metadata();
           })
      .def("standardization", [](SessionHandle& h) { return h.get().standardization(); })
      .def(
          "set_standardization",
          [](SessionHandle& h, const Standardization& st) { h.get().set_standardization(st); },
          py::arg("standardization"))
      .def_property_readonly("path", [](SessionHandle& h) { return h.get().path(); })
      .def_property_readonly("closed", [](const SessionHandle& h) { return !h.session; })
      .def(
          "close", [](SessionHandle& h) { h.session.reset(); },
          "Ends the connection to the file (every told trial is already on disk).")
      .def("__enter__", [](SessionHandle& h) -> SessionHandle& { return h; })
      .def("__exit__", [](SessionHandle& h, const py::args&) { h.session.reset(); });
}

}  // namespace smoothbeta::python
