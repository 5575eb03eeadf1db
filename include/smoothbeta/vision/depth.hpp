// Depth images, and which pixels of an RGB-D view show the object to grasp.
//
// Why the segmentation works the way it does:
// - The camera looks down at a table, so the table is the dominant surface of the depth image.
//   Its shape is fitted as a low-degree polynomial, not assumed flat, because the camera is
//   tilted and the table may sag; the fit is robust (only pixels near the last fit count
//   again) because the object, a wall behind the table or the floor beyond its edge must not
//   pull the surface toward them. It starts from the plane that most pixels of the lower half
//   of the image lie near: that is where a camera looking down sees the table, while a wall or
//   the floor may fill the top, and a least-squares start would be pulled toward a tall box.
// - Height above that surface finds most objects. Thin flat objects (a pen, a remote control
//   lying down) stand only millimetres above it, within the noise of the depth, so colour
//   decides there: the table's colour is fitted the same way, on table pixels only, as a smooth
//   surface per channel (the lighting and soft shadows vary across the table; degree 4, as a
//   lower degree leaves whole regions of it beyond colour_distance), and a pixel far from it
//   counts.
//   A shadow may be darker than that and then be included; a grasp aimed at it is the learner's
//   to judge.
// - Pixels far below the table (the floor beyond its edge) or far above it (a wall near the
//   camera) are not the object, whatever their colour.
// - An opening removes isolated pixels of noise, a closing fills the small gaps that specular
//   spots and the object's own markings leave.
// - Of what is left, the object is assumed near the image centre, as in the Cornell Grasping
//   Dataset: components touching the border (the floor, the table's edge, people) and small ones
//   are dropped, and the largest near the centre is chosen.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>

namespace smoothbeta::vision {

// A depth image from a file: a single-channel float TIFF (float32 as the Cornell Grasping
// Dataset ships; read through imread_within_limits) or, for a name ending in ".npy", a 2-D
// .npy of float32 or float64 (read_npy). CV_32F, one value per pixel, in the file's units
// (metres for Cornell). Missing values (NaN, infinite, zero or negative: what depth cameras
// write where they saw nothing) are kept, as NaN. smoothbeta::FileError naming the file for an
// unreadable file, more than one channel, an integer type, or no pixels.
cv::Mat read_depth(const std::string& path);

struct TableOptions {
  int degree = 2;          // the surface is a polynomial of this total degree in (u, v), 1..4
  int iterations = 6;      // fits: the first on the lower half's pixels within min_band of the
                           // plane most of them lie near, each later one on the inliers
  double min_band = 0.01;  // inlier band: max(min_band, 2.5 * median |residual| of the inliers)
  int step = 8;            // fit on every step-th row and column
  void validate() const;   // std::invalid_argument naming the bad option
};

// The height of every pixel above the table, in depth units, positive toward the camera:
// fitted_surface(u, v) - depth(u, v), the surface a polynomial in u = col / cols - 0.5,
// v = row / rows - 0.5 fitted by least squares to the sampled pixels. Missing depth (NaN,
// infinite, <= 0) is left out of the fit and gets height 0. CV_32F, the size of `depth`.
// std::invalid_argument for an empty or non-CV_32F image, or if fewer sample points than
// coefficients remain for a fit.
cv::Mat table_height(const cv::Mat& depth, const TableOptions& options = {});

struct SegmentOptions {
  TableOptions table;
  double min_height = 0.006;      // a pixel this far above the table is the object's (depth units)
  double max_height = 0.25;       // and no more (a wall in front of the camera is not)
  double below = 0.01;            // pixels more than this below the table (the floor) are not
  double colour_distance = 0.15;  // or one whose RGB in [0,1] is this far from the table's there
  int min_area = 30;              // components smaller than this (pixels) are noise
  double centre_scale = 0.1;      // a component's score falls as exp(-(d / s)^2), s this times
                                  // the image diagonal, d from its box's centre to the image's
  void validate() const;          // std::invalid_argument naming the bad option
};

// Which pixels show the object: CV_8U, 1 object, 0 not, the size of the images. `bgr` is CV_8UC3
// (as cv::imread gives), `depth` as read_depth gives, the same size. Table pixels are those
// within 2/3 of min_height of the table; the table's colour is a degree-4 surface per channel
// fitted on them (band at least 0.03). A pixel is a candidate if it stands more than min_height
// above the table or its colour is more than colour_distance from the table's, and it is neither
// more than `below` under the table nor max_height or more above it; where depth is missing,
// colour alone decides. Candidates are opened once and closed twice with a 3 x 3 cross; of the
// 4-connected components that do not touch the border and have min_area pixels, the one of
// largest area * exp(-(d / s)^2) is the object (ties: the first in row order). No component:
// an all-zero mask. Without depth (an empty `depth`), colour alone decides everywhere and the
// table's colour is fitted robustly to every pixel, starting from the lower half of the image,
// as the table's depth is: a photograph without depth still gets its object, less exactly (a
// white object on the white table is then lost). A depth image with too few pixels to fit the
// table is taken as none; too few table pixels to fit its colour give an all-zero mask.
// std::invalid_argument for images of other types or sizes, or bad options.
cv::Mat segment_object(const cv::Mat& bgr, const cv::Mat& depth,
                       const SegmentOptions& options = {});

// The centroid of a mask's nonzero pixels (x = column, y = row), or std::nullopt for a mask
// with none. std::invalid_argument unless the mask is single-channel CV_8U.
std::optional<cv::Point2d> mask_centroid(const cv::Mat& mask);

}  // namespace smoothbeta::vision
