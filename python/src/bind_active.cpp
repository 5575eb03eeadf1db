// active.hpp: pool selection (Eq. 11) and the pool cache that keeps a pool's posterior up to
// date as trials arrive.
#include "common.hpp"
#include "pool.hpp"
#include "smoothbeta/active.hpp"

namespace smoothbeta::python {

namespace {

BatchMode parse_batch(const std::string& name) {
  if (name == "greedy") return BatchMode::kGreedy;
  if (name == "top") return BatchMode::kTop;
  throw std::invalid_argument("batch must be 'greedy' or 'top', not '" + name + "'");
}

SelectOptions select_options(Index count, const std::string& batch,
                             const std::vector<Index>& exclude, std::uint64_t seed) {
  SelectOptions o;
  o.count = count;
  o.batch = parse_batch(batch);
  o.exclude = exclude;
  o.seed = seed;
  return o;
}

#define SMOOTHBETA_SELECT_ARGS                                               \
  py::arg("criterion"), py::kw_only(),                                       \
      py::arg("count") = SelectOptions{}.count, py::arg("batch") = "greedy", \
      py::arg("exclude") = std::vector<Index>{}, py::arg("seed") = SelectOptions{}.seed

}  // namespace

BatchMode batch_arg(const std::string& name) { return parse_batch(name); }

void bind_active(py::module_& m) {
  py::class_<Pool>(m, "Pool",
                   "Candidates (m x d, the model's features) copied once into memory the "
                   "library keeps: the pools that PoolCache, ActiveLearner.ask and Session.ask "
                   "cache a posterior of. Pass the same Pool again and the cached posterior is "
                   "brought up to date at O(m) per new trial instead of recomputed.")
      .def(py::init([](const ArrayLike& rows) { return Pool(rows_arg(rows, "rows")); }),
           py::arg("rows"))
      .def_property_readonly(
          "rows", [](const Pool& p) -> const RowMatrix& { return *p.rows; },
          py::return_value_policy::reference_internal, "The candidates (read-only).")
      .def("__len__", [](const Pool& p) { return p.rows->rows(); })
      .def("__repr__", [](const Pool& p) {
        return "Pool(" + std::to_string(p.rows->rows()) + " x " + std::to_string(p.rows->cols()) +
               ")";
      });

  py::class_<OwnedPoolCache>(m, "PoolCache",
                             "The posterior of a fixed pool, kept up to date with a model: "
                             "sync() adds the trials that arrived since at O(m * active "
                             "features) each (Eq. 7), and recomputes everything when the "
                             "precisions, the prior or the model changed otherwise.")
      .def(py::init([](const SmoothedBeta& model, const py::object& pool) {
             std::shared_ptr<const RowMatrix> rows = py::isinstance<Pool>(pool)
                                                         ? pool.cast<const Pool&>().rows
                                                         : Pool(rows_arg(pool, "pool")).rows;
             py::gil_scoped_release release;
             return std::make_unique<OwnedPoolCache>(model, std::move(rows));
           }),
           py::arg("model"), py::arg("pool"), "pool: a Pool, or an array (copied once).")
      .def(
          "sync",
          [](OwnedPoolCache& c, const SmoothedBeta& model) {
            py::gil_scoped_release release;
            c.cache.sync(model);
          },
          py::arg("model"))
      .def_property_readonly("size", [](const OwnedPoolCache& c) { return c.cache.size(); })
      .def("__len__", [](const OwnedPoolCache& c) { return c.cache.size(); })
      .def_property_readonly("dims", [](const OwnedPoolCache& c) { return c.cache.dims(); })
      .def_property_readonly("trials_seen",
                             [](const OwnedPoolCache& c) { return c.cache.trials_seen(); })
      .def_property_readonly("precision",
                             [](const OwnedPoolCache& c) { return c.cache.precision(); })
      .def_property_readonly(
          "pool", [](const OwnedPoolCache& c) -> const RowMatrix& { return c.cache.pool(); },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "alpha", [](const OwnedPoolCache& c) -> const VectorXd& { return c.cache.alpha(); },
          py::return_value_policy::reference_internal)
      .def_property_readonly(
          "beta", [](const OwnedPoolCache& c) -> const VectorXd& { return c.cache.beta(); },
          py::return_value_policy::reference_internal)
      .def("posterior", [](const OwnedPoolCache& c) { return c.cache.posterior(); })
      .def(
          "accumulate",
          [](const OwnedPoolCache& c, const ArrayLike& x, double s, double f,
             Eigen::Ref<VectorXd> alpha, Eigen::Ref<VectorXd> beta) {
            const VectorXd point = vector_arg(x, "x");
            py::gil_scoped_release release;
            c.cache.accumulate(point, s, f, alpha, beta);
          },
          py::arg("x"), py::arg("s"), py::arg("f"), py::arg("alpha").noconvert(),
          py::arg("beta").noconvert(),
          "Adds K(pool_i, x) s to alpha[i] and K(pool_i, x) f to beta[i] in place (writable "
          "float64 arrays of the pool's size): a trial the cache does not hold, as a batch's "
          "fantasised outcome.");

  py::class_<Selection>(m, "Selection", "What select() chose.")
      .def_readonly("indices", &Selection::indices, "The chosen pool rows, in the order chosen.")
      .def_readonly("scores", &Selection::scores, "The score of each when it was chosen.")
      .def_readonly("pool_scores", &Selection::pool_scores,
                    "Every candidate's score before the first choice.");

  m.def(
      "select",
      [](const OwnedPoolCache& cache, const Criterion& criterion, Index count,
         const std::string& batch, const std::vector<Index>& exclude, std::uint64_t seed) {
        const SelectOptions o = select_options(count, batch, exclude, seed);
        if (criterion.kind() == CriterionKind::kCustom) return select(cache.cache, criterion, o);
        py::gil_scoped_release release;
        return select(cache.cache, criterion, o);
      },
      py::arg("cache"), SMOOTHBETA_SELECT_ARGS,
      "Eq. 11 over a cached pool: the `count` candidates of largest criterion value, never the "
      "same twice nor an excluded row; batch 'greedy' adds each choice's expected outcome as a "
      "fantasy trial before choosing the next, 'top' takes the best of one scoring. `seed` "
      "breaks ties (a draw, not the pool order) and seeds random criteria.");
  m.def(
      "select",
      [](const SmoothedBeta& model, const ArrayLike& pool, const Criterion& criterion, Index count,
         const std::string& batch, const std::vector<Index>& exclude, std::uint64_t seed) {
        const Pool rows(rows_arg(pool, "pool"));
        const SelectOptions o = select_options(count, batch, exclude, seed);
        if (criterion.kind() == CriterionKind::kCustom)
          return select(model, *rows.rows, criterion, o);
        py::gil_scoped_release release;
        return select(model, *rows.rows, criterion, o);
      },
      py::arg("model"), py::arg("pool"), SMOOTHBETA_SELECT_ARGS,
      "The same for a pool used once (copied into a cache for the call).");
  m.def(
      "seeded_argmax",
      [](const ArrayLike& scores, std::uint64_t seed) {
        return seeded_argmax(vector_arg(scores, "scores"), seed);
      },
      py::arg("scores"), py::arg("seed") = 0,
      "The index of the largest score; among equal largest, one drawn from `seed`.");
}

}  // namespace smoothbeta::python
