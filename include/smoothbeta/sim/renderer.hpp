// Off-screen rendering of a World (paper Sec. 6.3: every view gives an image for the features,
// and here also a depth image and a segmentation image): MuJoCo's OpenGL renderer in an OSMesa
// software context, no display needed.
//
// Conventions of a View, all of them:
//   - Images are row-major, row 0 at the top, column 0 at the left, as a camera image is read
//     (MuJoCo's buffers are bottom-up; they are flipped here).
//   - rgb: CV_8UC3 in B, G, R order (OpenCV's and vision::FilterBank's order).
//   - depth: CV_32F, metres along the camera's optical axis (the z coordinate in the camera
//     frame, not the distance along the ray), sampled at the pixel centre. Pixels that see
//     no geometry (beyond zfar, or the empty background) hold +infinity.
//   - segmentation: CV_32S, the MuJoCo body id of the geom seen at the pixel centre (the table
//     is the body "world_table", an object's parts report their own bodies; World::body_name
//     turns an id into a name), -1 where no geom is seen. It comes from MuJoCo's segmentation
//     pass (mjRND_SEGMENT | mjRND_IDCOLOR: geom index + 1 as a 24-bit colour, no lighting, no
//     multisampling), and depth is read from that same pass, so a pixel has a finite depth
//     exactly when its segmentation is not -1.
//   - Camera frame (OpenCV's): x to the right of the image, y down, z forward along the optical
//     axis. `rotation` maps camera-frame vectors to world vectors (its columns are the camera
//     axes in world coordinates), `position` is the optical centre in the world.
//   - Intrinsics (OpenCV's): pixel (row, col) has its centre at image coordinates
//     (u, v) = (col, row); K = [f 0 cx; 0 f cy; 0 0 1] with square pixels,
//     f = (height / 2) / tan(fovy / 2), cx = (width - 1) / 2, cy = (height - 1) / 2.
//     A world point p is seen at z * (u, v, 1) = K * rotation^T * (p - position).
//
// The RGB image is drawn with the lights, shadows and multisampling of RendererOptions; the
// hand's geoms are in geom group 3 (hand.hpp) and groups 3-5 are hidden by default, so views
// show the scene without the hand, as the paper's images do. Sites are never drawn.
//
// Rendering is deterministic: the same scene state and camera give the same bytes.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>

#include "smoothbeta/sim/world.hpp"
#include "smoothbeta/vision/camera.hpp"

namespace smoothbeta::sim {

// A viewpoint on a sphere around a point (vision/camera.hpp: OrbitCamera, the type a view
// folder records): the camera sits at
//   lookat + distance * (cos(el) cos(az), cos(el) sin(az), sin(el))
// (az = azimuth, el = elevation, in degrees; elevation > 0 is above the look-at point) and looks
// at `lookat`. The image's up direction is the world's +z projected into the image (for
// elevation = +-90, where that is undefined, the image top points to -(cos az, sin az, 0)).
// This is MuJoCo's free camera with azimuth + 180 and elevation negated.
using Camera = vision::OrbitCamera;

struct RendererOptions {
  int width = 640;
  int height = 480;
  int multisamples = 4;  // anti-aliasing of the RGB image (0: none); depth/segmentation: none
  bool shadows = true;   // lights with cast_shadow throw shadows
  // MuJoCo's geom groups 0-5 drawn (MuJoCo's default shows 0-2; the hand is in group 3).
  std::array<bool, 6> geom_groups{true, true, true, false, false, false};

  void validate() const;
};

// One rendered view and the camera that saw it.
struct View {
  cv::Mat rgb;           // CV_8UC3, BGR
  cv::Mat depth;         // CV_32F, metres along the optical axis, +inf for background
  cv::Mat segmentation;  // CV_32S, body id, -1 for none
  Camera camera;
  Eigen::Matrix3d intrinsics = Eigen::Matrix3d::Identity();  // K
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();    // world from camera
  Eigen::Vector3d position = Eigen::Vector3d::Zero();        // optical centre, world

  int width() const { return rgb.cols; }
  int height() const { return rgb.rows; }
  // The world direction of the ray through (row, col) (continuous; integers are pixel
  // centres), scaled so that its component along the optical axis is 1: the world point at
  // depth d on that ray is position + d * ray(row, col).
  Eigen::Vector3d ray(double row, double col) const;
  // The world point at depth d (along the optical axis) behind image position (row, col).
  Eigen::Vector3d unproject(double row, double col, double depth) const;
  // The world point seen at pixel (row, col): unproject with the depth image's value. All NaN
  // for a background pixel. Throws std::out_of_range outside the image.
  Eigen::Vector3d point(int row, int col) const;
  // The camera as a view folder records it (intrinsics and pose).
  vision::PinholeCamera pinhole() const { return {intrinsics, rotation, position}; }
  // Where a world point appears: (row, col, depth), continuous image coordinates (round to get
  // the pixel) and its depth along the optical axis (<= 0: behind the camera).
  Eigen::Vector3d project(const Eigen::Vector3d& point) const;
};

// An OSMesa OpenGL context and MuJoCo's GPU-side copy of one model (mjrContext). Creating the
// context costs tens of milliseconds and a new model's upload (textures, meshes) about as much,
// so keep one Renderer and render many views; it re-uploads only when given a different World
// (World::uid). Not thread-safe: use one Renderer per thread (OSMesa makes the context current
// on the calling thread at each render).
class Renderer {
 public:
  // Throws std::invalid_argument for bad options, std::runtime_error if no OpenGL context.
  explicit Renderer(const RendererOptions& options = {});
  ~Renderer();
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The world as it is now (its mjData; call World::forward after changing positions by hand).
  View render(const World& world, const Camera& camera);
  const RendererOptions& options() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace smoothbeta::sim
