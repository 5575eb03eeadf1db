// store.hpp and store_sqlite.hpp: where trials are kept. A store is shared (a learner and the
// caller may both hold it); every write is durable when the call returns.
#include "common.hpp"
#include "session_handle.hpp"
#include "smoothbeta/store.hpp"
#include "smoothbeta/store_sqlite.hpp"

namespace smoothbeta::python {

void bind_store(py::module_& m) {
  py::class_<Trial>(m, "Trial", "A trial whose outcome is known.")
      .def(py::init(
               [](const ArrayLike& x, double successes, double failures, const std::string& where) {
                 return Trial{0, vector_arg(x, "x"), successes, failures, where};
               }),
           py::arg("x"), py::arg("successes"), py::arg("failures"), py::arg("where") = "")
      .def_readonly("id", &Trial::id)
      .def_readonly("x", &Trial::x)
      .def_readonly("successes", &Trial::successes)
      .def_readonly("failures", &Trial::failures)
      .def_readonly("where", &Trial::where, "Where it was made (JSON text by convention).");
  py::class_<Reservation>(m, "Reservation", "A candidate handed out by an ask, not yet told.")
      .def(py::init([](const ArrayLike& x, const std::string& where, double score) {
             return Reservation{0, vector_arg(x, "x"), where, score, 0.0};
           }),
           py::arg("x"), py::arg("where") = "", py::arg("score") = 0.0)
      .def_readonly("id", &Reservation::id)
      .def_readonly("x", &Reservation::x)
      .def_readonly("where", &Reservation::where)
      .def_readonly("score", &Reservation::score)
      .def_readonly("expires", &Reservation::expires, "Seconds since the Unix epoch.");
  py::enum_<RecordStatus>(m, "RecordStatus")
      .value("RECORDED", RecordStatus::kRecorded)
      .value("ALREADY_RECORDED", RecordStatus::kAlreadyRecorded);

  py::class_<TrialStore, std::shared_ptr<TrialStore>>(
      m, "TrialStore",
      "Where a learner keeps its trials: ids, reservations with leases, outcomes, settings.")
      .def_property_readonly("dims", &TrialStore::dims)
      .def("reserve", &TrialStore::reserve, py::arg("candidates"), py::arg("lease_seconds"),
           py::call_guard<py::gil_scoped_release>())
      .def("record", &TrialStore::record, py::arg("id"), py::arg("successes"), py::arg("failures"),
           py::call_guard<py::gil_scoped_release>(),
           "The outcome of reserved trial `id`, durable on return.")
      .def("append", &TrialStore::append, py::arg("trial"),
           py::call_guard<py::gil_scoped_release>(),
           "A trial made without a reservation; returns its new id.")
      .def("told_count", &TrialStore::told_count, py::call_guard<py::gil_scoped_release>())
      .def("told", &TrialStore::told, py::arg("first") = 0,
           py::call_guard<py::gil_scoped_release>(), "The trials told, in the order told.")
      .def(
          "pending",
          [](const TrialStore& s, const std::optional<double>& now) {
            py::gil_scoped_release release;
            return s.pending(now ? *now : store_clock_now());
          },
          py::arg("now") = py::none(), "Reservations not told whose lease runs past `now`.")
      .def("setting", &TrialStore::setting, py::arg("key"),
           py::call_guard<py::gil_scoped_release>())
      .def("set_setting", &TrialStore::set_setting, py::arg("key"), py::arg("value"),
           py::call_guard<py::gil_scoped_release>())
      .def("exclusive", &TrialStore::exclusive, py::arg("body"),
           "Runs body() holding the store's write lock; what it wrote is undone if it raises.");

  py::class_<MemoryTrialStore, TrialStore, std::shared_ptr<MemoryTrialStore>>(
      m, "MemoryTrialStore", "Trials in memory: for experiments, tests and benchmarks.")
      .def(py::init<Index>(), py::arg("dims"))
      .def(
          "copy", [](const MemoryTrialStore& s) { return std::make_shared<MemoryTrialStore>(s); },
          "An independent snapshot.");

  py::class_<SqliteTrialStore, TrialStore, std::shared_ptr<SqliteTrialStore>>(
      m, "SqliteTrialStore",
      "Trials in an SQLite file that survives crashes and is shared by processes.")
      .def_static(
          "create",
          [](const std::string& path, Index dims, double busy_timeout_seconds,
             double yield_seconds) {
            const SqliteStoreOptions o = sqlite_options(false, busy_timeout_seconds, yield_seconds);
            py::gil_scoped_release release;
            return std::shared_ptr<SqliteTrialStore>(SqliteTrialStore::create(path, dims, o));
          },
          py::arg("path"), py::arg("dims"), py::kw_only(), SMOOTHBETA_SQLITE_ARGS,
          "A new store file (FileError if `path` exists).")
      .def_static(
          "open",
          [](const std::string& path, bool read_only, double busy_timeout_seconds,
             double yield_seconds) {
            const SqliteStoreOptions o =
                sqlite_options(read_only, busy_timeout_seconds, yield_seconds);
            py::gil_scoped_release release;
            return std::shared_ptr<SqliteTrialStore>(SqliteTrialStore::open(path, o));
          },
          py::arg("path"), py::kw_only(), py::arg("read_only") = SqliteStoreOptions{}.read_only,
          SMOOTHBETA_SQLITE_ARGS)
      .def_property_readonly("path", &SqliteTrialStore::path);
  m.def("store_clock_now", &store_clock_now, "Seconds since the Unix epoch (leases' clock).");
}

}  // namespace smoothbeta::python
