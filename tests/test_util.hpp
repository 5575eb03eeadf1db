// Helpers shared by the tests: seeded random data and comparisons. Nothing here calls the code
// under test, so a test that uses them still compares against an independent computation.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace smoothbeta::testing {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// n x d, entries uniform in [lo, hi).
RowMatrix random_matrix(Eigen::Index n, Eigen::Index d, std::uint64_t seed, double lo = 0.0,
                        double hi = 1.0);

// |a - b| / max(|a|, |b|, tiny); 0 when both are 0.
double relative_error(double a, double b);
// The largest relative_error over the entries.
double max_relative_error(const Eigen::Ref<const Eigen::MatrixXd>& a,
                          const Eigen::Ref<const Eigen::MatrixXd>& b);

// A small CSV reader for test fixtures, independent of the library's own (csv.cpp): a header
// row of names, then numbers. Throws std::runtime_error on anything unexpected.
struct Table {
  std::vector<std::string> header;
  RowMatrix values;
  Eigen::Index column(const std::string& name) const;  // throws if absent
};
Table read_table(const std::string& path);

// A fresh, empty temporary directory for one test (removed by the OS, not by the test).
std::string temp_dir(const std::string& tag);

}  // namespace smoothbeta::testing
