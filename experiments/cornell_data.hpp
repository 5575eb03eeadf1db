// The Cornell Grasping Dataset as the benchmark reads it: each image's files and its human-drawn
// grasp rectangles, the strict verdict at a pixel, folds that keep the poses of one object
// together, and the trials of the batch protocol (a grasp at every rectangle centre plus seeded
// background failures).
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <opencv2/core/types.hpp>
#include <string>
#include <vector>

namespace smoothbeta::experiments {

// One rectangle of a cpos/cneg file. The first two corners span one gripper plate.
struct GraspRectangle {
  std::array<cv::Point2d, 4> corners;  // x = column, y = row, in the file's order

  cv::Point2d centre() const;  // the mean of the corners
  // The closing direction (the plate edge corner0 -> corner1 turned by 90 degrees), in degrees
  // in [0, 180), counter-clockwise from the image x axis as seen on screen (rows grow downward).
  double angle_deg() const;
  // Inside or on the edge of the quadrilateral, taken as convex, in either winding.
  bool contains(const cv::Point2d& p) const;
};

struct CornellImage {
  int id = 0;  // NNNN of pcdNNNN
  std::string colour_path, depth_path;
  std::vector<GraspRectangle> positive, negative;
  int skipped = 0;  // rectangles dropped because a corner is NaN
};

// Every image of `folder` (files pcdNNNNr.png) with id in [first, last], sorted by id. Each
// needs its depth file pcdNNNNd.tiff (FileError if absent); a missing or empty rectangle file
// means no rectangles. FileError naming the file and line for a line that is not two numbers,
// a count of corner lines that is not a multiple of 4, or a value that is infinite. A rectangle
// with a NaN corner is dropped and counted in `skipped`. Blank lines are ignored.
std::vector<CornellImage> read_cornell_folder(const std::string& folder, int first = 0,
                                              int last = std::numeric_limits<int>::max());

// The benchmark's strict verdict: inside some positive rectangle and inside no negative one.
bool strict_hit(const CornellImage& image, const cv::Point2d& p);

// The fold of each of `images` images sorted by id. Consecutive ids are poses of one object, so
// the images are cut into `blocks` contiguous blocks of near-equal size (differing by at most
// one) and block b goes whole to fold b % folds. std::invalid_argument if folds < 2,
// blocks < folds or blocks > images.
std::vector<int> block_folds(std::size_t images, int folds, int blocks);

// One trial of the batch protocol.
struct CornellTrial {
  int image = 0;      // index into the images given to cornell_trials
  cv::Point2d pixel;  // x = column, y = row
  bool success = false;
  bool background = false;  // a seeded background draw, not a rectangle centre
};

// Per image, in order: a success at every positive rectangle's centre, a failure at every
// negative one's, then `background` failures at whole pixels drawn uniformly over a
// width x height image and at least `min_distance` from every rectangle centre of that image.
// The draws of an image come from std::mt19937_64 seeded with stream `id` of a stream of `seed`
// (seeds.hpp), so they depend on the seed and the image's id, not on the other images listed.
// std::runtime_error naming the image after 10000 rejected draws for one image;
// std::invalid_argument for a negative count or distance or an empty image size.
std::vector<CornellTrial> cornell_trials(const std::vector<CornellImage>& images, int background,
                                         double min_distance, std::uint64_t seed, int width,
                                         int height);

}  // namespace smoothbeta::experiments
