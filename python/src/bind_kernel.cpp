// kernel.hpp: the ARD Gaussian kernel (Eq. 4-5) and kernel-weighted sums (Eq. 7 without prior).
#include "common.hpp"

namespace smoothbeta::python {

void bind_kernel(py::module_& m) {
  m.def(
      "kernel",
      [](const ArrayLike& x, const ArrayLike& y, const ArrayLike& precision) {
        return kernel(vector_arg(x, "x"), vector_arg(y, "y"), vector_arg(precision, "precision"));
      },
      py::arg("x"), py::arg("y"), py::arg("precision"),
      "K(x, y) = exp(-1/2 sum_k w_k (x_k - y_k)^2) (Eq. 4), over the features with w_k > 0.");
  m.def(
      "active_features",
      [](const ArrayLike& precision) {
        return active_features(vector_arg(precision, "precision"));
      },
      py::arg("precision"), "The indices k with w_k > 0, in increasing order.");
  m.def(
      "kernel_weighted_sums",
      [](const ArrayLike& queries, const ArrayLike& trials, const ArrayLike& weights,
         const ArrayLike& precision, Index query_tile) {
        const Rows q = rows_arg(queries, "queries");
        const Rows t = rows_arg(trials, "trials");
        const Rows w = rows_arg(weights, "weights", -1);
        const VectorXd p = vector_arg(precision, "precision");
        KernelSumOptions options;
        options.query_tile = query_tile;
        return interruptible(
            [&] { return kernel_weighted_sums(q.view(), t.view(), w.view(), p, options); });
      },
      py::arg("queries"), py::arg("trials"), py::arg("weights"), py::arg("precision"),
      py::arg("query_tile") = KernelSumOptions{}.query_tile,
      "out[q, j] = sum_i K(queries[q], trials[i]) weights[i, j]: m x c for m queries, n trials "
      "and weights n x c (a 1-D array is one column). Computed without the GIL, in parallel; "
      "the result does not depend on the number of threads.");
}

}  // namespace smoothbeta::python
