#include "smoothbeta/sim/renderer.hpp"

#include <GL/osmesa.h>

#include <Eigen/Geometry>
#include <boost/math/constants/constants.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/mjcf_text.hpp"
#include "sim/mujoco_errors.hpp"

namespace smoothbeta::sim {
namespace {

using internal::require;

constexpr double kPi = boost::math::double_constants::pi;
constexpr double kDegree = kPi / 180.0;

// The camera's optical centre and axes (world frame) for a Camera, in OpenCV's camera frame:
// columns right, down, forward.
void camera_pose(const Camera& camera, Eigen::Vector3d* position, Eigen::Matrix3d* rotation) {
  const double az = camera.azimuth * kDegree;
  const double el = camera.elevation * kDegree;
  const Eigen::Vector3d outward(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
  const Eigen::Vector3d forward = -outward;
  // The derivative of `outward` by elevation: +z projected into the image plane, and still
  // defined when looking straight down or up.
  const Eigen::Vector3d up(-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az),
                           std::cos(el));
  const Eigen::Vector3d right = forward.cross(up);
  *position = camera.lookat + camera.distance * outward;
  rotation->col(0) = right;
  rotation->col(1) = -up;
  rotation->col(2) = forward;
}

Eigen::Matrix3d intrinsics_for(const Camera& camera, int width, int height) {
  const double f = 0.5 * height / std::tan(0.5 * camera.fovy * kDegree);
  Eigen::Matrix3d k = Eigen::Matrix3d::Identity();
  k(0, 0) = f;
  k(1, 1) = f;
  k(0, 2) = 0.5 * (width - 1);
  k(1, 2) = 0.5 * (height - 1);
  return k;
}

}  // namespace

void RendererOptions::validate() const {
  require(width >= 1 && height >= 1 && width <= 8192 && height <= 8192,
          "renderer size " + std::to_string(width) + " x " + std::to_string(height) +
              " must lie in [1, 8192]");
  require(multisamples >= 0 && multisamples <= 16,
          "multisamples = " + std::to_string(multisamples) + " must lie in [0, 16]");
}

Eigen::Vector3d View::ray(double row, double col) const {
  const Eigen::Vector3d in_camera((col - intrinsics(0, 2)) / intrinsics(0, 0),
                                  (row - intrinsics(1, 2)) / intrinsics(1, 1), 1.0);
  return rotation * in_camera;
}

Eigen::Vector3d View::unproject(double row, double col, double depth) const {
  return position + depth * ray(row, col);
}

Eigen::Vector3d View::point(int row, int col) const {
  if (row < 0 || col < 0 || row >= depth.rows || col >= depth.cols) {
    throw std::out_of_range("pixel (" + std::to_string(row) + ", " + std::to_string(col) +
                            ") is outside the " + std::to_string(depth.cols) + " x " +
                            std::to_string(depth.rows) + " view");
  }
  const float d = depth.at<float>(row, col);
  if (!std::isfinite(d)) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  return unproject(row, col, d);
}

Eigen::Vector3d View::project(const Eigen::Vector3d& world_point) const {
  const Eigen::Vector3d q = rotation.transpose() * (world_point - position);
  if (!(q.z() > 0)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return Eigen::Vector3d(nan, nan, q.z());
  }
  return Eigen::Vector3d(intrinsics(1, 1) * q.y() / q.z() + intrinsics(1, 2),
                         intrinsics(0, 0) * q.x() / q.z() + intrinsics(0, 2), q.z());
}

// The GL context, MuJoCo's GPU copy of the last model rendered, and the read-back buffers.
struct Renderer::State {
  RendererOptions options;
  OSMesaContext context = nullptr;
  std::vector<unsigned char> window;  // OSMesa's default framebuffer (MuJoCo draws to an FBO)
  mjrContext gpu;
  mjvScene scene;
  mjvOption visual;
  bool have_model = false;
  std::uint64_t world_uid = 0;
  std::vector<unsigned char> rgb, ids;
  std::vector<float> depth;

  explicit State(const RendererOptions& o) : options(o) {
    mjr_defaultContext(&gpu);
    mjv_defaultScene(&scene);
    mjv_defaultOption(&visual);
    for (int g = 0; g < mjNGROUP; ++g) {
      visual.geomgroup[g] = options.geom_groups[g] ? 1 : 0;
      visual.sitegroup[g] = 0;  // sites are markers, not part of what a camera sees
    }
    context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
    if (context == nullptr) {
      throw std::runtime_error("sim::Renderer: OSMesa could not create an OpenGL context");
    }
    window.assign(static_cast<std::size_t>(options.width) * options.height * 4, 0);
    make_current();
    const std::size_t pixels = static_cast<std::size_t>(options.width) * options.height;
    rgb.resize(3 * pixels);
    ids.resize(3 * pixels);
    depth.resize(pixels);
  }

  ~State() {
    if (context == nullptr) return;
    if (OSMesaMakeCurrent(context, window.data(), GL_UNSIGNED_BYTE, options.width,
                          options.height)) {
      free_model();
    }
    OSMesaDestroyContext(context);
  }

  void make_current() {
    if (!OSMesaMakeCurrent(context, window.data(), GL_UNSIGNED_BYTE, options.width,
                           options.height)) {
      throw std::runtime_error("sim::Renderer: OSMesaMakeCurrent failed");
    }
  }

  void free_model() {
    if (!have_model) return;
    mjr_freeContext(&gpu);
    mjv_freeScene(&scene);
    have_model = false;
  }

  // Uploads the world's model unless it is the one already on the GPU.
  void use(const World& world) {
    if (have_model && world_uid == world.uid()) return;
    free_model();
    const mjModel* m = world.model();
    if (m->vis.map.znear * m->stat.extent < 1e-6) {
      // mjr_render would abort the process (mju_error) on a near plane this close.
      throw std::runtime_error("sim::Renderer: the model's near clipping plane is below 1e-6 m");
    }
    // The offscreen buffer's size and samples are read from the model; a shallow copy with this
    // renderer's values lets one model be rendered at any size (mjr_makeContext only reads it).
    mjModel sized = *m;
    sized.vis.global.offwidth = options.width;
    sized.vis.global.offheight = options.height;
    sized.vis.quality.offsamples = options.multisamples;
    mjr_defaultContext(&gpu);
    mjr_makeContext(&sized, &gpu, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &gpu);
    mjv_defaultScene(&scene);
    mjv_makeScene(m, &scene, 2 * m->ngeom + 200);
    have_model = true;
    world_uid = world.uid();
    if (gpu.currentBuffer != mjFB_OFFSCREEN || gpu.offWidth < options.width ||
        gpu.offHeight < options.height) {
      free_model();
      throw std::runtime_error("sim::Renderer: MuJoCo could not make a " +
                               std::to_string(options.width) + " x " +
                               std::to_string(options.height) + " offscreen buffer");
    }
  }
};

Renderer::Renderer(const RendererOptions& options) {
  options.validate();
  internal::install_mujoco_handlers();
  state_ = std::make_unique<State>(options);
}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

const RendererOptions& Renderer::options() const {
  if (!state_) throw std::logic_error("sim::Renderer: used after being moved from");
  return state_->options;
}

View Renderer::render(const World& world, const Camera& camera) {
  if (!state_) throw std::logic_error("sim::Renderer: used after being moved from");
  camera.validate();
  State& s = *state_;
  s.make_current();
  s.use(world);
  const mjModel* m = world.model();
  const int width = s.options.width;
  const int height = s.options.height;

  View view;
  view.camera = camera;
  camera_pose(camera, &view.position, &view.rotation);
  view.intrinsics = intrinsics_for(camera, width, height);

  // MuJoCo's free camera at the same pose places the headlight; the GL camera is then set
  // exactly (pose and frustum) so that the intrinsics above are what OpenGL draws.
  mjvCamera free_camera;
  mjv_defaultCamera(&free_camera);
  free_camera.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) free_camera.lookat[i] = camera.lookat(i);
  free_camera.distance = camera.distance;
  free_camera.azimuth = camera.azimuth + 180.0;
  free_camera.elevation = -camera.elevation;
  // mjv_updateScene takes mjData* but only reads it (it fills the scene, not the data).
  mjv_updateScene(m, const_cast<mjData*>(world.data()), &s.visual, nullptr, &free_camera, mjCAT_ALL,
                  &s.scene);
  const double znear = m->vis.map.znear * m->stat.extent;
  const double zfar = m->vis.map.zfar * m->stat.extent;
  for (mjvGLCamera& gl : s.scene.camera) {
    for (int i = 0; i < 3; ++i) {
      gl.pos[i] = static_cast<float>(view.position(i));
      gl.forward[i] = static_cast<float>(view.rotation(i, 2));
      gl.up[i] = static_cast<float>(-view.rotation(i, 1));
    }
    gl.frustum_near = static_cast<float>(znear);
    gl.frustum_far = static_cast<float>(zfar);
    gl.frustum_top = static_cast<float>(znear * std::tan(0.5 * camera.fovy * kDegree));
    gl.frustum_bottom = -gl.frustum_top;
    gl.frustum_center = 0;
  }
  s.scene.flags[mjRND_SHADOW] = s.options.shadows ? 1 : 0;
  s.scene.flags[mjRND_REFLECTION] = 0;
  s.scene.flags[mjRND_SKYBOX] = 0;
  s.scene.flags[mjRND_FOG] = 0;
  s.scene.flags[mjRND_HAZE] = 0;
  const mjrRect viewport = {0, 0, width, height};

  // Pass 1: geom index + 1 as colour, depth at the pixel centres (no multisampling here).
  s.scene.flags[mjRND_SEGMENT] = 1;
  s.scene.flags[mjRND_IDCOLOR] = 1;
  mjr_render(viewport, &s.scene, &s.gpu);
  mjr_readPixels(s.ids.data(), s.depth.data(), viewport, &s.gpu);
  // Pass 2: the lit, shadowed, anti-aliased image.
  s.scene.flags[mjRND_SEGMENT] = 0;
  s.scene.flags[mjRND_IDCOLOR] = 0;
  mjr_render(viewport, &s.scene, &s.gpu);
  mjr_readPixels(s.rgb.data(), nullptr, viewport, &s.gpu);

  // Scene geom segmentation ids -> body ids (-1 for decorations and anything not a geom).
  std::vector<int> body_of_segment(s.scene.ngeom + 1, -1);
  for (int i = 0; i < s.scene.ngeom; ++i) {
    const mjvGeom& g = s.scene.geoms[i];
    if (g.segid >= 0 && g.segid < s.scene.ngeom && g.objtype == mjOBJ_GEOM && g.objid >= 0 &&
        g.objid < m->ngeom) {
      body_of_segment[g.segid] = m->geom_bodyid[g.objid];
    }
  }

  view.rgb.create(height, width, CV_8UC3);
  view.depth.create(height, width, CV_32F);
  view.segmentation.create(height, width, CV_32S);
  const float infinity = std::numeric_limits<float>::infinity();
  for (int gl_row = 0; gl_row < height; ++gl_row) {
    const int row = height - 1 - gl_row;  // OpenGL's rows run bottom-up
    auto* bgr = view.rgb.ptr<unsigned char>(row);
    auto* depth = view.depth.ptr<float>(row);
    auto* body = view.segmentation.ptr<int>(row);
    for (int col = 0; col < width; ++col) {
      const std::size_t p = static_cast<std::size_t>(gl_row) * width + col;
      bgr[3 * col + 0] = s.rgb[3 * p + 2];
      bgr[3 * col + 1] = s.rgb[3 * p + 1];
      bgr[3 * col + 2] = s.rgb[3 * p + 0];
      const int colour = s.ids[3 * p] | (s.ids[3 * p + 1] << 8) | (s.ids[3 * p + 2] << 16);
      const int segment = colour - 1;
      body[col] = segment >= 0 && segment < s.scene.ngeom ? body_of_segment[segment] : -1;
      // The window depth d of a perspective frustum is f (z - n) / (z (f - n)); inverted:
      depth[col] = body[col] < 0
                       ? infinity
                       : static_cast<float>(znear * zfar / (zfar - s.depth[p] * (zfar - znear)));
    }
  }
  return view;
}

}  // namespace smoothbeta::sim
