// The view folder (docs/DATASET.md): the views of one object, each an image with its grasp
// points marked, as `smoothbeta render` writes it and as a user writes it for real images. The
// grasping experiments (paper Sec. 6.3) read their data in this form; the reader and writer
// here hold no experiment policy.
//
//   DIR/views.json             {"object": NAME, "views": [{"index": i, "image": FILE,
//                               "mask": FILE, "graspable": bool, optional "probability",
//                               "depth", "segmentation" files and "camera": {...}
//                               (vision/camera.hpp)}, ...]}
//   DIR/<image>                8-bit colour image (PNG, JPEG, ...)
//   DIR/<mask>                 8-bit single-channel image, non-zero = a grasp point
//   DIR/<probability>          optional .npy float H x W: the true success probability
//   DIR/<depth>, <segmentation> optional .npy float H x W (metres) and int-valued body ids
//
// File names are relative to DIR. A view is "graspable" if its mask has a point; views.json
// may say so explicitly, and then it must agree with the mask.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "smoothbeta/vision/camera.hpp"

namespace smoothbeta::vision {

struct ViewRecord {
  int index = 0;
  std::string image, mask, probability, depth, segmentation;  // file names in the folder
  bool graspable = false;
  std::optional<ViewCamera> camera;  // the entry's "camera", if it has one
};

struct ViewSet {
  std::string dir;
  std::string object;
  std::vector<ViewRecord> views;
};

// Reads DIR/views.json. FileError naming the file and the entry for anything malformed
// (missing keys, wrong types, a malformed camera, files that do not exist, a mask that
// disagrees with "graspable").
ViewSet read_view_set(const std::string& dir);
// Writes DIR/views.json (atomically) for the views, whose files must already be in DIR.
void write_view_set(const ViewSet& set);

struct LoadedView {
  cv::Mat image;        // CV_8UC3, BGR
  cv::Mat mask;         // CV_8U, 1 where a grasp point is, 0 elsewhere; the image's size
  cv::Mat probability;  // CV_32F or empty
  cv::Mat depth;        // CV_32F metres (+inf: nothing seen) or empty
  cv::Mat segmentation; // CV_32F body ids (-1: nothing seen) or empty
};

// FileError naming the file if an image cannot be read, or sizes differ between the files.
LoadedView load_view(const ViewSet& set, const ViewRecord& view);

}  // namespace smoothbeta::vision
