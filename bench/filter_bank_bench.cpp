// The descriptor bank (Sec. 5.2) on a 640 x 480 image: the bank itself, the same 151 responses
// by one cv::filter2D per explicit 2-D kernel, and the memory floor of writing 151 float planes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::bench {
namespace {

cv::Mat test_image() {
  cv::Mat bgr(480, 640, CV_8UC3);
  cv::RNG(1).fill(bgr, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(bgr, bgr, cv::Size(0, 0), 3.0);  // image-like structure, not pure noise
  return bgr;
}

void BM_FilterBank(benchmark::State& state) {
  const cv::Mat image = test_image();
  const vision::FilterBank bank;
  cv::Mat f;
  bank.compute(image, f);  // the output and intermediate planes are allocated once
  for (auto _ : state) {
    bank.compute(image, f);
    benchmark::DoNotOptimize(f.data);
  }
  state.counters["features"] = bank.size();
}
BENCHMARK(BM_FilterBank)->Unit(benchmark::kMillisecond)->UseRealTime();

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
