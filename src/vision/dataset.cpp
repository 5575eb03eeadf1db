#include "smoothbeta/vision/dataset.hpp"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "camera_json.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/vision/image_read.hpp"

namespace smoothbeta::vision {

namespace {

namespace fs = std::filesystem;

std::string file_in(const std::string& dir, const std::string& name) {
  return (fs::path(dir) / name).string();
}

// The string at `key` of `entry`, "" if absent and optional; FileError otherwise.
std::string text_field(const nlohmann::json& entry, const std::string& key, bool required,
                       const std::string& json_path, const std::string& where) {
  if (!entry.contains(key)) {
    if (required) throw FileError(json_path, where + ": no \"" + key + "\"");
    return "";
  }
  if (!entry[key].is_string() || entry[key].get<std::string>().empty())
    throw FileError(json_path, where + ": \"" + key + "\" must be a non-empty file name");
  return entry[key].get<std::string>();
}

cv::Mat read_float_map(const std::string& path, const cv::Size& size) {
  const NpyArray a = read_npy(path);
  if (a.shape.size() != 2 || a.shape[0] != static_cast<std::size_t>(size.height) ||
      a.shape[1] != static_cast<std::size_t>(size.width))
    throw FileError(path, "expected a " + std::to_string(size.height) + " x " +
                              std::to_string(size.width) + " array (the image's size)");
  cv::Mat m(size, CV_32F);
  for (int r = 0; r < size.height; ++r)
    for (int c = 0; c < size.width; ++c)
      m.at<float>(r, c) = static_cast<float>(a.values[static_cast<std::size_t>(r) * size.width + c]);
  return m;
}

}  // namespace

ViewSet read_view_set(const std::string& dir) {
  const std::string path = file_in(dir, "views.json");
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(read_file(path, FileContents::kText));
  } catch (const nlohmann::json::exception& e) {
    throw FileError(path, std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object() || !root.contains("views") || !root["views"].is_array())
    throw FileError(path, "expected an object with a \"views\" array");
  ViewSet set;
  set.dir = dir;
  if (root.contains("object") && root["object"].is_string()) set.object = root["object"];
  for (std::size_t i = 0; i < root["views"].size(); ++i) {
    const nlohmann::json& entry = root["views"][i];
    const std::string where = "views[" + std::to_string(i) + "]";
    if (!entry.is_object()) throw FileError(path, where + " is not an object");
    ViewRecord v;
    v.index = static_cast<int>(i);
    v.image = text_field(entry, "image", true, path, where);
    v.mask = text_field(entry, "mask", true, path, where);
    v.probability = text_field(entry, "probability", false, path, where);
    v.depth = text_field(entry, "depth", false, path, where);
    v.segmentation = text_field(entry, "segmentation", false, path, where);
    for (const std::string* name : {&v.image, &v.mask, &v.probability, &v.depth, &v.segmentation}) {
      if (name->empty()) continue;
      // docs/DATASET.md: the files are the folder's own, so that the folder is the data set.
      const fs::path relative(*name);
      if (relative.is_absolute())
        throw FileError(path, where + ": '" + *name +
                                  "' is an absolute path; file names are "
                                  "relative to the folder");
      for (const fs::path& part : relative)
        if (part == "..")
          throw FileError(path, where + ": '" + *name +
                                    "' leaves the folder (..); file names "
                                    "are relative to it");
      if (!fs::is_regular_file(file_in(dir, *name)))
        throw FileError(path, where + ": file " + file_in(dir, *name) + " does not exist");
    }
    try {
      v.graspable = cv::countNonZero(load_view(set, v).mask) > 0;
    } catch (const FileError& e) {  // say which entry named the file
      throw FileError(path, where + ": " + e.what());
    }
    if (entry.contains("graspable") &&
        (!entry["graspable"].is_boolean() || entry["graspable"].get<bool>() != v.graspable))
      throw FileError(path, where + ": \"graspable\" must be true or false and agree with the "
                                    "mask " + v.mask + " (which has " +
                                    (v.graspable ? "grasp points" : "none") + ")");
    if (entry.contains("camera")) {
      try {
        v.camera = internal::camera_from_json(entry["camera"]);
      } catch (const std::invalid_argument& e) {
        throw FileError(path, where + ": " + e.what());
      }
    }
    set.views.push_back(std::move(v));
  }
  if (set.views.empty()) throw FileError(path, "no views");
  return set;
}

void write_view_set(const ViewSet& set) {
  nlohmann::json root;
  root["object"] = set.object;
  root["views"] = nlohmann::json::array();
  for (const ViewRecord& v : set.views) {
    nlohmann::json entry{{"index", v.index}, {"image", v.image}, {"mask", v.mask},
                         {"graspable", v.graspable}};
    if (!v.probability.empty()) entry["probability"] = v.probability;
    if (!v.depth.empty()) entry["depth"] = v.depth;
    if (!v.segmentation.empty()) entry["segmentation"] = v.segmentation;
    if (v.camera) entry["camera"] = internal::camera_to_json(*v.camera);
    root["views"].push_back(entry);
  }
  write_file_atomic(file_in(set.dir, "views.json"), root.dump(2) + "\n");
}

LoadedView load_view(const ViewSet& set, const ViewRecord& view) {
  LoadedView out;
  const std::string image_path = file_in(set.dir, view.image);
  const std::string mask_path = file_in(set.dir, view.mask);
  // A view folder may come from anywhere: its images are held to the pixel limit, from their
  // headers and while they are decoded, as every image of the command line is (image_read.hpp).
  out.image = imread_within_limits(image_path, cv::IMREAD_COLOR);
  if (out.image.empty()) throw FileError(image_path, "cannot read the image");
  const cv::Mat mask = imread_within_limits(mask_path, cv::IMREAD_GRAYSCALE);
  if (mask.empty()) throw FileError(mask_path, "cannot read the mask");
  if (mask.size() != out.image.size())
    throw FileError(mask_path, "the mask's size differs from the image's");
  out.mask = mask > 0;
  out.mask /= 255;
  if (!view.probability.empty())
    out.probability = read_float_map(file_in(set.dir, view.probability), out.image.size());
  if (!view.depth.empty()) {
    const std::string depth_path = file_in(set.dir, view.depth);
    out.depth = read_float_map(depth_path, out.image.size());
    // docs/DATASET.md: metres along the camera axis, +inf where nothing is seen. A NaN or a
    // depth <= 0 is no distance, and a grasp there would be tried at no point at all.
    for (int r = 0; r < out.depth.rows; ++r)
      for (int c = 0; c < out.depth.cols; ++c) {
        const float d = out.depth.at<float>(r, c);
        if (!(d > 0.0f))
          throw FileError(depth_path, "depth " + std::to_string(d) + " at row " +
                                          std::to_string(r) + ", column " + std::to_string(c) +
                                          ": depths are > 0 metres, +inf where nothing is seen");
      }
  }
  if (!view.segmentation.empty())
    out.segmentation = read_float_map(file_in(set.dir, view.segmentation), out.image.size());
  return out;
}

}  // namespace smoothbeta::vision
