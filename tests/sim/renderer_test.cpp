// Rendering: a sphere's image against the pinhole model computed here, independently of the
// renderer (camera pose and intrinsics from the conventions written in renderer.hpp).
#include "smoothbeta/sim/renderer.hpp"

#include <boost/math/constants/constants.hpp>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace smoothbeta::sim {
namespace {

constexpr double kPi = boost::math::double_constants::pi;
constexpr double kRadius = 0.05;
constexpr int kWidth = 160;
constexpr int kHeight = 120;

MjcfParts scene_piece() {
  MjcfParts parts;
  parts.worldbody =
      "<body name=\"object\" pos=\"0 0 0.05\"><freejoint/><geom name=\"object_ball\" "
      "type=\"sphere\" size=\"0.05\" rgba=\"0.8 0.1 0.1 1\" mass=\"0.1\"/></body>\n"
      // A second body of two geoms, out of the way of the ball, for the id mapping.
      "<body name=\"post\" pos=\"0.25 0.2 0.05\"><geom type=\"box\" size=\"0.02 0.02 0.05\"/>"
      "<geom type=\"sphere\" pos=\"0 0 0.07\" size=\"0.03\"/></body>\n";
  return parts;
}

// The pinhole camera of renderer.hpp, written out again for the test.
struct Pinhole {
  Eigen::Vector3d position;
  Eigen::Matrix3d axes;  // columns: right, down, forward
  double f, cx, cy;
  explicit Pinhole(const Camera& c, int width, int height) {
    const double az = c.azimuth * kPi / 180, el = c.elevation * kPi / 180;
    const Eigen::Vector3d out(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
    const Eigen::Vector3d up(-std::sin(el) * std::cos(az), -std::sin(el) * std::sin(az),
                             std::cos(el));
    position = c.lookat + c.distance * out;
    axes.col(2) = -out;
    axes.col(0) = (-out).cross(up);
    axes.col(1) = -up;
    f = 0.5 * height / std::tan(0.5 * c.fovy * kPi / 180);
    cx = 0.5 * (width - 1);
    cy = 0.5 * (height - 1);
  }
  // Ray through the centre of pixel (row, col), with unit component along the optical axis.
  Eigen::Vector3d ray(int row, int col) const {
    return axes * Eigen::Vector3d((col - cx) / f, (row - cy) / f, 1.0);
  }
};

// Depth (along the optical axis) where the ray o + t v first meets the sphere, or -1.
double sphere_hit(const Eigen::Vector3d& o, const Eigen::Vector3d& v, const Eigen::Vector3d& c,
                  double r) {
  const Eigen::Vector3d w = o - c;
  const double a = v.squaredNorm(), b = 2 * v.dot(w), q = w.squaredNorm() - r * r;
  const double disc = b * b - 4 * a * q;
  if (disc < 0) return -1;
  return (-b - std::sqrt(disc)) / (2 * a);
}

class RendererTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    world_ = std::make_unique<World>(std::vector<MjcfParts>{scene_piece()});
    RendererOptions options;
    options.width = kWidth;
    options.height = kHeight;
    renderer_ = std::make_unique<Renderer>(options);
  }
  static void TearDownTestSuite() {
    renderer_.reset();
    world_.reset();
  }
  Eigen::Vector3d ball_centre() const {
    const int g = world_->geom_id("object_ball");
    return Eigen::Vector3d(world_->data()->geom_xpos[3 * g], world_->data()->geom_xpos[3 * g + 1],
                           world_->data()->geom_xpos[3 * g + 2]);
  }
  Camera at_ball(double azimuth, double elevation, double distance) const {
    Camera c;
    c.azimuth = azimuth;
    c.elevation = elevation;
    c.distance = distance;
    c.lookat = ball_centre();
    return c;
  }
  static std::unique_ptr<World> world_;
  static std::unique_ptr<Renderer> renderer_;
};
std::unique_ptr<World> RendererTest::world_;
std::unique_ptr<Renderer> RendererTest::renderer_;

TEST_F(RendererTest, ImagesHaveTheDocumentedTypesAndSizes) {
  const View view = renderer_->render(*world_, at_ball(30, 30, 0.4));
  EXPECT_EQ(view.rgb.type(), CV_8UC3);
  EXPECT_EQ(view.depth.type(), CV_32F);
  EXPECT_EQ(view.segmentation.type(), CV_32S);
  EXPECT_EQ(view.width(), kWidth);
  EXPECT_EQ(view.height(), kHeight);
  EXPECT_EQ(view.depth.size(), view.rgb.size());
  EXPECT_EQ(view.segmentation.size(), view.rgb.size());
}

// A camera at the ball's look-at point sees a disc centred on the principal point of radius
// f r / sqrt(D^2 - r^2) (the cone tangent to the sphere). Counting pixel centres inside a circle
// of ~18 px radius errs by a few pixels of area (~0.05 px of radius); the 64 x 48 tessellation
// shrinks the silhouette by at most r (1 - cos(pi / 64)) = 0.1% (0.02 px). So 0.25 px.
TEST_F(RendererTest, SphereIsADiscOfTheProjectedRadius) {
  for (const auto& [az, el, dist] :
       {std::tuple{30.0, 30.0, 0.4}, {200.0, 60.0, 0.3}, {-75.0, 10.0, 0.5}}) {
    const Camera camera = at_ball(az, el, dist);
    const View view = renderer_->render(*world_, camera);
    const Pinhole pin(camera, kWidth, kHeight);
    const double expected = pin.f * kRadius / std::sqrt(dist * dist - kRadius * kRadius);
    const int ball = world_->object_body();
    double count = 0, sum_row = 0, sum_col = 0;
    for (int r = 0; r < kHeight; ++r) {
      for (int c = 0; c < kWidth; ++c) {
        if (view.segmentation.at<int>(r, c) != ball) continue;
        ++count;
        sum_row += r;
        sum_col += c;
        // Nothing outside the disc (one pixel of slack for the boundary).
        EXPECT_LE(std::hypot(r - pin.cy, c - pin.cx), expected + 1.0);
      }
    }
    ASSERT_GT(count, 100) << "azimuth " << az;
    EXPECT_NEAR(std::sqrt(count / kPi), expected, 0.25) << "azimuth " << az;
    EXPECT_NEAR(sum_row / count, pin.cy, 0.25);
    EXPECT_NEAR(sum_col / count, pin.cx, 0.25);
  }
}

// Depth against the ray-sphere intersection. The drawn sphere is a polyhedron inscribed in the
// true one: with 64 slices and 48 stacks a facet lies at most r (1 - cos(3.4 deg)) = 0.09 mm
// inside, which along a ray at incidence a is 0.09 mm / cos(a). For rays within 0.5 r of the
// centre (cos a >= 0.87) that is 0.1 mm; within 0.97 r (cos a >= 0.24), 0.37 mm. The 24-bit
// depth buffer adds under 1 um at 0.4 m. Tolerances: 0.15 mm and 0.5 mm.
TEST_F(RendererTest, SphereDepthMatchesTheGeometry) {
  const Camera camera = at_ball(30, 30, 0.4);
  const View view = renderer_->render(*world_, camera);
  const Pinhole pin(camera, kWidth, kHeight);
  const Eigen::Vector3d c = ball_centre();
  int central = 0, outer = 0;
  for (int r = 0; r < kHeight; ++r) {
    for (int col = 0; col < kWidth; ++col) {
      const Eigen::Vector3d v = pin.ray(r, col);
      const Eigen::Vector3d w = c - pin.position;
      const double miss = (w - w.dot(v) / v.squaredNorm() * v).norm();  // ray to centre
      if (miss > 0.97 * kRadius) continue;
      const double t = sphere_hit(pin.position, v, c, kRadius);
      ASSERT_GT(t, 0);
      const double d = view.depth.at<float>(r, col);
      if (miss < 0.5 * kRadius) {
        EXPECT_NEAR(d, t, 1.5e-4) << r << ", " << col;
        ++central;
      } else {
        EXPECT_NEAR(d, t, 5e-4) << r << ", " << col;
        ++outer;
      }
    }
  }
  EXPECT_GT(central, 100);
  EXPECT_GT(outer, 100);
}

// Segmentation and depth tell the same story: the points of ball pixels lie on the ball's
// (tessellated) surface, every other pixel with a depth is a point of the table or the post,
// and exactly the unlabelled pixels have no depth.
TEST_F(RendererTest, SegmentationAgreesWithDepth) {
  const Camera camera = at_ball(215, 30, 0.45);  // the post behind the ball
  const View view = renderer_->render(*world_, camera);
  const Eigen::Vector3d c = ball_centre();
  const int ball = world_->object_body();
  const int table = world_->body_id("world_table");
  const int post = world_->body_id("post");
  int counts[3] = {0, 0, 0};
  for (int r = 0; r < kHeight; ++r) {
    for (int col = 0; col < kWidth; ++col) {
      const int id = view.segmentation.at<int>(r, col);
      const float d = view.depth.at<float>(r, col);
      ASSERT_EQ(std::isfinite(d), id >= 0) << r << ", " << col;
      if (id < 0) continue;
      const Eigen::Vector3d p = view.point(r, col);
      if (id == ball) {
        // Between the inscribed polyhedron (0.09 mm inside) and the sphere, plus 0.05 mm.
        EXPECT_NEAR((p - c).norm(), kRadius - 0.045e-3, 0.1e-3) << r << ", " << col;
        ++counts[0];
      } else if (id == table) {
        EXPECT_NEAR(p.z(), 0.0, 1e-4) << r << ", " << col;
        EXPECT_GT((p - c).norm(), kRadius + 1e-3);
        ++counts[1];
      } else {
        EXPECT_EQ(id, post);
        EXPECT_GT(p.x(), 0.2);  // the post's side facing the camera, nowhere near the ball
        ++counts[2];
      }
    }
  }
  EXPECT_GT(counts[0], 100);
  EXPECT_GT(counts[1], 1000);
  EXPECT_GT(counts[2], 20);  // both geoms of the post report the post's body
}

TEST_F(RendererTest, RowsRunTopToBottomAndColoursAreBgr) {
  const View view = renderer_->render(*world_, at_ball(30, 30, 0.4));
  const int table = world_->body_id("world_table");
  // Looking down at 30 degrees, the bottom row is table and the top row sees past its edge.
  for (int col = 0; col < kWidth; ++col) {
    EXPECT_EQ(view.segmentation.at<int>(kHeight - 1, col), table);
    EXPECT_EQ(view.segmentation.at<int>(0, col), -1);
  }
  const cv::Vec3b centre = view.rgb.at<cv::Vec3b>(kHeight / 2, kWidth / 2);
  EXPECT_GT(centre[2], centre[0] + 50);  // red ball: the last channel is red
  EXPECT_GT(centre[2], centre[1] + 50);
  // The table is nearly grey (low saturation) where lit.
  const cv::Vec3b floor = view.rgb.at<cv::Vec3b>(kHeight - 3, 5);
  EXPECT_LT(std::abs(floor[2] - floor[0]), 30);
}

TEST_F(RendererTest, PointAndProjectAreInverse) {
  const View view = renderer_->render(*world_, at_ball(120, 45, 0.35));
  for (int r = 5; r < kHeight; r += 17) {
    for (int c = 3; c < kWidth; c += 23) {
      const Eigen::Vector3d p = view.point(r, c);
      if (!p.allFinite()) continue;
      const Eigen::Vector3d back = view.project(p);
      EXPECT_NEAR(back(0), r, 1e-9);
      EXPECT_NEAR(back(1), c, 1e-9);
      EXPECT_NEAR(back(2), view.depth.at<float>(r, c), 1e-9);
    }
  }
  // The look-at point is at the principal point, at the camera distance.
  const Eigen::Vector3d centre = view.project(ball_centre());
  EXPECT_NEAR(centre(0), 0.5 * (kHeight - 1), 1e-9);
  EXPECT_NEAR(centre(1), 0.5 * (kWidth - 1), 1e-9);
  EXPECT_NEAR(centre(2), 0.35, 1e-12);
  EXPECT_FALSE(view.project(view.position - view.rotation.col(2)).head<2>().allFinite());
  EXPECT_THROW(view.point(kHeight, 0), std::out_of_range);
  EXPECT_THROW(view.point(0, -1), std::out_of_range);
}

TEST_F(RendererTest, RenderingIsDeterministic) {
  const Camera camera = at_ball(10, 25, 0.5);
  const View a = renderer_->render(*world_, camera);
  const View other = renderer_->render(*world_, at_ball(100, 60, 0.3));  // something between
  const View b = renderer_->render(*world_, camera);
  EXPECT_EQ(cv::norm(a.rgb, b.rgb, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.depth, b.depth, cv::NORM_INF), 0);
  EXPECT_EQ(cv::norm(a.segmentation, b.segmentation, cv::NORM_INF), 0);
  EXPECT_GT(cv::norm(a.rgb, other.rgb, cv::NORM_INF), 0);
}

TEST_F(RendererTest, AnotherWorldIsUploadedAndTheFirstStillRenders) {
  MjcfParts moved;
  moved.worldbody =
      "<body name=\"object\" pos=\"0.1 0 0.05\"><freejoint/><geom type=\"sphere\" "
      "size=\"0.05\"/></body>\n";
  World second({moved});
  Camera camera = at_ball(90, 89, 0.5);  // from above
  const View there = renderer_->render(second, camera);
  const View here = renderer_->render(*world_, camera);
  const Eigen::Vector3d px = here.project(Eigen::Vector3d(0.1, 0, 0.1));
  EXPECT_EQ(there.segmentation.at<int>(std::lround(px(0)), std::lround(px(1))),
            second.object_body());
  EXPECT_EQ(here.segmentation.at<int>(kHeight / 2, kWidth / 2), world_->object_body());
}

TEST(Renderer, BadOptionsAndCamerasAreRefused) {
  RendererOptions o;
  o.width = 0;
  EXPECT_THROW(Renderer{o}, std::invalid_argument);
  o = RendererOptions{};
  o.multisamples = -1;
  EXPECT_THROW(Renderer{o}, std::invalid_argument);
  const auto bad = [](auto change, const std::string& field) {
    Camera c;
    change(c);
    try {
      c.validate();
      ADD_FAILURE() << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  bad([](Camera& c) { c.elevation = 91; }, "elevation");
  bad([](Camera& c) { c.distance = 0; }, "distance");
  bad([](Camera& c) { c.fovy = 0; }, "fovy");
  bad([](Camera& c) { c.azimuth = INFINITY; }, "azimuth");
  bad([](Camera& c) { c.lookat.x() = NAN; }, "lookat");
}

}  // namespace
}  // namespace smoothbeta::sim
