// Pool selection (Eq. 11), the pool cache and batches, against full recomputations by the
// model and against the criteria's formulas written out here.
#include "smoothbeta/active.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <map>
#include <set>
#include <stdexcept>

#include "test_util.hpp"

namespace smoothbeta {
namespace {

using testing::max_relative_error;
using testing::random_matrix;

// A model of n trials over d = 4 features, the third switched off, outcomes 0/1 drawn from a
// smooth function so that posteriors differ from point to point.
SmoothedBeta random_model(Index n, std::uint64_t seed) {
  const RowMatrix x = random_matrix(n, 4, seed);
  const RowMatrix u = random_matrix(n, 1, seed + 1);
  VectorXd s(n), f(n);
  for (Index i = 0; i < n; ++i) {
    s(i) = u(i, 0) < 0.5 * (1 + std::sin(6 * x(i, 0))) ? 1.0 : 0.0;
    f(i) = 1.0 - s(i);
  }
  return SmoothedBeta(x, s, f, Eigen::Vector4d(30, 12, 0, 5), 1.0, 2.0);
}

double variance_of(double a, double b) { return a * b / ((a + b) * (a + b) * (a + b + 1)); }

void expect_cache_equals_model(const PoolCache& cache, const SmoothedBeta& model,
                               const RowMatrix& pool) {
  const BetaPosterior full = model.posterior(pool);
  EXPECT_LT(max_relative_error(cache.alpha(), full.alpha), 1e-12);
  EXPECT_LT(max_relative_error(cache.beta(), full.beta), 1e-12);
  EXPECT_EQ(cache.trials_seen(), model.size());
}

TEST(PoolCache, AnySequenceOfAddsEqualsAFullRecompute) {
  const RowMatrix pool = random_matrix(1003, 4, 7, -0.1, 1.1);  // not a whole number of vectors
  SmoothedBeta model = random_model(0, 1);
  PoolCache cache(model, pool);
  expect_cache_equals_model(cache, model, pool);  // the prior everywhere
  const SmoothedBeta source = random_model(60, 2);
  Index next = 0;
  for (const Index step : {1, 1, 3, 1, 10, 2, 20, 1, 21}) {
    model.add(source.trials().middleRows(next, step), source.successes().segment(next, step),
              source.failures().segment(next, step));
    next += step;
    cache.sync(model);
    expect_cache_equals_model(cache, model, pool);
  }
  ASSERT_EQ(next, 60);
  // Fractional counts too.
  model.add(Eigen::Vector4d(0.5, 0.5, 9.0, 0.5), 0.3, 1.7);
  cache.sync(model);
  expect_cache_equals_model(cache, model, pool);
}

TEST(PoolCache, NewPrecisionsOrAnotherModelRebuild) {
  const RowMatrix pool = random_matrix(500, 4, 8);
  SmoothedBeta model = random_model(30, 3);
  PoolCache cache(model, pool);
  model.set_precision(Eigen::Vector4d(0, 50, 3, 0));  // other features, one newly active
  cache.sync(model);
  EXPECT_EQ(cache.precision(), model.precision());
  expect_cache_equals_model(cache, model, pool);
  // A different model with more trials than the cache has seen: not an extension of it.
  SmoothedBeta other = random_model(40, 4);
  other.set_precision(model.precision());
  cache.sync(other);
  expect_cache_equals_model(cache, other, pool);
  // A shrunk one.
  cache.sync(random_model(5, 5));
  expect_cache_equals_model(cache, random_model(5, 5), pool);
}

TEST(PoolCache, AccumulateAddsOneKernelWeightedTrial) {
  const RowMatrix pool = random_matrix(77, 4, 9);
  const SmoothedBeta model = random_model(10, 6);
  const PoolCache cache(model, pool);
  VectorXd a = VectorXd::Zero(77), b = VectorXd::Constant(77, 1.0);
  const Eigen::Vector4d x(0.3, 0.6, 123.0, 0.1);
  cache.accumulate(x, 0.25, 2.0, a, b);
  for (Index i = 0; i < 77; ++i) {
    const double k = kernel(pool.row(i).transpose(), x, model.precision());
    EXPECT_NEAR(a(i), 0.25 * k, 1e-15);
    EXPECT_NEAR(b(i), 1.0 + 2.0 * k, 1e-14);
  }
  VectorXd a2 = VectorXd::Zero(77), b2 = VectorXd::Zero(77);
  cache.accumulate_at(5, 1.0, 0.0, a2, b2);
  EXPECT_DOUBLE_EQ(a2(5), 1.0);
  EXPECT_EQ(b2.norm(), 0.0);
  EXPECT_THROW(cache.accumulate_at(77, 1, 0, a2, b2), std::invalid_argument);
  EXPECT_THROW(cache.accumulate(x, -1, 0, a2, b2), std::invalid_argument);
  VectorXd short_array = VectorXd::Zero(3);
  EXPECT_THROW(cache.accumulate(x, 1, 0, short_array, b2), std::invalid_argument);
}

TEST(PoolCache, RefusesNonFiniteValuesOnlyInFeaturesTheModelUses) {
  const SmoothedBeta model = random_model(10, 6);
  RowMatrix pool = random_matrix(20, 4, 10);
  pool(3, 2) = std::nan("");  // feature 2 is switched off
  EXPECT_NO_THROW(PoolCache cache(model, pool));
  pool(4, 1) = INFINITY;
  try {
    PoolCache cache(model, pool);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("pool row 4"), std::string::npos) << e.what();
  }
  const RowMatrix narrow = random_matrix(5, 3, 1);
  EXPECT_THROW(PoolCache(model, narrow), std::invalid_argument);
  // The check runs in parallel; the error still names the first bad row, on any thread count.
  RowMatrix large = random_matrix(30011, 4, 12);
  large(20000, 0) = std::nan("");
  large(9000, 3) = -INFINITY;
  for (const int threads : {1, 2}) {
    omp_set_num_threads(threads);
    try {
      PoolCache cache(model, large);
      FAIL() << "no exception";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("pool row 9000: feature 3"), std::string::npos)
          << e.what();
    }
  }
}

TEST(PoolCache, DoesNotDependOnTheThreadCount) {
  const RowMatrix pool = random_matrix(30011, 4, 11);
  SmoothedBeta model = random_model(20, 7);
  const SmoothedBeta more = random_model(25, 8);
  omp_set_num_threads(1);
  PoolCache one(model, pool);
  omp_set_num_threads(2);
  PoolCache two(model, pool);
  model.add(more.trials(), more.successes(), more.failures());
  omp_set_num_threads(1);
  one.sync(model);
  omp_set_num_threads(2);
  two.sync(model);
  EXPECT_TRUE(one.alpha() == two.alpha());
  EXPECT_TRUE(one.beta() == two.beta());
}

TEST(SeededArgmax, PicksTheLargestAndBreaksTiesByTheSeed) {
  EXPECT_EQ(seeded_argmax(Eigen::Vector4d(1, 5, 2, 4), 0), 1);
  const Eigen::VectorXd tied = (Eigen::VectorXd(6) << 3, 1, 3, 3, -1, 3).finished();
  std::map<Index, int> count;
  for (std::uint64_t seed = 0; seed < 4000; ++seed) {
    const Index i = seeded_argmax(tied, seed);
    EXPECT_EQ(seeded_argmax(tied, seed), i);
    ++count[i];
  }
  EXPECT_EQ(count.size(), 4u);  // only the four tied, never another
  for (const Index i : {0, 2, 3, 5}) EXPECT_NEAR(count[i], 1000, 4 * std::sqrt(750.0)) << i;
  EXPECT_THROW(seeded_argmax(Eigen::Vector2d(1, std::nan("")), 0), std::invalid_argument);
  EXPECT_THROW(seeded_argmax(Eigen::VectorXd(0), 0), std::invalid_argument);
}

TEST(Select, SinglePickIsTheArgmaxOfTheCriterion) {
  const RowMatrix pool = random_matrix(400, 4, 12);
  const SmoothedBeta model = random_model(30, 9);
  const BetaPosterior post = model.posterior(pool);
  Index best = 0;
  for (Index i = 1; i < pool.rows(); ++i)
    if (variance_of(post.alpha(i), post.beta(i)) > variance_of(post.alpha(best), post.beta(best)))
      best = i;
  const Selection sel = select(model, pool, Criterion::variance());
  ASSERT_EQ(sel.indices.size(), 1u);
  EXPECT_EQ(sel.indices[0], best);
  ASSERT_EQ(sel.pool_scores.size(), 400);
  for (Index i = 0; i < 400; i += 37)
    EXPECT_NEAR(sel.pool_scores(i), variance_of(post.alpha(i), post.beta(i)), 1e-15);
  EXPECT_EQ(sel.scores[0], sel.pool_scores(best));
}

TEST(Select, GreedyBatchAddsTheFantasyOfEachChoice) {
  const RowMatrix pool = random_matrix(300, 4, 13);
  SmoothedBeta model = random_model(15, 10);
  const PoolCache cache(model, pool);
  SelectOptions options;
  options.count = 6;
  options.seed = 4;
  const Selection batch = select(cache, Criterion::extreme_improvement(), options);
  ASSERT_EQ(batch.indices.size(), 6u);
  EXPECT_EQ(std::set<Index>(batch.indices.begin(), batch.indices.end()).size(), 6u);
  options.count = 1;
  EXPECT_EQ(select(cache, Criterion::extreme_improvement(), options).indices[0],
            batch.indices[0]);
  // Each next choice is the single choice of the model with the fantasies added.
  for (std::size_t k = 0; k + 1 < batch.indices.size(); ++k) {
    const Index j = batch.indices[k];
    const BetaDist before = model.posterior_at(pool.row(j).transpose());
    model.add(pool.row(j).transpose(), before.mean(), 1.0 - before.mean());
    const BetaPosterior post = model.posterior(pool);
    Index best = -1;
    double best_score = -1;
    for (Index i = 0; i < pool.rows(); ++i) {
      if (std::find(batch.indices.begin(), batch.indices.begin() + k + 1, i) !=
          batch.indices.begin() + k + 1)
        continue;
      const double score = std::fabs(post.mean()(i) - 0.5) * variance_of(post.alpha(i), post.beta(i));
      if (score > best_score) best = i, best_score = score;
    }
    EXPECT_EQ(batch.indices[k + 1], best) << "choice " << k + 1;
    EXPECT_NEAR(batch.scores[k + 1], best_score, 1e-12 * best_score);
  }
}

TEST(Select, TopBatchIsTheBestScoresInOrder) {
  const RowMatrix pool = random_matrix(250, 4, 14);
  const SmoothedBeta model = random_model(25, 11);
  SelectOptions options;
  options.count = 10;
  options.batch = BatchMode::kTop;
  const Selection top = select(model, pool, Criterion::mean(), options);
  std::vector<double> sorted(top.pool_scores.data(), top.pool_scores.data() + 250);
  std::sort(sorted.rbegin(), sorted.rend());
  for (int k = 0; k < 10; ++k) EXPECT_EQ(top.scores[static_cast<std::size_t>(k)], sorted[k]);
  EXPECT_EQ(std::set<Index>(top.indices.begin(), top.indices.end()).size(), 10u);
}

TEST(Select, RandomIsUniformAndNeverRepeats) {
  const RowMatrix pool = random_matrix(8, 4, 15);
  const SmoothedBeta model = random_model(10, 12);
  std::map<Index, int> first;
  for (std::uint64_t seed = 0; seed < 1600; ++seed) {
    SelectOptions options;
    options.count = 8;
    options.seed = seed;
    const Selection s = select(model, pool, Criterion::random(), options);
    EXPECT_EQ(std::set<Index>(s.indices.begin(), s.indices.end()).size(), 8u);
    ++first[s.indices[0]];
  }
  for (Index i = 0; i < 8; ++i) EXPECT_NEAR(first[i], 200, 4 * std::sqrt(175.0)) << i;
}

TEST(Select, ThompsonBatchIsSeededAndThreadIndependent) {
  const RowMatrix pool = random_matrix(20000, 4, 16);
  const SmoothedBeta model = random_model(40, 13);
  const PoolCache cache(model, pool);
  SelectOptions options;
  options.count = 3;
  options.seed = 21;
  omp_set_num_threads(1);
  const Selection one = select(cache, Criterion::thompson(), options);
  omp_set_num_threads(2);
  const Selection two = select(cache, Criterion::thompson(), options);
  EXPECT_EQ(one.indices, two.indices);
  EXPECT_TRUE(one.pool_scores == two.pool_scores);
  options.seed = 22;
  EXPECT_FALSE(select(cache, Criterion::thompson(), options).pool_scores == one.pool_scores);
}

TEST(Select, BadOptions) {
  const RowMatrix pool = random_matrix(5, 4, 17);
  const SmoothedBeta model = random_model(3, 14);
  SelectOptions options;
  options.count = 6;
  EXPECT_THROW(select(model, pool, Criterion::mean(), options), std::invalid_argument);
  options.count = 0;
  EXPECT_THROW(select(model, pool, Criterion::mean(), options), std::invalid_argument);
}

}  // namespace
}  // namespace smoothbeta
