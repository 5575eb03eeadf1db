// The installed simulated world, as a user's project links it: a mug on the table, one small
// render, one grasp trial. Exits non-zero if the render sees nothing of the mug.
#include <cstdio>

#include "smoothbeta/sim/ground_truth.hpp"

int main() {
  using namespace smoothbeta::sim;
  SceneSpec scene;
  scene.object = make_object("mug");
  World world = make_world(scene);
  RendererOptions options;
  options.width = 32;
  options.height = 24;
  Renderer renderer(options);
  Camera camera;
  camera.elevation = 45;
  const View view = renderer.render(world, camera);
  int on_mug = 0;
  for (int r = 0; r < view.segmentation.rows; ++r)
    for (int c = 0; c < view.segmentation.cols; ++c)
      on_mug += view.segmentation.at<int>(r, c) == world.object_body();
  const GraspResult trial = try_grasp(world, Eigen::Vector3d(0.0, 0.0, 0.05), GraspOptions{}, 1);
  std::printf("%d mug pixels; grasp %s\n", on_mug, trial.success ? "held" : "lost");
  return on_mug > 0 ? 0 : 1;
}
