#include "smoothbeta/sim/ground_truth.hpp"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "../interrupt_poll.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/seeds.hpp"

namespace smoothbeta::sim {

namespace {

constexpr const char* kMagic = "smoothbeta ground truth 1";

// FNV-1a, 64 bits: a stable digest of the scene's text (std::hash may differ between builds).
std::string digest(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(h));
  return buffer;
}

std::string grasp_text(const GraspOptions& g) {
  std::ostringstream out;
  out.precision(17);
  out << g.position_sigma << ' ' << g.clearance << ' ' << g.descent_speed << ' ' << g.max_descent
      << ' ' << g.close_time << ' ' << g.lift_height << ' ' << g.lift_speed << ' ' << g.hold_time
      << ' ' << g.min_lift_fraction << ' ' << g.min_fingers << ' ' << g.stop_when_released;
  return out.str();
}

std::string cache_path(const GroundTruthOptions& o, const GroundTruth& t) {
  return (std::filesystem::path(o.cache_dir) / ("ground_truth_" + t.object + "_" + t.key + ".txt"))
      .string();
}

bool read_cache(const std::string& path, GroundTruth& t) {
  std::ifstream in(path);
  if (!in) return false;
  std::string magic, key;
  std::getline(in, magic);
  std::getline(in, key);
  int nx = 0, ny = 0, trials = 0;
  double x0 = 0, y0 = 0, spacing = 0;
  if (magic != kMagic || key != t.key || !(in >> x0 >> y0 >> spacing >> nx >> ny >> trials) ||
      nx < 1 || ny < 1 || nx > 100000 || ny > 100000)
    throw FileError(path, "not a ground-truth cache for this scene; delete it to recompute");
  Eigen::MatrixXi s(ny, nx);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      if (!(in >> s(j, i)) || s(j, i) < 0 || s(j, i) > trials)
        throw FileError(path, "damaged ground-truth cache; delete it to recompute");
  t.x0 = x0, t.y0 = y0, t.spacing = spacing, t.trials = trials, t.successes = s;
  t.from_cache = true;
  return true;
}

void write_cache(const std::string& path, const GroundTruth& t) {
  std::ostringstream out;
  out.precision(17);
  out << kMagic << '\n'
      << t.key << '\n'
      << t.x0 << ' ' << t.y0 << ' ' << t.spacing << ' ' << t.successes.cols() << ' '
      << t.successes.rows() << ' ' << t.trials << '\n';
  for (Eigen::Index j = 0; j < t.successes.rows(); ++j) {
    for (Eigen::Index i = 0; i < t.successes.cols(); ++i)
      out << (i ? " " : "") << t.successes(j, i);
    out << '\n';
  }
  write_file_atomic(path, out.str());
}

}  // namespace

void GroundTruthOptions::validate() const {
  if (!(spacing > 0.0 && std::isfinite(spacing)))
    throw std::invalid_argument("GroundTruthOptions::spacing must be > 0");
  if (!(margin >= 0.0 && std::isfinite(margin)))
    throw std::invalid_argument("GroundTruthOptions::margin must be >= 0");
  if (trials < 1) throw std::invalid_argument("GroundTruthOptions::trials must be >= 1");
}

double GroundTruth::probability(double x, double y) const {
  const double u = (x - x0) / spacing, v = (y - y0) / spacing;
  const Eigen::Index nx = successes.cols(), ny = successes.rows();
  if (!(u >= 0.0 && v >= 0.0 && u <= nx - 1 && v <= ny - 1)) return 0.0;
  const Eigen::Index i =
      std::min<Eigen::Index>(static_cast<Eigen::Index>(u), nx - 2 < 0 ? 0 : nx - 2);
  const Eigen::Index j =
      std::min<Eigen::Index>(static_cast<Eigen::Index>(v), ny - 2 < 0 ? 0 : ny - 2);
  const double fu = nx > 1 ? u - i : 0.0, fv = ny > 1 ? v - j : 0.0;
  const auto at = [&](Eigen::Index jj, Eigen::Index ii) {
    return static_cast<double>(successes(std::min(jj, ny - 1), std::min(ii, nx - 1))) / trials;
  };
  return (1 - fv) * ((1 - fu) * at(j, i) + fu * at(j, i + 1)) +
         fv * ((1 - fu) * at(j + 1, i) + fu * at(j + 1, i + 1));
}

ObjectSpec placed_object(const SceneSpec& scene) { return posed(scene.object, scene.pose); }

World make_world(const SceneSpec& scene) {
  return World({placed_object(scene).parts, hand_mjcf(scene.hand)}, scene.world);
}

ObjectPose scene_pose(const std::string& object) {
  ObjectPose pose;
  // Long objects and cartons turn their narrow side across the closing direction (world x);
  // the mug and tea cup turn their handle to +y, out of the fingers' way, so that the hand can
  // close on the body, or on the handle's upright from either side.
  for (const char* turned : {"mug", "tea_cup", "thick_pencil", "stapler", "box", "bat", "tea_box",
                             "tea_box_2", "pencil_box"})
    if (object == turned) pose.yaw = 90.0;
  if (object == "martini_glass") {
    // On its side, stem along y, tilted so that it rests on both the foot's edge (r 38 mm, at
    // the bottom) and the bowl's rim (r 56 mm, 170 mm up). Standing, no vertical parallel grip
    // reaches the stem: straight fingers closing on it meet the bowl's flank first (the bowl
    // is 11.2 cm across right above the stem), so the stem is offered lying down.
    pose.roll = 90.0 - std::atan2(0.056 - 0.038, 0.17) * 180.0 / 3.14159265358979323846;
  }
  return pose;
}

SceneSpec make_scene(const std::string& object, const ObjectOptions& options) {
  SceneSpec scene;
  scene.object = make_object(object, options);
  scene.pose = scene_pose(object);
  return scene;
}

GroundTruth ground_truth(const SceneSpec& scene, const GroundTruthOptions& o,
                         const std::function<void(int, int)>& progress) {
  o.validate();
  scene.grasp.validate();
  const ObjectSpec object = placed_object(scene);
  GroundTruth t;
  t.object = object.name;
  t.trials = o.trials;
  t.spacing = o.spacing;
  const double half_x = 0.5 * object.size[0] + o.margin;
  const double half_y = 0.5 * object.size[1] + o.margin;
  const int nx = 1 + static_cast<int>(std::ceil(2 * half_x / o.spacing));
  const int ny = 1 + static_cast<int>(std::ceil(2 * half_y / o.spacing));
  t.x0 = -0.5 * (nx - 1) * o.spacing;
  t.y0 = -0.5 * (ny - 1) * o.spacing;
  std::ostringstream key;
  key.precision(17);
  // The placed object's MJCF carries the pose, so a turned object has its own key.
  key << compose_mjcf({object.parts, hand_mjcf(scene.hand)}, scene.world) << '\n'
      << grasp_text(scene.grasp) << '\n'
      << o.spacing << ' ' << o.margin << ' ' << o.trials << ' ' << o.seed;
  t.key = digest(key.str());
  if (!o.cache_dir.empty() && read_cache(cache_path(o, t), t)) return t;

  t.successes = Eigen::MatrixXi::Zero(ny, nx);
  const int points = nx * ny;
  // A scene that does not compile fails here, before any thread starts.
  const auto build = [&] { return World({object.parts, hand_mjcf(scene.hand)}, scene.world); };
  build();
  std::atomic<int> done{0};
  std::string failure;
  internal::ParallelStop stop;  // interrupt.hpp: polled between grid points; nothing is cached
#pragma omp parallel
  {
    // One world per thread: MuJoCo's model and data are not shared between threads.
    World own = build();
#pragma omp for schedule(dynamic)
    for (int p = 0; p < points; ++p) {
      if (stop.skip()) continue;
      const int i = p % nx, j = p / nx;
      const Eigen::Vector3d target(t.x0 + i * o.spacing, t.y0 + j * o.spacing, 0.0);
      int successes = 0;
      try {
        for (int k = 0; k < o.trials; ++k) {
          const std::uint64_t seed =
              stream_seed(stream_seed(o.seed, static_cast<std::uint64_t>(p)),
                                    static_cast<std::uint64_t>(k));
          successes += try_grasp(own, target, scene.grasp, seed).success;
        }
      } catch (const std::exception& e) {  // exceptions must not leave the parallel region
#pragma omp critical(smoothbeta_ground_truth_failure)
        if (failure.empty()) failure = e.what();
      }
      t.successes(j, i) = successes;
      const int finished = ++done;
#pragma omp critical(smoothbeta_ground_truth_progress)
      if (progress) progress(finished, points);
    }
  }
  stop.throw_if_stopped();
  if (!failure.empty()) throw std::runtime_error("ground truth of " + t.object + ": " + failure);
  if (!o.cache_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(o.cache_dir, ec);
    write_cache(cache_path(o, t), t);
  }
  return t;
}

cv::Mat probability_map(const GroundTruth& truth, const View& view) {
  cv::Mat map(view.depth.size(), CV_32F, cv::Scalar(0));
  for (int r = 0; r < map.rows; ++r)
    for (int c = 0; c < map.cols; ++c) {
      const float depth = view.depth.at<float>(r, c);
      if (!std::isfinite(depth)) continue;
      const Eigen::Vector3d p = view.unproject(r, c, depth);
      map.at<float>(r, c) = static_cast<float>(truth.probability(p.x(), p.y()));
    }
  return map;
}

}  // namespace smoothbeta::sim
