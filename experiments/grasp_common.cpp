#include "grasp_common.hpp"

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "smoothbeta/model_file.hpp"
#include "smoothbeta/seeds.hpp"
#include "smoothbeta/vision/depth.hpp"
#include "smoothbeta/vision/filter_bank.hpp"

namespace smoothbeta::experiments {

double uniform01(std::uint64_t seed, std::uint64_t stream, std::uint64_t i) {
  return static_cast<double>(stream_seed(stream_seed(seed, stream), i) >>
                             11) *
         0x1.0p-53;
}

LabelOracle::LabelOracle(double inside, double outside) : inside_(inside), outside_(outside) {
  if (!(inside >= 0.0 && inside <= 1.0 && outside >= 0.0 && outside <= 1.0))
    throw std::invalid_argument("LabelOracle: probabilities must be in [0, 1]");
}

bool LabelOracle::try_grasp(const ViewRecord&, const LoadedView& data, int row, int col,
                            std::uint64_t seed) {
  const double p = !data.probability.empty() ? data.probability.at<float>(row, col)
                   : data.mask.at<unsigned char>(row, col) ? inside_
                                                           : outside_;
  return uniform01(seed, 0, 0) < p;
}

Table view_settings(const ViewSet& views, const GraspOracle& oracle, std::uint64_t seed) {
  Table settings({"name", "value"});
  settings.text("views").text(std::filesystem::absolute(views.dir).string()).end_row();
  settings.text("object").text(views.object.empty() ? "unnamed" : views.object).end_row();
  settings.text("oracle").text(oracle.name()).end_row();
  settings.text("seed").text(std::to_string(seed)).end_row();
  return settings;
}

Table prior_rows_table(const std::string& key, const std::vector<std::string>& more) {
  std::vector<std::string> header{key};
  header.insert(header.end(), more.begin(), more.end());
  for (const char* c :
       {"alpha0", "beta0", "count_weight", "strength", "regression_features", "penalty"})
    header.emplace_back(c);
  return Table(std::move(header));
}

void add_prior_row(Table& table, const BandwidthSummary& search) {
  const bool learned = search.prior_mode == PriorMode::kLearned && search.prior.size() == 2;
  const AdaptivePrior* adaptive =
      search.prior_mode == PriorMode::kAdaptive && search.adaptive ? &*search.adaptive : nullptr;
  table.number(learned ? search.prior(0) : NAN).number(learned ? search.prior(1) : NAN);
  table.number(search.count_weight);
  table.number(learned ? search.prior.sum() : adaptive ? adaptive->strength : NAN);
  if (adaptive)
    table.integer(static_cast<long long>(adaptive->mean.features.size()))
        .number(adaptive->mean.lambda);
  else
    table.number(NAN).number(NAN);
  table.end_row();
}

void check_prior_is_learned(const std::string& experiment, PriorMode prior, int relearn_every) {
  if (prior != PriorMode::kFixed && relearn_every == 0)
    throw std::invalid_argument(experiment + ": --prior " + to_string(prior) +
                                " is learned with the precisions: --relearn 0 never learns");
}

Pixel pixel_of(const PreparedView& v, Index k) {
  return {static_cast<int>(k / v.cols) * v.stride, static_cast<int>(k % v.cols) * v.stride};
}

Index candidate_at(const PreparedView& v, double row, double col) {
  const int r = std::clamp(static_cast<int>(std::lround(row / v.stride)), 0, v.rows - 1);
  const int c = std::clamp(static_cast<int>(std::lround(col / v.stride)), 0, v.cols - 1);
  return static_cast<Index>(r) * v.cols + c;
}

std::vector<std::string> bank_feature_names() { return vision::FilterBank().names(); }

void save_grasp_model(const std::string& path, const SmoothedBeta& model,
                      const vision::FeatureScaler& scaler,
                      const std::optional<BandwidthSummary>& search) {
  ModelMetadata metadata;
  metadata.standardization = scaler.standardization(model.feature_names());
  if (search) {
    metadata.loss = search->loss;
    metadata.loss_name = to_string(search->loss_kind);
    metadata.learned = true;
    metadata.prior = to_string(search->prior_mode);
  }
  save_model(path, model, metadata);
}

namespace {

vision::FilterBank bank_at(int stride) {
  vision::FilterBankOptions bank_options;
  bank_options.stride = stride;
  return vision::FilterBank(bank_options);
}

PreparedView prepare_with(const vision::FilterBank& bank, const ViewSet& set, std::size_t i,
                          int stride, vision::FeatureScaler& scaler) {
  const int d = bank.size();
  PreparedView v;
  v.record = &set.views.at(i);
  v.data = load_view(set, set.views[i]);
  v.stride = stride;
  cv::Mat features = bank.compute(v.data.image);
  if (scaler.names().empty()) scaler = vision::FeatureScaler::fit(features, bank.names());
  scaler.apply(features);
  v.rows = features.rows;
  v.cols = features.cols;
  v.pool.resize(static_cast<Index>(v.rows) * v.cols, d);
  for (int r = 0; r < v.rows; ++r) {
    const float* p = features.ptr<float>(r);
    for (int c = 0; c < v.cols; ++c)
      for (int k = 0; k < d; ++k) v.pool(static_cast<Index>(r) * v.cols + c, k) = p[c * d + k];
  }
  return v;
}

}  // namespace

PreparedView prepare_view(const ViewSet& set, std::size_t index, int stride,
                          vision::FeatureScaler& scaler) {
  return prepare_with(bank_at(stride), set, index, stride, scaler);
}

std::vector<PreparedView> prepare_views(const ViewSet& set, int stride,
                                        vision::FeatureScaler& scaler) {
  const vision::FilterBank bank = bank_at(stride);
  std::vector<PreparedView> out;
  out.reserve(set.views.size());
  for (std::size_t i = 0; i < set.views.size(); ++i)
    out.push_back(prepare_with(bank, set, i, stride, scaler));
  return out;
}

std::vector<BootstrapTrial> bootstrap_trials(const std::vector<PreparedView>& views) {
  const auto first = std::find_if(views.begin(), views.end(),
                                  [](const PreparedView& v) { return v.record->graspable; });
  if (first == views.end())
    throw std::invalid_argument(
        "no view has a grasp point (mask pixel) to start from: the bootstrap needs one success");
  const PreparedView& v = *first;
  const std::size_t index = static_cast<std::size_t>(first - views.begin());
  const cv::Mat& mask = v.data.mask;
  Index positive = -1;
  double best = -1.0;
  const cv::Moments mo = cv::moments(mask, true);
  const double cy = mo.m01 / mo.m00, cx = mo.m10 / mo.m00;
  for (Index k = 0; k < v.pool.rows(); ++k) {
    const Pixel p = pixel_of(v, k);
    if (!mask.at<unsigned char>(p.row, p.col)) continue;
    const double value = !v.data.probability.empty()
                             ? v.data.probability.at<float>(p.row, p.col)
                             : -std::hypot(p.row - cy, p.col - cx);
    if (positive < 0 || value > best) positive = k, best = value;
  }
  if (positive < 0)
    throw std::invalid_argument("the grasp points of view " + std::to_string(v.record->index) +
                                " fall between the candidates; use a smaller stride");
  std::vector<BootstrapTrial> trials{{index, positive, 1.0}};
  const double h = mask.rows - 1, w = mask.cols - 1;
  for (const auto& [fy, fx] : {std::pair{0.1, 0.1}, {0.1, 0.9}, {0.9, 0.1}, {0.9, 0.9}}) {
    const Index k = candidate_at(v, fy * h, fx * w);
    const Pixel p = pixel_of(v, k);
    if (mask.at<unsigned char>(p.row, p.col))
      throw std::invalid_argument("the corners of view " + std::to_string(v.record->index) +
                                  " are grasp points; the bootstrap needs background there");
    trials.push_back({index, k, 0.0});
  }
  return trials;
}

Index random_candidate(const PreparedView& v, double sigma, std::uint64_t seed,
                       std::uint64_t stream, std::uint64_t i) {
  // Box-Muller from two uniform draws; 1 - u lies in (0, 1], so its log is finite.
  const double u1 = 1.0 - uniform01(seed, stream, 2 * i);
  const double u2 = uniform01(seed, stream, 2 * i + 1);
  const double radius = std::sqrt(-2.0 * std::log(u1));
  const double angle = 2 * boost::math::double_constants::pi * u2;
  const double dy = radius * std::cos(angle), dx = radius * std::sin(angle);
  const int h = v.data.image.rows, w = v.data.image.cols;
  return candidate_at(v, (h - 1) / 2.0 + dy * sigma * h, (w - 1) / 2.0 + dx * sigma * w);
}

// Per candidate, whether the view's own segmentation (vision::segment_object on its colour
// image and depth, as a robot would have them, not the renderer's body ids) calls it the
// object.
std::vector<unsigned char> segmented_object(const PreparedView& view) {
  const cv::Mat mask = vision::segment_object(view.data.image, view.data.depth);
  std::vector<unsigned char> flags(static_cast<std::size_t>(view.pool.rows()));
  for (Index k = 0; k < view.pool.rows(); ++k) {
    const Pixel p = pixel_of(view, k);
    flags[static_cast<std::size_t>(k)] = mask.at<unsigned char>(p.row, p.col);
  }
  return flags;
}

}  // namespace smoothbeta::experiments
