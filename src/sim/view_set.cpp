#include "smoothbeta/sim/view_set.hpp"

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "smoothbeta/error.hpp"
#include "smoothbeta/interrupt.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/seeds.hpp"
#include "smoothbeta/sim/objects.hpp"

namespace smoothbeta::sim {

namespace {

constexpr double kPi = boost::math::double_constants::pi;

void write_map(const std::string& path, const cv::Mat& m) {
  cv::Mat f;
  m.convertTo(f, CV_32F);
  write_npy(path, f.ptr<float>(), {static_cast<std::size_t>(f.rows), static_cast<std::size_t>(f.cols)});
}

// How finely render_view_set walks a hidden view's aim back from the far table to the object.
constexpr int kHiddenSteps = 20;

}  // namespace

std::vector<int> hidden_views(const RenderViewsOptions& o) {
  std::vector<int> out;
  for (int h = 0; h < o.hidden; ++h) out.push_back((2 * h + 1) * o.views / (2 * o.hidden));
  return out;
}

void RenderViewsOptions::validate() const {
  if (views < 1) throw std::invalid_argument("render: --views must be >= 1");
  if (hidden < 0 || hidden >= views)
    throw std::invalid_argument("render: the hidden views must be fewer than the views");
  if (width < 8 || height < 8 || width > 8192 || height > 8192)
    throw std::invalid_argument("render: --width and --height must be in [8, 8192]");
  truth.validate();
  hand.validate();
  grasp.validate();
  world.validate();
}

std::vector<Camera> view_cameras(const RenderViewsOptions& o, double object_height) {
  std::vector<Camera> cameras;
  const auto u = [&](int view, int k) {
    return static_cast<double>(stream_seed(stream_seed(o.seed, view), k) >> 11) *
           0x1.0p-53;
  };
  for (int i = 0; i < o.views; ++i) {
    Camera c;
    c.azimuth = 360.0 * (i + 0.5 * u(i, 0)) / o.views;
    c.elevation = 35.0 + 30.0 * u(i, 1);
    c.distance = 0.45 + 0.15 * u(i, 2);
    c.lookat = Eigen::Vector3d(0.0, 0.0, 0.5 * object_height);
    cameras.push_back(c);
  }
  // The hidden views, spread evenly among the others: the camera turned to the table beside the
  // object, far enough that the object (and the hand's reach) is out of the frame.
  for (const int h : hidden_views(o)) {
    Camera& c = cameras[static_cast<std::size_t>(h)];
    const double a = c.azimuth * kPi / 180.0 + kPi / 2;
    c.lookat = Eigen::Vector3d(0.5 * std::cos(a), 0.5 * std::sin(a), 0.0);
    c.elevation = 60.0;
  }
  return cameras;
}

std::string default_cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && *xdg) return std::string(xdg) + "/smoothbeta";
  const char* home = std::getenv("HOME");
  return (home && *home ? std::string(home) : std::string(".")) + "/.cache/smoothbeta";
}

bool is_object_file(const std::string& object) {
  return object.size() > 4 && object.compare(object.size() - 4, 4, ".xml") == 0;
}

SceneSpec scene_of(const std::string& object, const RenderViewsOptions& o) {
  SceneSpec scene;
  if (is_object_file(object))
    scene.object = load_object_file(object);  // as the file has it: no scene pose
  else
    scene = make_scene(object);  // the library object in its scene pose
  scene.hand = o.hand;
  scene.grasp = o.grasp;
  scene.world = o.world;
  return scene;
}

vision::ViewSet render_view_set(const std::string& object, const std::string& dir,
                        const RenderViewsOptions& o,
                        const std::function<void(const std::string&)>& progress) {
  o.validate();
  // A user's file is named by its absolute path in views.json, so that the oracle finds it
  // from any working directory; the view set is named after the object. It is read before the
  // folder is made, so that a bad file leaves nothing behind.
  const std::string source =
      is_object_file(object) ? std::filesystem::absolute(object).lexically_normal().string()
                             : object;
  const SceneSpec scene = scene_of(source, o);
  const std::string name = scene.object.name;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (!std::filesystem::is_directory(dir)) throw FileError(dir, "cannot create the folder");
  const GroundTruth truth = ground_truth(scene, o.truth, [&](int done, int total) {
    if (progress && (done == total || done % 50 == 0))
      progress("render: " + name + ": ground truth " + std::to_string(done) + "/" +
               std::to_string(total) + " grid points");
  });
  if (progress && truth.from_cache) progress("render: " + name + ": ground truth from the cache");
  World world = make_world(scene);
  RendererOptions ro;
  ro.width = o.width;
  ro.height = o.height;
  Renderer renderer(ro);
  vision::ViewSet set;
  set.dir = dir;
  set.object = name;
  const std::vector<Camera> cameras = view_cameras(o, placed_object(scene).size[2]);
  const std::vector<int> hidden = hidden_views(o);
  for (int i = 0; i < o.views; ++i) {
    throw_if_interrupted();  // interrupt.hpp: between views (views.json, which makes the folder
                             // a view set, is written only after the last)
    Camera camera = cameras[static_cast<std::size_t>(i)];
    View view = renderer.render(world, camera);
    cv::Mat probability = probability_map(truth, view);
    if (std::find(hidden.begin(), hidden.end(), i) != hidden.end()) {
      // A hidden view turns from the table far away back towards the object, and stops at the
      // last step whose frame still holds no grasp point: the object may then show at the
      // frame's edge, but none of its graspable parts (nor the table beside them) does.
      const Eigen::Vector3d far = camera.lookat;
      for (int step = 1; step < kHiddenSteps; ++step) {
        Camera nearer = camera;
        nearer.lookat = far * (1.0 - static_cast<double>(step) / kHiddenSteps);
        View v = renderer.render(world, nearer);
        cv::Mat p = probability_map(truth, v);
        if (cv::countNonZero(p > 0.5) > 0) break;
        view = std::move(v);
        probability = std::move(p);
      }
    }
    const cv::Mat mask = probability > 0.5;
    const std::string stem = "view" + std::to_string(i);
    vision::ViewRecord v;
    v.index = i;
    v.image = stem + ".png";
    v.mask = stem + "_mask.png";
    v.probability = stem + "_probability.npy";
    v.depth = stem + "_depth.npy";
    v.segmentation = stem + "_segmentation.npy";
    v.graspable = cv::countNonZero(mask) > 0;
    if (!cv::imwrite(dir + "/" + v.image, view.rgb) || !cv::imwrite(dir + "/" + v.mask, mask))
      throw FileError(dir + "/" + v.image, "cannot write the image");
    write_map(dir + "/" + v.probability, probability);
    write_map(dir + "/" + v.depth, view.depth);
    write_map(dir + "/" + v.segmentation, view.segmentation);
    vision::ViewCamera camera_entry;
    camera_entry.pinhole = view.pinhole();
    camera_entry.orbit = view.camera;
    camera_entry.object = source;
    camera_entry.object_body = world.object_body();
    camera_entry.ground_truth = truth.key;
    v.camera = camera_entry;
    set.views.push_back(v);
  }
  vision::write_view_set(set);
  if (progress) {
    int graspable = 0;
    for (const vision::ViewRecord& v : set.views) graspable += v.graspable;
    progress("render: " + name + ": " + std::to_string(o.views) + " views in " + dir + ", " +
             std::to_string(graspable) + " with a grasp point");
  }
  return set;
}

}  // namespace smoothbeta::sim
