// What the grasping experiments (grasp_active, grasp_single, grasp_transfer) share: views turned
// into pools of candidate pixels, candidate <-> pixel coordinates, the paper's random baseline,
// and the seeded uniform streams every random choice comes from.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "experiment.hpp"
#include "smoothbeta/bandwidth.hpp"
#include "smoothbeta/kernel.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/vision/dataset.hpp"
#include "smoothbeta/vision/feature_scaler.hpp"

namespace smoothbeta::experiments {

// The view folders the protocols read (docs/DATASET.md).
using vision::LoadedView;
using vision::load_view;
using vision::read_view_set;
using vision::ViewRecord;
using vision::ViewSet;

// Decides the outcome of trying to grasp at a pixel: the simulated hand, or labels.
class GraspOracle {
 public:
  virtual ~GraspOracle() = default;
  // Success (true) or failure of one grasp at pixel (row, col) of the view (full-resolution
  // image coordinates). The same seed gives the same outcome.
  virtual bool try_grasp(const ViewRecord& view, const LoadedView& data, int row, int col,
                         std::uint64_t seed) = 0;
  virtual std::string name() const = 0;
};

// Outcomes drawn from the labels of the view: a Bernoulli draw with the view's true probability
// at the pixel where the folder has a probability map, else inside (p = inside) or outside
// (p = outside) the grasp mask. For datasets without a simulator, e.g. real images with masks.
class LabelOracle : public GraspOracle {
 public:
  explicit LabelOracle(double inside = 0.9, double outside = 0.0);
  bool try_grasp(const ViewRecord& view, const LoadedView& data, int row, int col,
                 std::uint64_t seed) override;
  std::string name() const override { return "labels"; }

 private:
  double inside_, outside_;
};

// The settings table (name,value) of a grasping experiment, holding the rows they all start
// with: the view folder (absolute), the object, what decided the trials, the seed.
Table view_settings(const ViewSet& views, const GraspOracle& oracle, std::uint64_t seed);

// A uniform draw in [0, 1): draw i of stream `stream` under `seed`, independent of every other
// (seed, stream, i).
double uniform01(std::uint64_t seed, std::uint64_t stream, std::uint64_t i);

// A view ready for an experiment: its labels and the descriptor-bank responses of every
// candidate pixel (standardised), one row per candidate in row-major grid order.
struct PreparedView {
  const ViewRecord* record = nullptr;
  LoadedView data;
  int stride = 1;
  int rows = 0, cols = 0;  // the candidate grid: pixel (r stride, c stride) is candidate r cols + c
  RowMatrix pool;
};

struct Pixel {
  int row, col;  // full-resolution image coordinates
};

Pixel pixel_of(const PreparedView& v, Index candidate);
// The candidate nearest the full-resolution point (row, col), clamped to the image.
Index candidate_at(const PreparedView& v, double row, double col);

// The views of `set` as pools of every stride-th pixel. `scaler` standardises the features; if
// it is empty (no names), it is first fitted on the first view (a robot has those statistics
// from its first image) and returned, so that other view sets can be scaled the same way.
std::vector<PreparedView> prepare_views(const ViewSet& set, int stride,
                                        vision::FeatureScaler& scaler);
// One view of `set` (set.views[index]), the same way: for experiments that visit many views
// but need few candidates of each, so that only one pool is in memory at a time.
PreparedView prepare_view(const ViewSet& set, std::size_t index, int stride,
                          vision::FeatureScaler& scaler);
std::vector<std::string> bank_feature_names();
// Per candidate, 1 where the view's own segmentation (vision::segment_object on its colour
// image and depth, as a robot has them, not the renderer's body ids) finds the object: the
// flags of the best-point rules that keep to the object (control.hpp, best_point).
std::vector<unsigned char> segmented_object(const PreparedView& view);

// Writes `model` to `path` (model_file.hpp) with the standardisation of `scaler`, so that
// `smoothbeta predict --image` and sessions apply it to any image the way the experiment
// scaled its views; `search`, if given, is the search that chose the precisions.
void save_grasp_model(const std::string& path, const SmoothedBeta& model,
                      const vision::FeatureScaler& scaler,
                      const std::optional<BandwidthSummary>& search);

// What a learned or adaptive prior (issue 15) came out as, one row per search: a table whose
// first column is `key` (the caller writes it and any others before add_prior_row), then
// alpha0,beta0,count_weight,strength,regression_features,penalty. A learned prior has its
// alpha0 and beta0 (strength: their sum); an adaptive one its strength r, the features its
// logistic regression uses and its L2 penalty; the columns a mode does not have are nan.
Table prior_rows_table(const std::string& key, const std::vector<std::string>& more = {});
void add_prior_row(Table& table, const BandwidthSummary& search);
// std::invalid_argument, naming the experiment, for a prior to learn in a run that never learns
// (relearn_every 0).
void check_prior_is_learned(const std::string& experiment, PriorMode prior, int relearn_every);

// The paper's bootstrap (Sec. 6.3): four failures on the background and one success, the same
// for every criterion. From the first view with a grasp point: the success at its most likely
// grasp point (the probability map's largest value inside the mask, else the mask point nearest
// the mask's centroid), the failures at the candidates nearest the four corners, inset by a
// tenth of the image, which must be outside the mask (std::invalid_argument otherwise, or if no
// view has a grasp point on the candidate grid).
struct BootstrapTrial {
  std::size_t view;
  Index candidate;
  double outcome;  // 1 success, 0 failure
};
std::vector<BootstrapTrial> bootstrap_trials(const std::vector<PreparedView>& views);

// The paper's random baseline (Sec. 6.3.1): a pixel drawn from a Gaussian around the image
// centre, of standard deviation `sigma` times the image's height (rows) and width (columns),
// because the object is always presented there. Draws 2 i and 2 i + 1 of `stream`.
Index random_candidate(const PreparedView& v, double sigma, std::uint64_t seed,
                       std::uint64_t stream, std::uint64_t i);

}  // namespace smoothbeta::experiments
