// A durable session (session.hpp) on a file in /tmp: one tell, which ends in an fsync of the
// write-ahead log (synchronous=FULL), and one ask on a pool of 76,800 candidates (a 640 x 480
// image at stride 2) of 12 features with 550 trials told, as `session ask` does it in-process:
// open the file, rebuild the model from the log, compute the pool's posterior and criterion,
// choose and reserve (cold); and a second ask in the same process, whose pool posterior is
// cached (warm). And `session ask --image` in-process: a 640 x 480 image at stride 2 for a
// session over the bank's 151 features of which 12 have a non-zero precision, 550 trials told:
// open, rebuild, filter the 12 features, standardise, posterior, criterion, the chosen pixel's
// 151 features, reserve (the bar: 150 ms).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>
#include <string>

#include "bench_data.hpp"
#include "smoothbeta/session.hpp"
#include "smoothbeta/vision/filter_bank.hpp"
#include "smoothbeta/vision/image_session.hpp"

namespace smoothbeta::bench {
namespace {

constexpr Index kPool = 76800, kTrials = 550, kDims = 12;

void remove_files(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm"}) ::unlink((path + suffix).c_str());
}

// A file in /tmp (a disk here, not a RAM file system: the fsync is real).
std::string bench_path(const std::string& name) {
  const std::string path =
      "/tmp/smoothbeta_session_bench_" + std::to_string(::getpid()) + "_" + name;
  remove_files(path);
  return path;
}

// A session of kDims features holding `trials` grasp-like trials, relearning never (the ask
// then measures the choice, not a search).
std::string session_with_trials(const std::string& name, Index trials) {
  const std::string path = bench_path(name);
  SmoothedBeta model = grasp_like_model(trials, kDims, 4, 1);
  VectorXd w = VectorXd::Constant(kDims, 20.0);
  model.set_precision(w);
  SessionOptions options;
  options.relearn_every = 0;
  Session::create(path, model, options);
  return path;
}

void BM_SessionTell(benchmark::State& state) {
  const std::string path = session_with_trials("tell.db", 10);
  Session session = Session::open(path);
  const RowMatrix pool = uniform_matrix(64, kDims, 2);
  for (auto _ : state) {
    state.PauseTiming();
    const TrialId id = session.ask(pool, 1, 1e-3)[0].trial;
    state.ResumeTiming();
    benchmark::DoNotOptimize(session.tell(id, 1.0, 0.0));
  }
  remove_files(path);
}
BENCHMARK(BM_SessionTell)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SessionAskCold(benchmark::State& state) {
  const std::string path = session_with_trials("ask.db", kTrials);
  const RowMatrix pool = uniform_matrix(kPool, kDims, 3);
  for (auto _ : state) {
    Session session = Session::open(path);
    benchmark::DoNotOptimize(session.ask(pool, 1, 1e-3));
  }
  state.counters["pool"] = static_cast<double>(kPool);
  state.counters["trials"] = static_cast<double>(kTrials);
  remove_files(path);
}
BENCHMARK(BM_SessionAskCold)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SessionAskWarm(benchmark::State& state) {
  const std::string path = session_with_trials("warm.db", kTrials);
  const RowMatrix pool = uniform_matrix(kPool, kDims, 3);
  Session session = Session::open(path);
  session.ask(pool, 1, 1e-3);
  for (auto _ : state) benchmark::DoNotOptimize(session.ask(pool, 1, 1e-3));
  state.counters["pool"] = static_cast<double>(kPool);
  remove_files(path);
}
BENCHMARK(BM_SessionAskWarm)->Unit(benchmark::kMillisecond)->UseRealTime();

// As `session ask --image` does it (vision/image_session.hpp): under the session's lock, the
// pool of the active features, then the chosen pixel's every feature for its reservation.
void BM_SessionAskImage(benchmark::State& state) {
  const std::vector<std::string> names = vision::FilterBank().names();
  const Index d = static_cast<Index>(names.size());
  SmoothedBeta model = grasp_like_model(kTrials, d, 4, 1);
  VectorXd w = VectorXd::Zero(d);
  for (Index k = 0; k < d && k < 12 * 12; k += 12) w(k) = 20.0;  // 12 active, every family
  model.set_precision(w);
  model.set_feature_names(names);
  Standardization z;
  z.mean = VectorXd::Constant(d, 0.25);
  z.sd = VectorXd::Constant(d, 0.5);
  const std::string path = bench_path("image.db");
  SessionOptions options;
  options.relearn_every = 0;
  Session::create(path, model, options, z);
  cv::Mat image(480, 640, CV_8UC3);
  cv::RNG(1).fill(image, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(image, image, cv::Size(0, 0), 3.0);
  vision::ImagePoolOptions pool_options;
  pool_options.bank.stride = 2;
  const auto where = [](vision::Pixel p) {
    return "{\"row\":" + std::to_string(p.row) + ",\"col\":" + std::to_string(p.col) + "}";
  };
  // Arg 1: the pool's 92 MB kept between asks (a C++ loop passing a workspace); 0: a new pool
  // each time, as the command (one ask per process) has it.
  vision::PixelPool workspace;
  vision::PixelPool* reuse = state.range(0) == 1 ? &workspace : nullptr;
  for (auto _ : state) {
    Session session = Session::open(path);
    benchmark::DoNotOptimize(
        vision::ask_image(session, image, pool_options, 1, 1e-3, where, reuse));
  }
  state.counters["pool"] = 320.0 * 240.0;
  state.counters["trials"] = static_cast<double>(kTrials);
  state.counters["active"] = 12;
  remove_files(path);
}
BENCHMARK(BM_SessionAskImage)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace smoothbeta::bench
