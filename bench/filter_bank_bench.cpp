// The descriptor bank (Sec. 5.2) on a 640 x 480 image: the bank itself (exact, and with its
// large scales recursive), the same 151 responses by one cv::filter2D per explicit 2-D kernel,
// the memory floor of writing 151 float planes; and one 1-D Gaussian pass down the columns of a
// 640 x 480 plane, FIR against recursive, for growing sigma.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "smoothbeta/vision/filter_bank.hpp"
#include "smoothbeta/vision/image_pool.hpp"
#include "vision/filter_bank_passes.hpp"
#include "vision/recursive_gaussian.hpp"

namespace smoothbeta::bench {
namespace {

cv::Mat test_image() {
  cv::Mat bgr(480, 640, CV_8UC3);
  cv::RNG(1).fill(bgr, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(bgr, bgr, cv::Size(0, 0), 3.0);  // image-like structure, not pure noise
  return bgr;
}

// Times one bank on the test image; the output and intermediate planes are allocated once.
void time_bank(benchmark::State& state, const vision::FilterBankOptions& options) {
  const cv::Mat image = test_image();
  const vision::FilterBank bank(options);
  cv::Mat f;
  bank.compute(image, f);
  for (auto _ : state) {
    bank.compute(image, f);
    benchmark::DoNotOptimize(f.data);
  }
  state.counters["features"] = bank.size();
}

void BM_FilterBank(benchmark::State& state) { time_bank(state, {}); }
BENCHMARK(BM_FilterBank)->Unit(benchmark::kMillisecond)->UseRealTime();

// The bank restricted to 12 features (FilterBankOptions::features), as an image pool computes
// it for a model with 12 active precisions: every 12th feature of the bank, so that every
// family and most scales are in it. Arg 1: those 12; 0: the full bank in the same run, for the
// issue's bar (at most a quarter of the full bank's time).
std::vector<std::string> every_12th_feature() {
  const std::vector<std::string> all = vision::FilterBank().names();
  std::vector<std::string> names;
  for (std::size_t f = 0; f < all.size() && names.size() < 12; f += 12) names.push_back(all[f]);
  return names;
}

void BM_FilterBankSubset(benchmark::State& state) {
  vision::FilterBankOptions options;
  if (state.range(0) == 1) options.features = every_12th_feature();
  time_bank(state, options);
}
BENCHMARK(BM_FilterBankSubset)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole image pool of a model over those 12 features (ImagePool: the bank restricted to
// them, standardised, laid out as a 307,200 x 12 pool of doubles), against BM_FilterBankSubset/0;
// both reuse their output between calls.
void BM_ImagePool12(benchmark::State& state) {
  const cv::Mat image = test_image();
  const std::vector<std::string> names = every_12th_feature();
  Standardization standardization;
  standardization.mean = VectorXd::Constant(12, 0.25);
  standardization.sd = VectorXd::Constant(12, 0.5);
  const vision::ImagePool pool(names, VectorXd::Ones(12), standardization);
  vision::PixelPool p = pool.compute(image);  // allocated once, as the full bank's output
  for (auto _ : state) {
    pool.compute(image, p);
    benchmark::DoNotOptimize(p.features.data());
  }
  state.counters["features"] = 12;
}
BENCHMARK(BM_ImagePool12)->Unit(benchmark::kMillisecond)->UseRealTime();

// The RGB-D feature set: the paper's bank on saturation, value and height (453 features; the
// height plane from a fitted table, vision/depth.hpp), and a pool of 12 features spread over
// all four channels (every 12th of the saturation, value and height banks' features, and an
// object one), as a model of the rgbd set that keeps 12 computes them. Arg 0: paper set, 1: rgbd.
cv::Mat test_depth() {
  cv::Mat depth(480, 640, CV_32F);
  for (int y = 0; y < depth.rows; ++y)
    for (int x = 0; x < depth.cols; ++x)
      depth.at<float>(y, x) =
          static_cast<float>(1.2 - 0.4 * y / 480.0 -
                             ((x - 320) * (x - 320) + (y - 240) * (y - 240) < 2500 ? 0.05 : 0.0));
  return depth;
}

void BM_FeatureSet(benchmark::State& state) {
  const cv::Mat image = test_image(), depth = test_depth();
  vision::FilterBankOptions options;
  options.feature_set = state.range(0) == 1 ? "rgbd" : "paper";
  const vision::FilterBank bank(options);
  cv::Mat f;
  bank.compute_with_depth(image, depth, f);
  for (auto _ : state) {
    bank.compute_with_depth(image, depth, f);
    benchmark::DoNotOptimize(f.data);
  }
  state.counters["features"] = bank.size();
}
BENCHMARK(BM_FeatureSet)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_ImagePool12Channels(benchmark::State& state) {
  const cv::Mat image = test_image(), depth = test_depth();
  std::vector<std::string> names;
  const std::vector<std::string> base = every_12th_feature();
  for (std::size_t k = 0; k < base.size(); ++k)
    names.push_back(std::string(k % 4 == 0   ? ""
                                : k % 4 == 1 ? "value:"
                                : k % 4 == 2 ? "height:"
                                             : "object:") +
                    base[k]);
  Standardization standardization;
  standardization.mean = VectorXd::Constant(12, 0.25);
  standardization.sd = VectorXd::Constant(12, 0.5);
  const vision::ImagePool pool(names, VectorXd::Ones(12), standardization);
  vision::PixelPool p = pool.compute_with_depth(image, depth);
  for (auto _ : state) {
    pool.compute_with_depth(image, depth, p);
    benchmark::DoNotOptimize(p.features.data());
  }
  state.counters["features"] = 12;
}
BENCHMARK(BM_ImagePool12Channels)->Unit(benchmark::kMillisecond)->UseRealTime();

// The same with LargeScaleMethod::kRecursive, the 1-D kernels with sigma >= arg / 100
// recursive (the default threshold is 4).
void BM_FilterBankRecursive(benchmark::State& state) {
  vision::FilterBankOptions options;
  options.large_scale = vision::LargeScaleMethod::kRecursive;
  options.recursive_min_sigma = state.range(0) / 100.0;
  time_bank(state, options);
}
BENCHMARK(BM_FilterBankRecursive)->Arg(400)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_FilterBankRecursive)
    ->Arg(100)
    ->Arg(141)
    ->Arg(200)
    ->Arg(283)
    ->Arg(566)
    ->Arg(800)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// One vertical 1-D Gaussian pass over a 640 x 480 plane, one thread: sigma = arg / 4. The
// plane is 672 floats wide (whole chunks of columns for the FIR loop) and both passes filter
// all 672 columns.
cv::Mat test_plane() {
  const int chunk = vision::detail::kChunkVecs * vision::detail::kFloatLanes;
  cv::Mat s(480, vision::detail::round_up(640, chunk), CV_32F);
  cv::RNG(2).fill(s, cv::RNG::UNIFORM, 0.0, 1.0);
  return s;
}

// FIR: the bank's own pass (one kernel, taps to 4 sigma, paired with their mirrors).
void BM_GaussianPassFir(benchmark::State& state) {
  const double sigma = state.range(0) / 4.0;
  const int radius = static_cast<int>(std::ceil(4.0 * sigma));
  const cv::Mat in = test_plane();
  cv::Mat out(in.size(), CV_32F);
  std::vector<double> taps =
      vision::detail::sampled_kernel(vision::detail::GaussianShape::kGaussian, sigma, radius);
  double sum = 0.0;
  for (double t : taps) sum += t;
  for (double& t : taps) t /= sum;
  const std::vector<vision::detail::Kernel1D> kernels{{radius, taps}};
  const std::vector<vision::detail::Batch> batches =
      vision::detail::make_batches({{0, 0, 1.0}}, kernels);
  const int chunk = vision::detail::kChunkVecs * vision::detail::kFloatLanes;
  std::vector<const float*> source(static_cast<std::size_t>(2 * radius + 1));
  vision::detail::VecF acc[vision::detail::kBatch][vision::detail::kChunkVecs];
  for (auto _ : state) {
    for (int y = 0; y < in.rows; ++y) {
      for (int o = -radius; o <= radius; ++o)
        source[static_cast<std::size_t>(o + radius)] =
            in.ptr<float>(cv::borderInterpolate(y + o, in.rows, cv::BORDER_REFLECT_101));
      for (int x0 = 0; x0 < in.cols; x0 += chunk) {
        vision::detail::run_batch(batches[0], source.data(), x0, acc);
        vision::detail::store(out.ptr<float>(y) + x0, acc[0], false);
      }
    }
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["sigma"] = sigma;
}
BENCHMARK(BM_GaussianPassFir)
    ->Arg(8)
    ->Arg(16)
    ->Arg(32)
    ->Arg(64)
    ->Arg(128)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// Recursive: the same pass by filter_columns (warm-up of 7 sigma at each end included).
void BM_GaussianPassRecursive(benchmark::State& state) {
  const double sigma = state.range(0) / 4.0;
  const cv::Mat in = test_plane();
  cv::Mat out(in.size(), CV_32F);
  const vision::detail::RecursiveKernel k =
      vision::detail::make_recursive_kernel(vision::detail::GaussianShape::kGaussian, sigma);
  for (auto _ : state) {
    vision::detail::filter_columns(k, in.ptr<float>(), in.step1(), in.rows, in.cols,
                                   out.ptr<float>(), out.step1());
    benchmark::DoNotOptimize(out.data);
  }
  state.counters["sigma"] = sigma;
}
BENCHMARK(BM_GaussianPassRecursive)
    ->Arg(8)
    ->Arg(16)
    ->Arg(32)
    ->Arg(64)
    ->Arg(128)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// A first call: a new bank and a new result each time, so the 185 MB result and the
// intermediate planes are fresh memory (page faults included).
void BM_FilterBankFirstCall(benchmark::State& state) {
  const cv::Mat image = test_image();
  for (auto _ : state) {
    const vision::FilterBank bank;
    cv::Mat f = bank.compute(image);
    benchmark::DoNotOptimize(f.data);
  }
}
BENCHMARK(BM_FilterBankFirstCall)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_FilterBankByFilter2D(benchmark::State& state) {
  const cv::Mat s = vision::FilterBank::saturation(test_image());
  const vision::FilterBank bank;
  std::vector<cv::Mat> kernels;
  for (int f = 0; f < bank.size(); ++f) kernels.push_back(bank.kernel(f));
  cv::Mat out;
  for (auto _ : state)
    for (const cv::Mat& k : kernels) {
      cv::filter2D(s, out, CV_32F, k, cv::Point(-1, -1), 0, cv::BORDER_REFLECT_101);
      benchmark::DoNotOptimize(out.data);
    }
}
BENCHMARK(BM_FilterBankByFilter2D)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// Writing 480 x 640 x 151 floats into allocated memory, the size of the bank's output: its
// lower bound.
void BM_WriteFeaturePlanes(benchmark::State& state) {
  cv::Mat f(480, 640, CV_32FC(151));
  float* p = f.ptr<float>();
  float value = 0.0f;
  std::fill(p, p + f.total() * 151, value);  // touch every page before timing
  for (auto _ : state) {
    std::fill(p, p + f.total() * 151, value += 1.0f);
    benchmark::DoNotOptimize(f.data);
  }
  state.counters["bytes"] = 480.0 * 640 * 151 * 4;
}
BENCHMARK(BM_WriteFeaturePlanes)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace smoothbeta::bench
