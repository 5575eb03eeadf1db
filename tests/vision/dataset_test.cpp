// The view folder (vision/dataset.hpp) and its cameras (vision/camera.hpp): the camera's JSON
// round trip, its groups given whole or not at all, the pinhole geometry against the projection
// written out here, and a folder written, read back and refused when malformed.
#include "smoothbeta/vision/dataset.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "scoped_limits.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/limits.hpp"
#include "smoothbeta/npy.hpp"
#include "test_util.hpp"

namespace smoothbeta::vision {
namespace {

ViewCamera full_camera() {
  ViewCamera c;
  PinholeCamera p;
  p.intrinsics << 500.25, 0.0, 319.5, 0.0, 500.25, 239.5, 0.0, 0.0, 1.0;
  p.rotation = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  p.position = Eigen::Vector3d(0.1, -0.2, 0.45);
  c.pinhole = p;
  OrbitCamera o;
  o.azimuth = 17.1;
  o.elevation = 44.0;
  o.distance = 0.5;
  o.lookat = Eigen::Vector3d(0.0, 0.01, 0.03);
  c.orbit = o;
  c.object = "martini_glass";
  c.object_body = 7;
  c.ground_truth = "abc123";
  c.other["lens"] = R"({"k":[1,2],"model":"x"})";  // compact, keys sorted, as parsing gives it
  return c;
}

void expect_same(const ViewCamera& a, const ViewCamera& b) {
  ASSERT_EQ(a.pinhole.has_value(), b.pinhole.has_value());
  if (a.pinhole) {
    EXPECT_EQ(a.pinhole->intrinsics, b.pinhole->intrinsics);
    EXPECT_EQ(a.pinhole->rotation, b.pinhole->rotation);  // bit for bit: shortest exact form
    EXPECT_EQ(a.pinhole->position, b.pinhole->position);
  }
  ASSERT_EQ(a.orbit.has_value(), b.orbit.has_value());
  if (a.orbit) {
    EXPECT_EQ(a.orbit->azimuth, b.orbit->azimuth);
    EXPECT_EQ(a.orbit->elevation, b.orbit->elevation);
    EXPECT_EQ(a.orbit->distance, b.orbit->distance);
    EXPECT_EQ(a.orbit->lookat, b.orbit->lookat);
    EXPECT_EQ(a.orbit->fovy, b.orbit->fovy);
  }
  EXPECT_EQ(a.object, b.object);
  EXPECT_EQ(a.object_body, b.object_body);
  EXPECT_EQ(a.ground_truth, b.ground_truth);
  EXPECT_EQ(a.other, b.other);
}

// The message of the std::invalid_argument parse_view_camera throws, "" if none.
std::string parse_error(const std::string& json) {
  try {
    parse_view_camera(json);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ViewCamera, JsonRoundTrip) {
  const ViewCamera c = full_camera();
  expect_same(parse_view_camera(view_camera_json(c)), c);
  const ViewCamera empty = parse_view_camera("{}");
  EXPECT_FALSE(empty.pinhole || empty.orbit || empty.object_body);
  EXPECT_TRUE(empty.object.empty() && empty.other.empty());
  EXPECT_EQ(view_camera_json(empty), "{}");
}

TEST(ViewCamera, ReadsTheKeysAsDocumented) {
  const ViewCamera c = parse_view_camera(
      R"({"intrinsics": [2, 0, 3, 0, 2, 1, 0, 0, 1], "rotation": [1, 0, 0, 0, 1, 0, 0, 0, 1],
          "position": [1, 2, 3], "object": "ball", "object_body": 4, "note": "kept"})");
  ASSERT_TRUE(c.pinhole);
  EXPECT_EQ(c.pinhole->intrinsics(0, 2), 3.0);
  EXPECT_EQ(c.pinhole->intrinsics(1, 2), 1.0);
  EXPECT_EQ(c.pinhole->position, Eigen::Vector3d(1, 2, 3));
  EXPECT_FALSE(c.orbit);
  EXPECT_EQ(c.object, "ball");
  EXPECT_EQ(c.object_body, 4);
  EXPECT_EQ(c.other.at("note"), "\"kept\"");
}

TEST(ViewCamera, GroupsComeWholeAndTypesAreChecked) {
  EXPECT_NE(parse_error(R"({"intrinsics": [1,0,0,0,1,0,0,0,1], "position": [0,0,0]})")
                .find("\"rotation\" is missing"),
            std::string::npos);
  EXPECT_NE(parse_error(R"({"azimuth": 0, "elevation": 45})").find("\"distance\" is missing"),
            std::string::npos);
  EXPECT_NE(parse_error(R"({"object_body": "3"})").find("object_body"), std::string::npos);
  EXPECT_NE(parse_error(R"({"object": 3})").find("\"object\""), std::string::npos);
  EXPECT_NE(parse_error(R"({"intrinsics": [1,0,0,0,1,0,0,0], "rotation": [1,0,0,0,1,0,0,0,1],
                           "position": [0,0,0]})")
                .find("9 numbers"),
            std::string::npos);
  EXPECT_NE(parse_error(R"({"intrinsics": [0,0,0,0,0,0,0,0,0], "rotation": [1,0,0,0,1,0,0,0,1],
                           "position": [0,0,0]})")
                .find("invertible"),
            std::string::npos);
  EXPECT_NE(parse_error("[1, 2]").find("object"), std::string::npos);
  EXPECT_NE(parse_error("{").find("JSON"), std::string::npos);
}

// unproject inverts the projection z (u, v, 1) = K R^T (p - position), with u = col, v = row,
// also for a K with skew.
TEST(PinholeCamera, UnprojectInvertsTheProjection) {
  PinholeCamera cam = *full_camera().pinhole;
  for (const double skew : {0.0, 3.5}) {
    cam.intrinsics(0, 1) = skew;
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(0.05, -0.1, 0.02),
                                     Eigen::Vector3d(-0.2, 0.3, 0.1)}) {
      const Eigen::Vector3d q = cam.intrinsics * cam.rotation.transpose() * (p - cam.position);
      const double z = q.z(), u = q.x() / z, v = q.y() / z;
      const Eigen::Vector3d back = cam.unproject(v, u, z);
      EXPECT_LT((back - p).norm(), 1e-12) << "skew " << skew << ", point " << p.transpose();
    }
  }
}

TEST(OrbitCamera, ValidateNamesTheField) {
  OrbitCamera o;
  EXPECT_NO_THROW(o.validate());
  o.elevation = 91;
  try {
    o.validate();
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("elevation"), std::string::npos) << e.what();
  }
  o = OrbitCamera();
  o.distance = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

// Two 8 x 6 views, the second with a camera and a grasp point.
ViewSet small_folder(const std::string& dir) {
  ViewSet set;
  set.dir = dir;
  set.object = "thing";
  for (int i = 0; i < 2; ++i) {
    cv::Mat image(6, 8, CV_8UC3, cv::Scalar(10, 20, 30 + i));
    cv::Mat mask = cv::Mat::zeros(6, 8, CV_8U);
    if (i == 1) mask.at<unsigned char>(2, 3) = 255;
    ViewRecord v;
    v.index = i;
    v.image = "v" + std::to_string(i) + ".png";
    v.mask = "v" + std::to_string(i) + "_mask.png";
    v.graspable = i == 1;
    if (i == 1) v.camera = full_camera();
    cv::imwrite(dir + "/" + v.image, image);
    cv::imwrite(dir + "/" + v.mask, mask);
    set.views.push_back(v);
  }
  write_view_set(set);
  return set;
}

TEST(ViewSet, WrittenAndReadBack) {
  const std::string dir = testing::temp_dir("dataset_roundtrip");
  small_folder(dir);
  const ViewSet set = read_view_set(dir);
  EXPECT_EQ(set.object, "thing");
  ASSERT_EQ(set.views.size(), 2u);
  EXPECT_FALSE(set.views[0].camera);
  EXPECT_FALSE(set.views[0].graspable);
  ASSERT_TRUE(set.views[1].camera);
  expect_same(*set.views[1].camera, full_camera());
  const LoadedView data = load_view(set, set.views[1]);
  EXPECT_EQ(data.mask.at<unsigned char>(2, 3), 1);
  EXPECT_EQ(cv::countNonZero(data.mask), 1);
  EXPECT_EQ(data.image.at<cv::Vec3b>(0, 0), cv::Vec3b(10, 20, 31));
  EXPECT_TRUE(data.depth.empty() && data.probability.empty());
}

TEST(ViewSet, ImagesPastThePixelLimitAreRefusedBeforeDecoding) {
  // The 8 x 6 views hold 48 pixels: a limit of 47 refuses them from their headers.
  const std::string dir = testing::temp_dir("dataset_limit");
  small_folder(dir);
  const ViewSet set = read_view_set(dir);
  InputLimits limits;
  limits.max_image_pixels = 47;
  {
    const smoothbeta::testing::ScopedInputLimits below(limits);
    try {
      load_view(set, set.views[0]);
      ADD_FAILURE() << "a view past the pixel limit was decoded";
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), dir + "/v0.png");
      EXPECT_NE(std::string(e.what()).find("8 x 6 pixels"), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(load_view(set, set.views[0]));
}

TEST(ViewSet, AMalformedCameraNamesTheFileAndTheView) {
  const std::string dir = testing::temp_dir("dataset_bad_camera");
  small_folder(dir);
  write_file_atomic(dir + "/views.json", R"({"views": [
    {"image": "v0.png", "mask": "v0_mask.png"},
    {"image": "v1.png", "mask": "v1_mask.png", "camera": {"object_body": 2.5}}]})");
  try {
    read_view_set(dir);
    FAIL() << "no exception";
  } catch (const FileError& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.path(), dir + "/views.json");
    EXPECT_NE(m.find("views[1]"), std::string::npos) << m;
    EXPECT_NE(m.find("object_body"), std::string::npos) << m;
  }
}

// docs/DATASET.md: the files are the folder's own. An absolute path or one that leaves the
// folder is refused by the index, and a file that cannot be read as an image is reported with
// the entry that names it (issue 11: /etc/passwd was read and reported without either).
TEST(ViewSet, FilesOutsideTheFolderAndUnreadableImagesNameTheEntry) {
  const std::string dir = testing::temp_dir("dataset_escape");
  small_folder(dir);
  std::ofstream(dir + "/notes.txt") << "not an image\n";
  const std::pair<std::string, std::string> cases[] = {
      {R"({"views": [{"image": "/etc/hostname", "mask": "v0_mask.png"}]})", "absolute path"},
      {R"({"views": [{"image": "../x/v0.png", "mask": "v0_mask.png"}]})", "leaves the folder"},
      {R"({"views": [{"image": "v0.png", "mask": "v0_mask.png"},
                    {"image": "notes.txt", "mask": "v0_mask.png"}]})",
       "views[1]: "}};
  for (const auto& [json, fragment] : cases) {
    write_file_atomic(dir + "/views.json", json);
    try {
      read_view_set(dir);
      ADD_FAILURE() << "no exception for " << json;
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), dir + "/views.json") << e.what();
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  }
}

// A depth is a distance: NaN or <= 0 is refused with the file and the pixel, +inf (nothing seen)
// is not (issue 11: a NaN depth was tried as a grasp at no point).
TEST(ViewSet, DepthsMustBePositiveOrInfinite) {
  const std::string dir = testing::temp_dir("dataset_depth");
  ViewSet set = small_folder(dir);
  std::vector<float> depth(48, 0.5f);
  depth[1] = std::numeric_limits<float>::infinity();
  write_npy(dir + "/d.npy", depth.data(), {6, 8});
  set.views[0].depth = "d.npy";
  EXPECT_NO_THROW(load_view(set, set.views[0]));
  for (const float bad : {std::numeric_limits<float>::quiet_NaN(), 0.0f, -1.0f}) {
    depth[9] = bad;  // row 1, column 1
    write_npy(dir + "/d.npy", depth.data(), {6, 8});
    try {
      load_view(set, set.views[0]);
      ADD_FAILURE() << "depth " << bad << " accepted";
    } catch (const FileError& e) {
      EXPECT_EQ(e.path(), dir + "/d.npy");
      EXPECT_NE(std::string(e.what()).find("row 1, column 1"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace smoothbeta::vision
