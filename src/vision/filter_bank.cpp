// The descriptor bank of Sec. 5.2 / Fig. 4: its kernels, its features and their names, the
// saturation channel, the explicit 2-D kernels and the contact sheet. Every filter is a sum of
// separable terms, kernel(v, u) = sum_t weight_t * vertical_t(v) * horizontal_t(u); the passes
// that apply them are in filter_bank_compute.cpp. docs/FEATURES.md writes every kernel out.
#include "smoothbeta/vision/filter_bank.hpp"

#include <algorithm>
#include <boost/math/constants/constants.hpp>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "filter_bank_plan.hpp"

namespace smoothbeta::vision {
namespace {

using detail::Feature;
using detail::Kernel1D;
using detail::Term;

constexpr double kPi = boost::math::double_constants::pi;

int radius_for(double sigma, double truncation) {
  return std::max(1, static_cast<int>(std::ceil(truncation * sigma)));
}

// Sampled Gaussian normalised to sum 1.
Kernel1D gaussian(double sigma, double truncation) {
  Kernel1D k;
  k.radius = radius_for(sigma, truncation);
  double sum = 0.0;
  for (int i = -k.radius; i <= k.radius; ++i) {
    k.taps.push_back(std::exp(-0.5 * i * i / (sigma * sigma)));
    sum += k.taps.back();
  }
  for (double& t : k.taps) t /= sum;
  k.gaussian = true;
  k.shape = detail::GaussianShape::kGaussian;
  k.sigma = sigma;
  return k;
}

// Second derivative of the sampled Gaussian, (u^2/sigma^4 - 1/sigma^2) g(u) with g as above,
// made to sum to exactly 0 by subtracting its sum times g (so a flat image gives 0).
Kernel1D gaussian_second(double sigma, double truncation) {
  const Kernel1D g = gaussian(sigma, truncation);
  Kernel1D k = g;
  double sum = 0.0;
  for (int i = -k.radius; i <= k.radius; ++i) {
    double& t = k.taps[static_cast<std::size_t>(i + k.radius)];
    t *= (i * i / (sigma * sigma) - 1.0) / (sigma * sigma);
    sum += t;
  }
  for (std::size_t i = 0; i < k.taps.size(); ++i) k.taps[i] -= sum * g.taps[i];
  k.shape = detail::GaussianShape::kSecond;
  return k;
}

// The Gaussian on offsets <= 0 (first = true) or >= 0, the centre included, renormalised.
Kernel1D half_gaussian(double sigma, double truncation, bool first) {
  Kernel1D k = gaussian(sigma, truncation);
  double sum = 0.0;
  for (int i = -k.radius; i <= k.radius; ++i) {
    double& t = k.taps[static_cast<std::size_t>(i + k.radius)];
    if ((first && i > 0) || (!first && i < 0)) t = 0.0;
    sum += t;
  }
  for (double& t : k.taps) t /= sum;
  k.shape = first ? detail::GaussianShape::kHalfBefore : detail::GaussianShape::kHalfAfter;
  return k;
}

Kernel1D fixed(std::vector<double> taps) {
  Kernel1D k;
  k.radius = static_cast<int>(taps.size() / 2);
  k.taps = std::move(taps);
  return k;
}

// (f(-h) - 2 f(0) + f(h)) / h^2.
Kernel1D second_difference(int h) {
  std::vector<double> taps(static_cast<std::size_t>(2 * h + 1), 0.0);
  taps.front() = taps.back() = 1.0 / (h * h);
  taps[static_cast<std::size_t>(h)] = -2.0 / (h * h);
  return fixed(std::move(taps));
}

std::string number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

}  // namespace

void FilterBankOptions::validate() const {
  auto positive = [](const std::vector<double>& values, const char* name) {
    if (values.empty())
      throw std::invalid_argument(std::string("FilterBankOptions::") + name + " is empty");
    for (double v : values)
      if (!(v > 0.0) || !std::isfinite(v))
        throw std::invalid_argument(std::string("FilterBankOptions::") + name + ": " + number(v) +
                                    " is not a positive number");
  };
  positive(scales, "scales");
  positive(skews, "skews");
  for (double a : sobel_angles_deg)
    if (!std::isfinite(a))
      throw std::invalid_argument("FilterBankOptions::sobel_angles_deg must be finite");
  for (int h : laplacian_spacings)
    if (h < 1) throw std::invalid_argument("FilterBankOptions::laplacian_spacings must be >= 1");
  if (!(truncation >= 1.0) || !std::isfinite(truncation))
    throw std::invalid_argument("FilterBankOptions::truncation must be >= 1");
  if (large_scale != LargeScaleMethod::kExact && large_scale != LargeScaleMethod::kRecursive)
    throw std::invalid_argument("FilterBankOptions::large_scale is not a LargeScaleMethod");
  // The recursive design is fitted and tested from sigma = 1 (src/vision/recursive_gaussian.hpp).
  if (!(recursive_min_sigma >= 1.0))
    throw std::invalid_argument("FilterBankOptions::recursive_min_sigma must be >= 1");
  if (stride < 1)
    throw std::invalid_argument("FilterBankOptions::stride must be >= 1, got " +
                                std::to_string(stride));
  if (roi.width < 0 || roi.height < 0)
    throw std::invalid_argument("FilterBankOptions::roi has a negative size");
  feature_set_channels(feature_set);  // throws for an unknown set
}

// The bank's definition: its 1-D kernels and features. Kept out of the header so that the
// layout can change without touching users.

namespace detail {

namespace {

bool symmetric(const Kernel1D& k) {
  for (std::size_t i = 0; i < k.taps.size(); ++i)
    if (k.taps[i] != k.taps[k.taps.size() - 1 - i]) return false;
  return true;
}

// Items of one symmetry, longest first.
void add_batches(std::vector<BatchItem> items, const std::vector<Kernel1D>& kernels, bool pairs,
                 std::vector<Batch>& batches) {
  auto radius_of = [&](const BatchItem& item) {
    return kernels[static_cast<std::size_t>(item.kernel)].radius;
  };
  // Longest first, so that a batch's kernels have similar lengths.
  std::stable_sort(items.begin(), items.end(), [&](const BatchItem& a, const BatchItem& b) {
    return radius_of(a) > radius_of(b);
  });
  for (std::size_t b0 = 0; b0 < items.size(); b0 += kBatch) {
    Batch batch;
    batch.radius = radius_of(items[b0]);
    batch.symmetric = pairs;
    batch.c.assign(static_cast<std::size_t>((2 * batch.radius + 1) * kBatch), 0.0f);
    int radius[kBatch];
    for (int i = 0; i < kBatch; ++i) {
      batch.slot[i] = -1;
      radius[i] = -1;
      if (b0 + static_cast<std::size_t>(i) >= items.size()) continue;
      const BatchItem& item = items[b0 + static_cast<std::size_t>(i)];
      const Kernel1D& k = kernels[static_cast<std::size_t>(item.kernel)];
      batch.slot[i] = item.slot;
      radius[i] = k.radius;
      for (int o = -k.radius; o <= k.radius; ++o)
        batch.c[static_cast<std::size_t>((o + batch.radius) * kBatch + i)] =
            static_cast<float>(item.weight * k.taps[static_cast<std::size_t>(o + k.radius)]);
    }
    auto active_at = [&](int o) {
      int a = 0;
      while (a < kBatch && radius[a] >= std::abs(o)) ++a;
      return a;
    };
    // A symmetric batch covers offsets 1..radius (each with its mirror) after the centre.
    for (int o = pairs ? 1 : -batch.radius; o <= batch.radius;) {
      const int active = active_at(o);
      int last = o;
      while (last + 1 <= batch.radius && active_at(last + 1) == active) ++last;
      batch.segments.push_back({o, last, active});
      o = last + 1;
    }
    batches.push_back(std::move(batch));
  }
}

}  // namespace

std::vector<Batch> make_batches(std::vector<BatchItem> items,
                                const std::vector<Kernel1D>& kernels) {
  // Symmetric kernels (all but the half-Gaussians and the Sobel derivative) go into batches of
  // their own, which add each row to its mirror before multiplying: half the multiplications.
  std::vector<BatchItem> even, other;
  for (const BatchItem& item : items)
    (symmetric(kernels[static_cast<std::size_t>(item.kernel)]) ? even : other).push_back(item);
  std::vector<Batch> batches;
  add_batches(std::move(even), kernels, true, batches);
  add_batches(std::move(other), kernels, false, batches);
  return batches;
}

}  // namespace detail

int FilterBank::Plan::add(const std::string& key, const std::function<Kernel1D()>& make) {
  const auto found = index.find(key);
  if (found != index.end()) return found->second;
  kernels.push_back(make());
  max_radius = std::max(max_radius, kernels.back().radius);
  return index[key] = static_cast<int>(kernels.size()) - 1;
}

void FilterBank::Plan::select(const std::vector<std::string>& names) {
  std::map<std::string, std::size_t> position;
  for (std::size_t f = 0; f < features.size(); ++f) position[features[f].name] = f;
  std::vector<std::string> unknown, repeated;
  std::map<std::string, int> seen;
  std::vector<Feature> chosen;
  for (const std::string& name : names) {
    if (seen[name]++ == 1) repeated.push_back(name);
    const auto found = position.find(name);
    if (found == position.end())
      unknown.push_back(name);
    else
      chosen.push_back(features[found->second]);
  }
  auto quoted = [](const std::vector<std::string>& items) {
    std::string out;
    for (const std::string& item : items) out += (out.empty() ? "'" : ", '") + item + "'";
    return out;
  };
  if (!unknown.empty())
    throw std::invalid_argument(
        "FilterBankOptions::features: not features of the bank: " + quoted(unknown) +
        " (`smoothbeta features --names` lists them)");
  if (!repeated.empty())
    throw std::invalid_argument("FilterBankOptions::features: named more than once: " +
                                quoted(repeated));
  features = std::move(chosen);
  // The kernels of unused features stay in `kernels` (their indices fix the order in which a
  // feature's terms are summed, so a subset sums exactly as the full bank does) but are never
  // applied; only the padding shrinks to what the chosen ones need.
  max_radius = 0;
  for (const Feature& f : features)
    for (const Term& t : f.terms)
      max_radius = std::max({max_radius, kernels[static_cast<std::size_t>(t.horizontal)].radius,
                             kernels[static_cast<std::size_t>(t.vertical)].radius});
}

void FilterBank::Plan::make_batches() {
  std::vector<detail::BatchItem> rows;
  std::vector<std::vector<detail::BatchItem>> columns(kernels.size());
  std::vector<char> used(kernels.size(), 0);
  for (std::size_t f = 0; f < features.size(); ++f)
    for (const Term& t : features[f].terms) {
      used[static_cast<std::size_t>(t.horizontal)] = 1;
      columns[static_cast<std::size_t>(t.horizontal)].push_back(
          {static_cast<int>(f), t.vertical, t.weight});
    }
  for (std::size_t k = 0; k < kernels.size(); ++k)
    if (used[k]) rows.push_back({static_cast<int>(k), static_cast<int>(k), 1.0});
  horizontal = detail::make_batches(rows, kernels);
  vertical.assign(kernels.size(), {});
  for (std::size_t k = 0; k < kernels.size(); ++k)
    vertical[k] = detail::make_batches(columns[k], kernels);
}

std::string channel_prefix(Channel channel) {
  switch (channel) {
    case Channel::kSaturation:
      return "";
    case Channel::kValue:
      return "value:";
    case Channel::kHeight:
      return "height:";
    case Channel::kObject:
      return "object:";
  }
  throw std::invalid_argument("channel_prefix: not a Channel");
}

bool needs_depth(Channel channel) noexcept {
  return channel == Channel::kHeight || channel == Channel::kObject;
}

std::pair<Channel, std::string> split_channel(const std::string& feature) {
  for (Channel c : {Channel::kValue, Channel::kHeight, Channel::kObject}) {
    const std::string prefix = channel_prefix(c);
    if (feature.compare(0, prefix.size(), prefix) == 0) return {c, feature.substr(prefix.size())};
  }
  return {Channel::kSaturation, feature};
}

const std::vector<std::string>& feature_set_names() {
  static const std::vector<std::string> names{"paper", "rgbd"};
  return names;
}

std::vector<Channel> feature_set_channels(const std::string& set) {
  if (set == "paper") return {Channel::kSaturation};
  if (set == "rgbd") return {Channel::kSaturation, Channel::kValue, Channel::kHeight};
  throw std::invalid_argument("FilterBankOptions::feature_set: '" + set +
                              "' is not a feature set (paper, rgbd)");
}

std::vector<std::string> every_feature_name(const FilterBankOptions& options) {
  FilterBankOptions paper = options;
  paper.features.clear();
  paper.feature_set = "paper";
  const FilterBank bank(paper);
  std::vector<std::string> out;
  for (Channel c : {Channel::kSaturation, Channel::kValue, Channel::kHeight, Channel::kObject})
    for (const std::string& name : bank.names()) out.push_back(channel_prefix(c) + name);
  return out;
}

bool FilterBank::needs_depth() const noexcept {
  return std::any_of(parts_.begin(), parts_.end(),
                     [](const Part& p) { return vision::needs_depth(p.channel); });
}

FilterBank::FilterBank(FilterBankOptions options) : options_(std::move(options)) {
  options_.validate();
  const std::vector<Channel> set_channels = feature_set_channels(options_.feature_set);
  std::vector<std::string> base;  // the paper's names, in its order
  {
    FilterBankOptions paper = options_;
    paper.features.clear();
    paper.feature_set = "paper";
    build_plan(paper, base);
  }
  for (Channel c : set_channels)
    for (const std::string& name : base) all_names_.push_back(channel_prefix(c) + name);
  const std::vector<std::string>& wanted =
      options_.features.empty() ? all_names_ : options_.features;
  // The responses are one OpenCV matrix with a channel per feature, and OpenCV's matrices hold
  // at most CV_CN_MAX (512) channels.
  if (wanted.size() > static_cast<std::size_t>(CV_CN_MAX))
    throw std::invalid_argument("FilterBankOptions::features: " + std::to_string(wanted.size()) +
                                " features, more than the " + std::to_string(CV_CN_MAX) +
                                " one bank computes at once");
  const bool plain = std::all_of(wanted.begin(), wanted.end(), [](const std::string& name) {
    return split_channel(name).first == Channel::kSaturation;
  });
  if (plain) {
    FilterBankOptions saturation = options_;
    saturation.features = wanted;
    std::vector<std::string> unused;
    build_plan(saturation, unused);
    return;
  }
  // Several channels: one paper bank per channel, over that channel's features (checked there,
  // by their names without the prefix, so that an unknown name fails as in a plain bank).
  std::vector<std::string> repeated;
  std::map<std::string, int> seen;
  for (const std::string& name : wanted)
    if (seen[name]++ == 1) repeated.push_back(name);
  if (!repeated.empty())
    throw std::invalid_argument("FilterBankOptions::features: named more than once: '" +
                                repeated.front() + "'");
  for (Channel c : {Channel::kSaturation, Channel::kValue, Channel::kHeight, Channel::kObject}) {
    FilterBankOptions one = options_;
    one.feature_set = "paper";
    one.features.clear();
    std::vector<int> output;
    for (std::size_t f = 0; f < wanted.size(); ++f) {
      const auto [channel, name] = split_channel(wanted[f]);
      if (channel != c) continue;
      one.features.push_back(name);
      output.push_back(static_cast<int>(f));
    }
    if (output.empty()) continue;
    std::shared_ptr<const FilterBank> bank = [&] {
      try {
        return std::make_shared<const FilterBank>(one);
      } catch (const std::invalid_argument& e) {  // the names with their prefix again
        throw std::invalid_argument(std::string(e.what()) + " (of channel '" +
                                    (c == Channel::kSaturation ? "saturation" : channel_prefix(c)) +
                                    "')");
      }
    }();
    parts_.push_back({c, std::move(bank), std::move(output)});
  }
  names_ = wanted;
  plan_ = parts_.front().bank->plan_;  // kernel() and memory_for() look through the parts
  workspace_ = std::make_shared<Workspace>();
}

void FilterBank::build_plan(const FilterBankOptions& options, std::vector<std::string>& base) {
  names_.clear();
  auto plan = std::make_shared<Plan>();
  const double trunc = options.truncation;
  auto gauss = [&](double sigma) {
    return plan->add("g" + number(sigma), [&] { return gaussian(sigma, trunc); });
  };
  auto second = [&](double sigma) {
    return plan->add("g2_" + number(sigma), [&] { return gaussian_second(sigma, trunc); });
  };
  auto half = [&](double sigma, bool first) {
    return plan->add((first ? "hl" : "hr") + number(sigma),
                     [&] { return half_gaussian(sigma, trunc, first); });
  };
  const int delta = plan->add("delta", [] { return fixed({1.0}); });
  auto add = [&](std::string name, std::vector<Term> terms) {
    plan->features.push_back(Feature{std::move(name), std::move(terms)});
  };
  const auto& scales = options.scales;
  for (std::size_t i = 0; i < scales.size(); ++i)
    add("gauss_s" + std::to_string(i), {{gauss(scales[i]), gauss(scales[i]), 1.0}});
  // Half-planes in image coordinates (rows grow downwards): "top" keeps the rows above the
  // pixel (vertical offsets <= 0), "left" the columns to its left.
  for (std::size_t i = 0; i < scales.size(); ++i) {
    const double s = scales[i];
    const std::string tag = "_s" + std::to_string(i);
    add("half_top" + tag, {{gauss(s), half(s, true), 1.0}});
    add("half_bottom" + tag, {{gauss(s), half(s, false), 1.0}});
    add("half_left" + tag, {{half(s, true), gauss(s), 1.0}});
    add("half_right" + tag, {{half(s, false), gauss(s), 1.0}});
  }
  // Scale-normalised: sigma^2 times the Laplacian, so responses are comparable across scales.
  for (std::size_t i = 0; i < scales.size(); ++i) {
    const double s = scales[i];
    add("log_s" + std::to_string(i), {{second(s), gauss(s), s * s}, {gauss(s), second(s), s * s}});
  }
  for (std::size_t i = 0; i < scales.size(); ++i)
    for (std::size_t j = 0; j < options.skews.size(); ++j) {
      const double sx = scales[i], sy = scales[i] * std::sqrt(options.skews[j]);
      add("agauss_s" + std::to_string(i) + "_k" + std::to_string(j), {{gauss(sx), gauss(sy), 1.0}});
    }
  for (std::size_t i = 0; i < scales.size(); ++i)
    for (std::size_t j = 0; j < options.skews.size(); ++j) {
      const double sx = scales[i], sy = scales[i] * std::sqrt(options.skews[j]);
      add("alog_s" + std::to_string(i) + "_k" + std::to_string(j),
          {{second(sx), gauss(sy), sx * sx}, {gauss(sx), second(sy), sx * sx}});
    }
  // Steered Sobel: cos(a) d/dx + sin(a) d/dy, x to the right and y downwards.
  const int diff = plan->add("sobel_d", [] { return fixed({-1.0, 0.0, 1.0}); });
  const int smooth = plan->add("sobel_s", [] { return fixed({1.0, 2.0, 1.0}); });
  for (double a : options.sobel_angles_deg) {
    const double rad = a * kPi / 180.0;
    add("sobel_a" + number(a), {{diff, smooth, std::cos(rad)}, {smooth, diff, std::sin(rad)}});
  }
  for (int h : options.laplacian_spacings) {
    const int d2 = plan->add("d2_" + std::to_string(h), [h] { return second_difference(h); });
    add("laplacian_h" + std::to_string(h), {{d2, delta, 1.0}, {delta, d2, 1.0}});
  }
  for (const Feature& f : plan->features) base.push_back(f.name);
  if (!options.features.empty()) plan->select(options.features);
  for (const Feature& f : plan->features) names_.push_back(f.name);
  plan->make_batches();
  if (options.large_scale == LargeScaleMethod::kRecursive)
    plan->make_recursive(options.recursive_min_sigma);
  plan_ = std::move(plan);
  workspace_ = std::make_shared<Workspace>();
}

cv::Mat FilterBank::value(const cv::Mat& image) {
  if (image.type() != CV_8UC3)
    throw std::invalid_argument(
        "FilterBank: the value and object channels need an 8-bit 3-channel BGR image, got "
        "OpenCV type " +
        std::to_string(image.type()));
  cv::Mat hsv, v, out;
  cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
  cv::extractChannel(hsv, v, 2);
  v.convertTo(out, CV_32F, 1.0 / 255.0);
  return out;
}

cv::Mat FilterBank::saturation(const cv::Mat& image) {
  if (image.empty()) throw std::invalid_argument("FilterBank: the image is empty");
  if (image.type() == CV_32FC1) return image.clone();
  if (image.type() != CV_8UC3)
    throw std::invalid_argument(
        "FilterBank: expected an 8-bit 3-channel BGR image or a 1-channel float saturation "
        "image, got OpenCV type " +
        std::to_string(image.type()));
  cv::Mat hsv;
  cv::cvtColor(image, hsv, cv::COLOR_BGR2HSV);
  cv::Mat s;
  cv::extractChannel(hsv, s, 1);
  cv::Mat out;
  s.convertTo(out, CV_32F, 1.0 / 255.0);
  return out;
}

cv::Mat FilterBank::kernel(int feature) const {
  if (feature < 0 || feature >= size())
    throw std::invalid_argument("FilterBank::kernel: no feature " + std::to_string(feature));
  for (const Part& part : parts_)
    for (std::size_t j = 0; j < part.output.size(); ++j)
      if (part.output[j] == feature) return part.bank->kernel(static_cast<int>(j));
  const Feature& f = plan_->features[static_cast<std::size_t>(feature)];
  int r = 0;
  for (const Term& t : f.terms)
    r = std::max({r, plan_->kernels[static_cast<std::size_t>(t.horizontal)].radius,
                  plan_->kernels[static_cast<std::size_t>(t.vertical)].radius});
  cv::Mat k = cv::Mat::zeros(2 * r + 1, 2 * r + 1, CV_64F);
  for (const Term& t : f.terms) {
    const Kernel1D& h = plan_->kernels[static_cast<std::size_t>(t.horizontal)];
    const Kernel1D& v = plan_->kernels[static_cast<std::size_t>(t.vertical)];
    for (int dv = -v.radius; dv <= v.radius; ++dv)
      for (int du = -h.radius; du <= h.radius; ++du)
        k.at<double>(r + dv, r + du) += t.weight * v.taps[static_cast<std::size_t>(dv + v.radius)] *
                                        h.taps[static_cast<std::size_t>(du + h.radius)];
  }
  return k;
}

cv::Mat FilterBank::contact_sheet(int cell) const {
  if (cell < 8) throw std::invalid_argument("FilterBank::contact_sheet: cell must be >= 8");
  const int columns = 13, label = 14;
  const int grid_rows = (size() + columns - 1) / columns;
  cv::Mat sheet(grid_rows * (cell + label), columns * cell, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int f = 0; f < size(); ++f) {
    const cv::Mat k = kernel(f);
    double lo, hi;
    cv::minMaxLoc(k, &lo, &hi);
    const double scale = std::max(std::abs(lo), std::abs(hi));
    cv::Mat grey;
    k.convertTo(grey, CV_8U, scale > 0 ? 127.0 / scale : 0.0, 128.0);
    cv::Mat resized;
    // Small stencils stay crisp, large kernels are averaged down.
    cv::resize(grey, resized, cv::Size(cell - 4, cell - 4), 0, 0,
               k.rows < cell ? cv::INTER_NEAREST : cv::INTER_AREA);
    cv::Mat bgr;
    cv::cvtColor(resized, bgr, cv::COLOR_GRAY2BGR);
    const int x = (f % columns) * cell, y = (f / columns) * (cell + label);
    bgr.copyTo(sheet(cv::Rect(x + 2, y + 2, cell - 4, cell - 4)));
    cv::putText(sheet, names_[static_cast<std::size_t>(f)], cv::Point(x + 2, y + cell + 9),
                cv::FONT_HERSHEY_PLAIN, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  return sheet;
}

}  // namespace smoothbeta::vision
