// The simulated world as a source of views (issue 5, item 3; `smoothbeta render`): an object
// rendered from many cameras into the view folder layout (vision/dataset.hpp,
// docs/DATASET.md), with each view's true probability map and grasp mask from the ground
// truth. sim/view_trial.hpp tries a grasp at a pixel of such a view.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "smoothbeta/sim/ground_truth.hpp"
#include "smoothbeta/sim/renderer.hpp"
#include "smoothbeta/vision/dataset.hpp"

namespace smoothbeta::sim {

struct RenderViewsOptions {
  int views = 21;
  // Of them, this many look at the table beside the object: views with no grasp point (Table 2's
  // "non-graspable" column). render_view_set aims them as close to the object as it can without
  // a grasp point entering the frame, so that part of the object may be seen.
  int hidden = 3;
  int width = 640, height = 480;
  std::uint64_t seed = 1;  // the cameras' jitter
  GroundTruthOptions truth;
  // The scene the views show and the simulated hand tries (scene_of).
  HandOptions hand;
  GraspOptions grasp;
  WorldOptions world;

  void validate() const;  // std::invalid_argument naming the bad option
};

// The cameras: azimuths spread evenly around the object with a seeded jitter, elevations between
// 35 and 65 degrees, distances 0.45 to 0.6 m, looking at the object's middle; the `hidden` ones
// (spread among the others, at the indices hidden_views gives) look at the table 0.5 m away.
std::vector<Camera> view_cameras(const RenderViewsOptions& options, double object_height);
std::vector<int> hidden_views(const RenderViewsOptions& options);

// Where ground truths are cached unless told otherwise: $XDG_CACHE_HOME/smoothbeta, else
// ~/.cache/smoothbeta (the command line's default, shared with the benchmarks).
std::string default_cache_dir();

// Whether `object` names a user's MJCF file (it ends in ".xml") rather than a library object.
bool is_object_file(const std::string& object);

// The scene of `object` with the options' hand, protocol and world: a library name in its scene
// pose (make_scene), or an MJCF file as load_object_file reads it (no pose; FileError
// for a bad file, std::invalid_argument for an unknown name).
SceneSpec scene_of(const std::string& object, const RenderViewsOptions& options);

// Renders every view of `object` (a library name or an MJCF file, as scene_of) into `dir`
// (created): view<i>.png, view<i>_depth.npy, view<i>_segmentation.npy, view<i>_probability.npy,
// view<i>_mask.png and views.json. Each view's camera (vision::ViewCamera) holds what a
// simulated trial needs (the pinhole camera: intrinsics, rotation, position), the orbit the
// camera was placed on, the object (its library name, or its file's absolute path), its body
// id in the segmentation images (object_body) and the ground truth's key.
// The set is named after the object (a file's stem). `progress` (may be empty) gets lines.
vision::ViewSet render_view_set(const std::string& object, const std::string& dir,
                        const RenderViewsOptions& options,
                        const std::function<void(const std::string&)>& progress = {});

}  // namespace smoothbeta::sim
