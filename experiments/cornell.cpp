// The Cornell benchmark's batch protocol (cornell.hpp).
#include "cornell.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cornell_data.hpp"
#include "learners.hpp"
#include "smoothbeta/acquisition.hpp"
#include "smoothbeta/active.hpp"
#include "smoothbeta/beta.hpp"
#include "smoothbeta/control.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/model.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/seeds.hpp"
#include "smoothbeta/vision/depth.hpp"
#include "smoothbeta/vision/feature_scaler.hpp"
#include "smoothbeta/vision/filter_bank.hpp"
#include "smoothbeta/vision/image_pool.hpp"
#include "smoothbeta/vision/image_read.hpp"

namespace smoothbeta::experiments {
namespace {

namespace fs = std::filesystem;

// What one image gives every fold: its pictures, the object's pixels, the bank's responses
// at its trials (raw) and the statistics of its responses over all its pixels.
struct PreparedImage {
  cv::Mat colour, depth, mask;
  RowMatrix trial_features;   // raw responses at this image's trials, in trial order
  std::vector<Index> trials;  // their indices in the trial list
  vision::FeatureStatistics statistics;
  cv::Mat strided;  // raw responses at the candidates (every stride-th pixel), when needed
};

cv::Mat read_colour(const std::string& path) {
  cv::Mat image = vision::imread_within_limits(path, cv::IMREAD_COLOR);
  if (image.empty()) throw FileError(path, "cannot decode the image");
  return image;
}

cv::Point whole_pixel(const cv::Point2d& p, const cv::Mat& image) {
  return {std::clamp(static_cast<int>(std::lround(p.x)), 0, image.cols - 1),
          std::clamp(static_cast<int>(std::lround(p.y)), 0, image.rows - 1)};
}

std::vector<PreparedImage> prepare(const std::vector<CornellImage>& images,
                                   const std::vector<CornellTrial>& trials,
                                   const vision::FilterBank& bank, int stride,
                                   const ExperimentOptions& options) {
  std::vector<PreparedImage> out(images.size());
  for (std::size_t i = 0; i < images.size(); ++i) {
    PreparedImage& p = out[i];
    p.colour = read_colour(images[i].colour_path);
    p.depth = vision::read_depth(images[i].depth_path);
    if (p.depth.size() != p.colour.size())
      throw FileError(images[i].depth_path,
                      "the depth image's size differs from " + images[i].colour_path + "'s");
    p.mask = vision::segment_object(p.colour, p.depth);
    const cv::Mat responses = bank.compute_with_depth(p.colour, p.depth);
    p.statistics.add(responses);
    if (stride > 0) {  // the candidates' rows of the full responses: the bank at the stride
      cv::Mat sampled(static_cast<int>((responses.rows + stride - 1) / stride),
                      static_cast<int>((responses.cols + stride - 1) / stride), responses.type());
      for (int y = 0; y < sampled.rows; ++y)
        for (int x = 0; x < sampled.cols; ++x)
          std::copy_n(
              responses.ptr<float>(y * stride) + static_cast<std::size_t>(x * stride) * bank.size(),
              bank.size(), sampled.ptr<float>(y) + static_cast<std::size_t>(x) * bank.size());
      p.strided = sampled;
    }
    for (std::size_t t = 0; t < trials.size(); ++t)
      if (trials[t].image == static_cast<int>(i)) p.trials.push_back(static_cast<Index>(t));
    p.trial_features.resize(static_cast<Index>(p.trials.size()), bank.size());
    for (std::size_t k = 0; k < p.trials.size(); ++k) {
      const cv::Point px =
          whole_pixel(trials[static_cast<std::size_t>(p.trials[k])].pixel, p.colour);
      const float* f = responses.ptr<float>(px.y) + static_cast<std::size_t>(px.x) * bank.size();
      for (int c = 0; c < bank.size(); ++c) p.trial_features(static_cast<Index>(k), c) = f[c];
    }
    report(options, "cornell: filtered pcd" + std::to_string(images[i].id) + " (" +
                        std::to_string(i + 1) + " of " + std::to_string(images.size()) + ")");
  }
  return out;
}

// The candidate of largest score among those `allowed` (all when none is), the first on ties.
Index argmax(const VectorXd& score, const std::vector<char>* allowed) {
  Index best = -1;
  for (Index k = 0; k < score.size(); ++k) {
    if (allowed != nullptr && !(*allowed)[static_cast<std::size_t>(k)]) continue;
    if (best < 0 || score(k) > score(best)) best = k;
  }
  return best < 0 ? argmax(score, nullptr) : best;
}

struct Grid {
  int rows = 0, cols = 0, stride = 1;
  cv::Point2d pixel(Index k) const {
    return {static_cast<double>((k % cols) * stride), static_cast<double>((k / cols) * stride)};
  }
  Index nearest(const cv::Point2d& p) const {
    const int r = std::clamp(static_cast<int>(std::lround(p.y / stride)), 0, rows - 1);
    const int c = std::clamp(static_cast<int>(std::lround(p.x / stride)), 0, cols - 1);
    return static_cast<Index>(r) * cols + c;
  }
  Index size() const { return static_cast<Index>(rows) * cols; }
};

// Standardised rows as the float arithmetic of FeatureScaler::apply gives them (the pool's).
RowMatrix standardised(const RowMatrix& raw, const vision::FeatureScaler& scaler) {
  cv::Mat row(1, static_cast<int>(raw.rows()), CV_32FC(static_cast<int>(raw.cols())));
  float* p = row.ptr<float>();
  for (Index i = 0; i < raw.rows(); ++i)
    for (Index c = 0; c < raw.cols(); ++c) *p++ = static_cast<float>(raw(i, c));
  scaler.apply(row);
  RowMatrix out(raw.rows(), raw.cols());
  p = row.ptr<float>();
  for (Index i = 0; i < raw.rows(); ++i)
    for (Index c = 0; c < raw.cols(); ++c) out(i, c) = *p++;
  return out;
}

// The object's pixel farthest from its outline (the first in row order on ties): the middle of
// its widest part, where a parallel gripper straddles it most easily.
std::optional<cv::Point2d> medial(const cv::Mat& mask) {
  if (cv::countNonZero(mask) == 0) return std::nullopt;
  cv::Mat distance;
  cv::distanceTransform(mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  cv::Point at;
  cv::minMaxLoc(distance, nullptr, nullptr, nullptr, &at);
  return cv::Point2d(at.x, at.y);
}

// The object's pixels at least half as far from its outline as its farthest one: its middle,
// away from the ends and edges where the fingers would slip off.
cv::Mat interior_of(const cv::Mat& mask) {
  if (cv::countNonZero(mask) == 0) return mask.clone();
  cv::Mat distance;
  cv::distanceTransform(mask, distance, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  double most = 0.0;
  cv::minMaxLoc(distance, nullptr, &most);
  return distance >= 0.5 * most;
}

// The ceiling study's training set: the strict verdict at candidates of the fold's training
// images (all the ground truth there is, not only the rectangles' centres), standardised. Per
// image, up to kCeilingPerImage of its object's candidates and as many others, drawn from the
// seed, so that every image counts alike and the learners stay fast.
constexpr std::size_t kCeilingPerImage = 200;
cv::Mat dense_truth(const std::vector<CornellImage>& images,
                    const std::vector<PreparedImage>& prepared, const std::vector<int>& fold, int f,
                    const vision::FeatureScaler& scaler, int stride, std::uint64_t seed,
                    std::vector<int>& labels) {
  cv::Mat out;
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (fold[i] == f) continue;
    const PreparedImage& p = prepared[i];
    std::vector<Index> on, off;
    for (int y = 0; y < p.strided.rows; ++y)
      for (int x = 0; x < p.strided.cols; ++x)
        (p.mask.at<unsigned char>(y * stride, x * stride) ? on : off)
            .push_back(static_cast<Index>(y) * p.strided.cols + x);
    std::mt19937_64 draw(
        stream_seed(stream_seed(seed, 0xCE11), static_cast<std::uint64_t>(images[i].id)));
    std::vector<Index> chosen;
    for (std::vector<Index>* group : {&on, &off}) {
      std::shuffle(group->begin(), group->end(), draw);
      const std::size_t keep = std::min(group->size(), std::min(kCeilingPerImage, on.size()));
      chosen.insert(chosen.end(), group->begin(), group->begin() + static_cast<long>(keep));
    }
    cv::Mat scaled = p.strided.clone();
    scaler.apply(scaled);
    const cv::Mat rows = scaled.reshape(1, p.strided.rows * p.strided.cols);
    for (const Index k : chosen) {
      out.push_back(rows.row(static_cast<int>(k)));
      const cv::Point2d px(static_cast<double>((k % p.strided.cols) * stride),
                           static_cast<double>((k / p.strided.cols) * stride));
      labels.push_back(strict_hit(images[i], px) ? 1 : 0);
    }
  }
  return out;
}

double ranking_share(const CornellImage& image, const Grid& grid, const VectorXd& mean) {
  double right = 0.0, pairs = 0.0;
  for (const GraspRectangle& p : image.positive)
    for (const GraspRectangle& n : image.negative) {
      const double a = mean(grid.nearest(p.centre())), b = mean(grid.nearest(n.centre()));
      right += a > b ? 1.0 : (a == b ? 0.5 : 0.0);
      pairs += 1.0;
    }
  return pairs > 0.0 ? right / pairs : std::nan("");
}

// The candidates of an image as model rows: its strided responses, standardised.
RowMatrix candidate_rows(const PreparedImage& p, const vision::FeatureScaler& scaler) {
  cv::Mat scaled = p.strided.clone();
  scaler.apply(scaled);
  const int d = scaled.channels();
  RowMatrix out(static_cast<Index>(scaled.rows) * scaled.cols, d);
  for (int y = 0; y < scaled.rows; ++y) {
    const float* from = scaled.ptr<float>(y);
    for (int x = 0; x < scaled.cols; ++x)
      for (int c = 0; c < d; ++c)
        out(static_cast<Index>(y) * scaled.cols + x, c) = from[static_cast<std::size_t>(x) * d + c];
  }
  return out;
}

// The object flags of the candidates, for best_point.
std::vector<unsigned char> object_flags(const PreparedImage& p, int stride) {
  std::vector<unsigned char> flags;
  for (int y = 0; y < p.strided.rows; ++y)
    for (int x = 0; x < p.strided.cols; ++x)
      flags.push_back(p.mask.at<unsigned char>(y * stride, x * stride) != 0);
  return flags;
}

// Table 2 on real images, for each fold and criterion: a bootstrap on the fold's training
// images (their background failures and one uniformly drawn candidate each, told by the
// oracle), then `epochs` epochs of one grasp per training image at the candidate the criterion
// chooses, told by the oracle (the strict verdict), the precisions learned again every
// `relearn_every` epochs and after the last. Then the default best point on every training
// image (the paper's own score) and on the fold's test images (objects never seen).
void run_active(const ExperimentOptions& options, const CornellOptions& cornell,
                const std::vector<CornellImage>& images, const std::vector<PreparedImage>& prepared,
                const std::vector<CornellTrial>& trials, const std::vector<int>& fold,
                const std::vector<std::string>& names) {
  Table learning({"fold", "criterion", "epoch", "trials", "successes"});
  Table hits({"fold", "criterion", "set", "image", "row", "col", "hit"});
  std::map<std::string, std::vector<double>> rate;   // "criterion,set" -> hits
  std::map<std::string, std::vector<double>> found;  // criterion -> successes during learning
  std::vector<std::string> order;
  const Grid grid{prepared.front().strided.rows, prepared.front().strided.cols, cornell.stride};
  for (int f = 0; f < cornell.folds; ++f) {
    vision::FeatureStatistics statistics;
    std::vector<std::size_t> train, test;
    for (std::size_t i = 0; i < images.size(); ++i) {
      (fold[i] == f ? test : train).push_back(i);
      if (fold[i] != f) statistics.add(prepared[i].statistics);
    }
    const vision::FeatureScaler scaler = statistics.scaler(names);
    std::vector<RowMatrix> pools(images.size());
    for (std::size_t i = 0; i < images.size(); ++i) pools[i] = candidate_rows(prepared[i], scaler);
    for (const std::string& name : cornell.criteria) {
      const Criterion criterion = parse_criterion(name);
      if (std::find(order.begin(), order.end(), name) == order.end()) order.push_back(name);
      // The bootstrap.
      std::vector<Index> rows_of;  // per bootstrap trial: (image, candidate) as image * n + k
      RowMatrix x(0, static_cast<Index>(names.size()));
      std::vector<double> s, u;
      auto tell = [&](std::size_t i, Index k, bool success) {
        x.conservativeResize(x.rows() + 1, Eigen::NoChange);
        x.row(x.rows() - 1) = pools[i].row(k);
        s.push_back(success ? 1.0 : 0.0);
        u.push_back(success ? 0.0 : 1.0);
      };
      for (std::size_t i : train) {
        for (const Index t : prepared[i].trials)
          if (trials[static_cast<std::size_t>(t)].background)
            tell(i, grid.nearest(trials[static_cast<std::size_t>(t)].pixel), false);
        const Index k = static_cast<Index>(stream_seed(stream_seed(options.seed, 0xB007),
                                                       static_cast<std::uint64_t>(images[i].id)) %
                                           static_cast<std::uint64_t>(grid.size()));
        tell(i, k, strict_hit(images[i], grid.pixel(k)));
      }
      SmoothedBeta model(x, Eigen::Map<const VectorXd>(s.data(), static_cast<Index>(s.size())),
                         Eigen::Map<const VectorXd>(u.data(), static_cast<Index>(u.size())),
                         default_precision(static_cast<Index>(names.size())));
      BandwidthOptions search;
      search.prior = cornell.prior;
      search.seed = options.seed;
      learn_precision(model, search);
      for (int epoch = 1; epoch <= cornell.epochs; ++epoch) {
        int successes = 0;
        for (std::size_t i : train) {
          SelectOptions pick;
          pick.seed = stream_seed(stream_seed(options.seed, static_cast<std::uint64_t>(epoch)),
                                  static_cast<std::uint64_t>(images[i].id));
          const Index k = select(model, pools[i], criterion, pick).indices.front();
          const bool success = strict_hit(images[i], grid.pixel(k));
          model.add(pools[i].row(k).transpose(), success ? 1.0 : 0.0, success ? 0.0 : 1.0);
          successes += success;
        }
        if (epoch % cornell.relearn_every == 0 || epoch == cornell.epochs)
          learn_precision(model, search);
        learning.integer(f)
            .text(name)
            .integer(epoch)
            .integer(static_cast<long long>(train.size()))
            .integer(successes);
        learning.end_row();
        found[name].push_back(static_cast<double>(successes) / static_cast<double>(train.size()));
      }
      report(options, "cornell active: fold " + std::to_string(f + 1) + ", " + name + ": " +
                          std::to_string(model.size()) + " trials");
      for (const auto& [set, members] :
           {std::pair{std::string("train"), &train}, std::pair{std::string("test"), &test}})
        for (std::size_t i : *members) {
          BestPointOptions rule;
          const BetaPosterior posterior = model.posterior(pools[i]);
          const Index k = best_point(posterior, grid.rows, grid.cols,
                                     object_flags(prepared[i], cornell.stride), rule)
                              .candidate;
          const cv::Point2d p = grid.pixel(k);
          const double hit = strict_hit(images[i], p) ? 1.0 : 0.0;
          hits.integer(f)
              .text(name)
              .text(set)
              .integer(images[i].id)
              .integer(std::lround(p.y))
              .integer(std::lround(p.x))
              .number(hit);
          hits.end_row();
          rate[name + "," + set].push_back(hit);
        }
    }
  }
  Table summary({"criterion", "set", "hits", "images", "rate", "standard_error",
                 "successes_during_learning"});
  for (const std::string& name : order)
    for (const std::string set : {"train", "test"}) {
      const std::vector<double>& v = rate[name + "," + set];
      const double r = mean_of(v);
      summary.text(name)
          .text(set)
          .number(r * static_cast<double>(v.size()))
          .integer(static_cast<long long>(v.size()))
          .number(r)
          .number(std::sqrt(r * (1.0 - r) / static_cast<double>(v.size())))
          .number(mean_of(found[name]));
      summary.end_row();
    }
  const fs::path out(options.out_dir);
  learning.write((out / "active_learning.csv").string());
  hits.write((out / "active_hits.csv").string());
  summary.write((out / "active_summary.csv").string());
}

}  // namespace

void CornellOptions::validate() const {
  if (data.empty()) throw std::invalid_argument("cornell: --data names no folder");
  if (folds < 2)
    throw std::invalid_argument("cornell: folds must be >= 2, got " + std::to_string(folds));
  if (blocks != 0 && blocks < folds)
    throw std::invalid_argument("cornell: blocks (" + std::to_string(blocks) +
                                ") must be at least the folds (" + std::to_string(folds) + ")");
  if (background < 0) throw std::invalid_argument("cornell: background must be >= 0");
  if (!(min_distance >= 0.0)) throw std::invalid_argument("cornell: min_distance must be >= 0");
  if (stride < 1) throw std::invalid_argument("cornell: stride must be >= 1");
  if (!(control_sigma >= 0.0) || !std::isfinite(control_sigma))
    throw std::invalid_argument("cornell: control_sigma must be a finite number >= 0");
  if (!(level > 0.0 && level < 1.0))
    throw std::invalid_argument("cornell: level must be in (0, 1)");
  vision::feature_set_channels(feature_set);
  if (epochs < 0) throw std::invalid_argument("cornell: epochs must be >= 0");
  if (relearn_every < 1) throw std::invalid_argument("cornell: relearn_every must be >= 1");
  if (epochs > 0 && criteria.empty()) throw std::invalid_argument("cornell: no criteria");
  for (const std::string& c : criteria) parse_criterion(c);
}

void run_cornell(const ExperimentOptions& options, const CornellOptions& cornell) {
  options.validate();
  cornell.validate();
  const std::vector<CornellImage> images =
      read_cornell_folder(cornell.data, cornell.first, cornell.last);
  const int blocks = cornell.blocks > 0 ? cornell.blocks : 2 * cornell.folds;
  if (images.size() < static_cast<std::size_t>(blocks))
    throw std::invalid_argument("cornell: " + std::to_string(images.size()) + " images in " +
                                cornell.data + ", fewer than the " + std::to_string(blocks) +
                                " blocks of " + std::to_string(cornell.folds) + " folds");
  const std::vector<int> fold = block_folds(images.size(), cornell.folds, blocks);
  const cv::Mat first = read_colour(images.front().colour_path);
  const std::vector<CornellTrial> trials = cornell_trials(
      images, cornell.background, cornell.min_distance, options.seed, first.cols, first.rows);
  vision::FilterBankOptions bank_options;
  bank_options.feature_set = cornell.feature_set;
  const vision::FilterBank bank(bank_options);
  const std::vector<std::string>& names = bank.names();
  make_output_dir(options.out_dir);
  const bool strided = cornell.learners || cornell.epochs > 0;
  const std::vector<PreparedImage> prepared =
      prepare(images, trials, bank, strided ? cornell.stride : 0, options);

  Table hits({"fold", "image", "rule", "row", "col", "hit"});
  Table ranking({"fold", "image", "positive_over_negative"});
  Table precisions({"fold", "trials", "successes", "active", "loss", "features"});
  std::map<std::string, std::vector<double>> by_rule;
  std::vector<std::string> rule_order;
  auto record = [&](int f, const CornellImage& image, const std::string& rule, cv::Point2d p,
                    double hit) {
    hits.integer(f)
        .integer(image.id)
        .text(rule)
        .integer(std::lround(p.y))
        .integer(std::lround(p.x))
        .number(hit);
    hits.end_row();
    if (by_rule.find(rule) == by_rule.end()) rule_order.push_back(rule);
    by_rule[rule].push_back(hit);
  };
  const fs::path maps_dir = fs::path(options.out_dir) / "maps";
  fs::create_directories(maps_dir);

  for (int f = 0; f < cornell.folds; ++f) {
    // The fold's training trials and the standardisation of its images' pixels.
    vision::FeatureStatistics statistics;
    std::vector<const PreparedImage*> train;
    for (std::size_t i = 0; i < images.size(); ++i)
      if (fold[i] != f) {
        statistics.add(prepared[i].statistics);
        train.push_back(&prepared[i]);
      }
    Index n = 0;
    for (const PreparedImage* p : train) n += p->trial_features.rows();
    RowMatrix raw(n, bank.size());
    VectorXd successes(n), failures(n);
    std::vector<int> labels;
    cv::Point2d grasp_mean(0.0, 0.0);
    double grasp_count = 0.0;
    Index row = 0;
    for (const PreparedImage* p : train)
      for (std::size_t k = 0; k < p->trials.size(); ++k, ++row) {
        const CornellTrial& t = trials[static_cast<std::size_t>(p->trials[k])];
        raw.row(row) = p->trial_features.row(static_cast<Index>(k));
        successes(row) = t.success ? 1.0 : 0.0;
        failures(row) = t.success ? 0.0 : 1.0;
        labels.push_back(t.success ? 1 : 0);
        if (t.success) {
          grasp_mean += t.pixel;
          grasp_count += 1.0;
        }
      }
    if (grasp_count > 0.0) grasp_mean /= grasp_count;
    const vision::FeatureScaler scaler = statistics.scaler(names);
    const Standardization standardization = scaler.standardization(names);
    const RowMatrix x = standardised(raw, scaler);
    SmoothedBeta model(x, successes, failures, default_precision(bank.size()));
    model.set_feature_names(names);
    BandwidthOptions search;
    search.prior = cornell.prior;
    search.seed = options.seed;
    const BandwidthSummary summary = learn_precision(model, search);
    std::string active;
    for (Index k : summary.active)
      active += (active.empty() ? "" : ";") + names[static_cast<std::size_t>(k)];
    precisions.integer(f)
        .integer(n)
        .number(successes.sum())
        .integer(static_cast<long long>(summary.active.size()))
        .number(summary.loss)
        .text(active);
    precisions.end_row();
    report(options, "cornell: fold " + std::to_string(f + 1) + " of " +
                        std::to_string(cornell.folds) + ": " + std::to_string(n) + " trials, " +
                        std::to_string(summary.active.size()) + " active features");
    std::unique_ptr<ReferenceLearners> learners, ceiling;
    if (cornell.learners) {
      learners = std::make_unique<ReferenceLearners>(as_float(x), labels);
      std::vector<int> dense_labels;
      const cv::Mat dense = dense_truth(images, prepared, fold, f, scaler, cornell.stride,
                                        options.seed, dense_labels);
      ceiling = std::make_unique<ReferenceLearners>(dense, dense_labels);
    }

    vision::ImagePoolOptions pool_options;
    pool_options.bank.stride = cornell.stride;
    const vision::ImagePool pool(model, standardization, pool_options);
    for (std::size_t i = 0; i < images.size(); ++i) {
      if (fold[i] != f) continue;
      const CornellImage& image = images[i];
      const PreparedImage& p = prepared[i];
      const vision::PixelPool candidates = pool.compute_with_depth(p.colour, p.depth);
      const Grid grid{candidates.grid_rows, candidates.grid_cols, cornell.stride};
      const BetaPosterior posterior = model.posterior(candidates.features);
      const VectorXd mean = posterior.mean();
      std::vector<char> on_object(static_cast<std::size_t>(grid.size()), 0);
      std::vector<char> inside(static_cast<std::size_t>(grid.size()), 0);
      const cv::Mat interior = interior_of(p.mask);
      std::vector<double> hit_at(static_cast<std::size_t>(grid.size()));
      double object_hits = 0.0, object_candidates = 0.0;
      bool any_hit = false;
      for (Index k = 0; k < grid.size(); ++k) {
        const cv::Point px = whole_pixel(grid.pixel(k), p.mask);
        on_object[static_cast<std::size_t>(k)] = p.mask.at<unsigned char>(px) != 0;
        inside[static_cast<std::size_t>(k)] = interior.at<unsigned char>(px) != 0;
        hit_at[static_cast<std::size_t>(k)] = strict_hit(image, grid.pixel(k)) ? 1.0 : 0.0;
        any_hit = any_hit || hit_at[static_cast<std::size_t>(k)] > 0.0;
        if (on_object[static_cast<std::size_t>(k)]) {
          object_candidates += 1.0;
          object_hits += hit_at[static_cast<std::size_t>(k)];
        }
      }
      auto choose = [&](const std::string& rule, const VectorXd& score, bool object) {
        const Index k = argmax(score, object ? &on_object : nullptr);
        record(f, image, rule, grid.pixel(k), hit_at[static_cast<std::size_t>(k)]);
      };
      // The model's rules are the library's (control.hpp: best_point), as predict --image
      // applies them; "+interior" restricts to the middle of the object instead.
      const std::vector<unsigned char> object_flags(on_object.begin(), on_object.end());
      const std::vector<unsigned char> interior_flags(inside.begin(), inside.end());
      for (const char* text :
           {"mean", "lower", "robust", "robust-lower", "mean+object", "lower+object",
            "robust+object", "robust-lower+object", "mean+interior", "lower+interior"}) {
        const std::string name = text;
        const bool interior_rule =
            name.size() > 9 && name.compare(name.size() - 9, 9, "+interior") == 0;
        BestPointOptions rule =
            parse_best_rule(interior_rule ? name.substr(0, name.size() - 9) + "+object" : name);
        rule.level = cornell.level;
        rule.control.sigma = cornell.control_sigma / cornell.stride;
        const Index k = best_point(posterior, grid.rows, grid.cols,
                                   interior_rule ? interior_flags : object_flags, rule)
                            .candidate;
        record(f, image, name, grid.pixel(k), hit_at[static_cast<std::size_t>(k)]);
      }
      if (learners) {
        cv::Mat all = p.strided.clone();
        scaler.apply(all);
        const cv::Mat rows = all.reshape(1, static_cast<int>(grid.size()));
        for (const auto& [name, score] : learners->scores(rows)) {
          choose(name, score, false);
          choose(name + "+object", score, true);
        }
        // The ceiling's rules keep to the object, so only its candidates are scored (its k-NN
        // searches thousands of examples per candidate); the rest stay at -inf.
        std::vector<int> object_rows;
        for (Index k = 0; k < grid.size(); ++k)
          if (on_object[static_cast<std::size_t>(k)]) object_rows.push_back(static_cast<int>(k));
        cv::Mat subset;
        for (const int k : object_rows) subset.push_back(rows.row(k));
        const auto dense_scores = ceiling->scores(object_rows.empty() ? rows : subset);
        for (const auto& [name, score] : dense_scores) {
          VectorXd full = score;
          if (!object_rows.empty()) {
            full = VectorXd::Constant(grid.size(), -std::numeric_limits<double>::infinity());
            for (std::size_t j = 0; j < object_rows.size(); ++j)
              full(object_rows[j]) = score(static_cast<Index>(j));
          }
          choose("ceiling:" + name + "+object", full, true);
        }
      }
      const cv::Point2d centre(p.colour.cols / 2.0, p.colour.rows / 2.0);
      record(f, image, "baseline:image_centre", centre, strict_hit(image, centre) ? 1.0 : 0.0);
      record(f, image, "baseline:mean_grasp", grasp_mean,
             strict_hit(image, grasp_mean) ? 1.0 : 0.0);
      const cv::Point2d centroid = vision::mask_centroid(p.mask).value_or(centre);
      record(f, image, "baseline:centroid", centroid, strict_hit(image, centroid) ? 1.0 : 0.0);
      const cv::Point2d middle = medial(p.mask).value_or(centre);
      record(f, image, "baseline:medial", middle, strict_hit(image, middle) ? 1.0 : 0.0);
      record(f, image, "baseline:uniform_object", centroid,
             object_candidates > 0.0 ? object_hits / object_candidates : 0.0);
      record(f, image, "upper_bound", centre, any_hit ? 1.0 : 0.0);
      ranking.integer(f).integer(image.id).number(ranking_share(image, grid, mean));
      ranking.end_row();
      write_npy((maps_dir / ("pcd" + std::to_string(image.id) + "_mean.npy")).string(), mean.data(),
                {static_cast<std::size_t>(grid.rows), static_cast<std::size_t>(grid.cols)});
    }
  }
  Table summary({"rule", "hits", "images", "rate", "standard_error"});
  for (const std::string& rule : rule_order) {
    const std::vector<double>& v = by_rule[rule];
    double sum = 0.0;
    for (double h : v) sum += h;
    const double rate = sum / static_cast<double>(v.size());
    summary.text(rule)
        .number(sum)
        .integer(static_cast<long long>(v.size()))
        .number(rate)
        .number(std::sqrt(rate * (1.0 - rate) / static_cast<double>(v.size())));
    summary.end_row();
  }
  Table settings({"data", "images", "folds", "blocks", "background", "min_distance", "stride",
                  "control_sigma", "level", "feature_set", "prior", "seed"});
  settings.text(fs::absolute(cornell.data).string())
      .integer(static_cast<long long>(images.size()))
      .integer(cornell.folds)
      .integer(blocks)
      .integer(cornell.background)
      .number(cornell.min_distance)
      .integer(cornell.stride)
      .number(cornell.control_sigma)
      .number(cornell.level)
      .text(cornell.feature_set)
      .text(to_string(cornell.prior))
      .integer(static_cast<long long>(options.seed));
  settings.end_row();
  const fs::path out(options.out_dir);
  hits.write((out / "hits.csv").string());
  ranking.write((out / "ranking.csv").string());
  precisions.write((out / "precisions.csv").string());
  summary.write((out / "summary.csv").string());
  settings.write((out / "settings.csv").string());
  if (cornell.epochs > 0) run_active(options, cornell, images, prepared, trials, fold, names);
  if (options.plots) draw_figures("cornell.py", options.out_dir);
}

}  // namespace smoothbeta::experiments
