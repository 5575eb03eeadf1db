// The true success probability of grasping an object at each point (issue 5, item 3): the
// protocol of hand.hpp repeated at every point of a grid over the table around the object, the
// success rate per point. The hand descends vertically above the aimed point, so the
// probability depends on the point's (x, y) only; a pixel of a rendered view gets the value at
// the (x, y) of the 3-D point it shows. Results are cached on disk, keyed by everything they
// depend on (the composed MJCF of object, hand and table, the protocol and the grid).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "smoothbeta/sim/hand.hpp"
#include "smoothbeta/sim/objects.hpp"
#include "smoothbeta/sim/renderer.hpp"
#include "smoothbeta/sim/world.hpp"

namespace smoothbeta::sim {

struct GroundTruthOptions {
  double spacing = 0.01;  // m between grid points
  // The grid covers the object's footprint (its bounding box at rest) plus this margin on each
  // side: far enough that the open hand can no longer reach the object from outside it (the
  // outer face of a finger is opening / 2 + finger_thickness = 6.5 cm from the tool point).
  double margin = 0.07;
  int trials = 8;  // per grid point; the probability is successes / trials
  std::uint64_t seed = 1;
  std::string cache_dir;  // empty: no cache

  void validate() const;  // std::invalid_argument naming the bad option
};

struct GroundTruth {
  std::string object;
  std::string key;        // hex digest of everything the result depends on
  double x0 = 0, y0 = 0;  // the grid point (0, 0), metres
  double spacing = 0;
  Eigen::MatrixXi successes;  // ny x nx (row j: y = y0 + j spacing)
  int trials = 0;
  bool from_cache = false;

  // The success rate at (x, y), bilinear between grid points; 0 outside the grid (too far for
  // the hand to touch the object).
  double probability(double x, double y) const;
};

// Everything that defines a grasping scene.
struct SceneSpec {
  ObjectSpec object;  // as the library makes it, resting canonically
  ObjectPose pose;    // how this scene turns it on the table (objects.hpp: posed)
  HandOptions hand;
  GraspOptions grasp;
  WorldOptions world;
};

// The pose make_scene gives a built-in object: the one that offers the hand (fingers closing
// along world x) the side a person would grasp it by, e.g. the box's 6 cm side, the pencil and
// the stapler across, the mug's handle to the side. The identity for names it does not know.
// docs/SIM_OBJECTS.md lists the poses and why.
ObjectPose scene_pose(const std::string& object);

// The scene of a built-in object in its scene_pose, with default hand, protocol and world.
SceneSpec make_scene(const std::string& object, const ObjectOptions& options = {});

// The object as the scene places it: posed(scene.object, scene.pose).
ObjectSpec placed_object(const SceneSpec& scene);

// The world of a scene: table, the placed object and hand.
World make_world(const SceneSpec& scene);

// Runs (or reads from the cache) the trials of every grid point, in parallel with one World per
// thread; point i's trials are seeded from (options.seed, i, trial), so the result does not
// depend on the number of threads. `progress` (may be empty) is called with (points done, points).
GroundTruth ground_truth(const SceneSpec& scene, const GroundTruthOptions& options,
                         const std::function<void(int, int)>& progress = {});

// The view's true probability map (CV_32F, the image's size): the ground truth at the (x, y) of
// each pixel's 3-D point, 0 for pixels that show nothing (infinite depth).
cv::Mat probability_map(const GroundTruth& truth, const View& view);

}  // namespace smoothbeta::sim
