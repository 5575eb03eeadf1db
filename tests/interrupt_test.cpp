// interrupt.hpp: a check installed by the caller stops the long computations at their polls,
// throws Interrupted, and leaves what they were given unchanged.
#include "smoothbeta/interrupt.hpp"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/kernel.hpp"
#include "smoothbeta/loo_loss.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta {
namespace {

SmoothedBeta model_of(Index n, Index d, unsigned seed) {
  RowMatrix x = RowMatrix::Random(n, d);
  VectorXd s(n), f(n);
  for (Index i = 0; i < n; ++i) {
    s(i) = x(i, 0) + 0.1 * ((i * seed) % 7) > 0 ? 1.0 : 0.0;
    f(i) = 1.0 - s(i);
  }
  return SmoothedBeta(x, s, f, default_precision(d));
}

TEST(Interrupt, NoCheckNeverStops) {
  EXPECT_FALSE(interrupt_requested());
  EXPECT_NO_THROW(throw_if_interrupted());
}

TEST(Interrupt, AStopStaysWithinItsScopeAndTheOuterCheckComesBack) {
  int outer_calls = 0;
  InterruptScope outer([&] {
    ++outer_calls;
    return false;
  });
  EXPECT_FALSE(interrupt_requested());
  EXPECT_EQ(outer_calls, 1);
  {
    InterruptScope inner([] { return true; });
    EXPECT_TRUE(interrupt_requested());
    EXPECT_TRUE(interrupt_requested());  // once said, said at every poll
    EXPECT_THROW(throw_if_interrupted(), Interrupted);
  }
  EXPECT_FALSE(interrupt_requested());
  EXPECT_EQ(outer_calls, 2);
}

TEST(Interrupt, ACheckThatThrowsCountsAsStop) {
  InterruptScope scope([]() -> bool { throw std::runtime_error("boom"); });
  EXPECT_TRUE(interrupt_requested());
}

TEST(Interrupt, TheSearchStopsAndLeavesThePrecisions) {
  SmoothedBeta model = model_of(300, 6, 3);
  const VectorXd start = model.precision();
  int calls = 0;
  // Stops at the first poll after the check has been asked 3 times (each poll at most every
  // kInterruptPollSeconds, so the search has run a while by then).
  InterruptScope scope([&] { return ++calls >= 3; });
  BandwidthOptions options;
  options.max_evaluations = 100000;
  options.relative_tolerance = 0.0;
  options.restarts = 50;
  EXPECT_THROW(learn_precision(model, options), Interrupted);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(model.precision(), start);
}

TEST(Interrupt, TheLossAndTheKernelSumsStop) {
  const SmoothedBeta model = model_of(200, 4, 5);
  InterruptScope scope([] { return true; });
  EXPECT_THROW(loo_loss(model, model.precision()), Interrupted);
  EXPECT_THROW(model.posterior(RowMatrix::Random(5000, 4)), Interrupted);
}

TEST(Interrupt, WithACheckThatNeverStopsResultsAreUnchanged) {
  const SmoothedBeta model = model_of(200, 4, 5);
  const RowMatrix q = RowMatrix::Random(3000, 4);
  const BetaPosterior plain = model.posterior(q);
  const double loss = loo_loss(model, model.precision()).value;
  InterruptScope scope([] { return false; });
  EXPECT_EQ(model.posterior(q).alpha, plain.alpha);
  EXPECT_EQ(loo_loss(model, model.precision()).value, loss);
}

TEST(Interrupt, TheFilterBankStops) {
  cv::Mat image(240, 320, CV_8UC3);
  cv::randu(image, 0, 255);
  for (const vision::LargeScaleMethod method :
       {vision::LargeScaleMethod::kExact, vision::LargeScaleMethod::kRecursive}) {
    vision::FilterBankOptions options;
    options.large_scale = method;
    const vision::FilterBank bank(options);
    InterruptScope scope([] { return true; });
    EXPECT_THROW(bank.compute(image), Interrupted);
  }
}

}  // namespace
}  // namespace smoothbeta
