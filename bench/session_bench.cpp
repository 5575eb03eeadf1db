// A durable session (session.hpp) on a file in /tmp: one tell, which ends in an fsync of the
// write-ahead log (synchronous=FULL), and one ask on a pool of 76,800 candidates (a 640 x 480
// image at stride 2) of 12 features with 550 trials told, as `session ask` does it in-process:
// open the file, rebuild the model from the log, compute the pool's posterior and criterion,
// choose and reserve (cold); and a second ask in the same process, whose pool posterior is
// cached (warm).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <string>

#include "bench_data.hpp"
#include "smoothbeta/session.hpp"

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

}  // namespace
}  // namespace smoothbeta::bench
