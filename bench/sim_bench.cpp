// The simulated world (issue 5): one 640 x 480 render of an object (RGB with shadows and 4x
// multisampling, plus the depth and segmentation pass), and one grasp trial of the protocol
// (about 720 physics steps), on the shared software renderer and one core's physics.
#include <benchmark/benchmark.h>

#include "smoothbeta/sim/ground_truth.hpp"

namespace smoothbeta::bench {
namespace {

sim::SceneSpec mug_scene() {
  sim::SceneSpec scene;
  scene.object = sim::make_object("mug");
  return scene;
}

void BM_SimRender(benchmark::State& state) {
  const sim::World world = sim::make_world(mug_scene());
  sim::Renderer renderer;  // 640 x 480
  sim::Camera camera;
  camera.azimuth = 30;
  camera.elevation = 45;
  renderer.render(world, camera);  // the first render uploads the model and compiles shaders
  for (auto _ : state) {
    sim::View view = renderer.render(world, camera);
    benchmark::DoNotOptimize(view.rgb.data);
  }
}
BENCHMARK(BM_SimRender)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SimGraspTrial(benchmark::State& state) {
  sim::World world = sim::make_world(mug_scene());
  const sim::GraspOptions options;
  std::uint64_t seed = 0;
  for (auto _ : state) {
    sim::GraspResult r = sim::try_grasp(world, Eigen::Vector3d(0.0, 0.0, 0.05), options, ++seed);
    benchmark::DoNotOptimize(r.steps);
  }
}
BENCHMARK(BM_SimGraspTrial)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace smoothbeta::bench
