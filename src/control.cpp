// Controller parameters (Eq. 14) and the control-error-aware point (Fig. 12); see control.hpp.
#include "smoothbeta/control.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "smoothbeta/seeds.hpp"
#include "smoothbeta/active.hpp"

namespace smoothbeta {

namespace {

// Shortest text that reads back as the same double, so a message shows the offending value.
std::string show(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

// Candidate draws are salted, so that a space seed equal to the criterion's seed does not reuse
// the words that seed the criterion's draws (Thompson) at the same candidate.
constexpr std::uint64_t kCandidateSalt = 0x63616e6469646174ull;  // "candidat"

// A uniform double in [0, 1) from the top 53 bits of a 64-bit word.
double unit_interval(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

// Queries per posterior call in choose_actions: enough that the call is as efficient as one
// call with everything (it is split into tiles across threads anyway), few enough that the
// query matrix stays a few hundred MB at most however many objects are passed.
constexpr Index kMaxQueriesPerCall = Index{1} << 20;

// The model columns that hold the object's features: all columns but the action's, in order.
std::vector<Index> object_columns(const std::vector<Index>& action_columns, Index dims) {
  std::vector<char> is_action(static_cast<std::size_t>(dims), 0);
  for (const Index k : action_columns) is_action[static_cast<std::size_t>(k)] = 1;
  std::vector<Index> columns;
  for (Index k = 0; k < dims; ++k)
    if (!is_action[static_cast<std::size_t>(k)]) columns.push_back(k);
  return columns;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Controller parameters

void ActionSpaceOptions::validate() const {
  const std::string where = "ActionSpaceOptions::";
  const Index r = static_cast<Index>(columns.size());
  if (r == 0) fail(where + "columns: no action parameter (need at least one column)");
  for (Index j = 0; j < r; ++j) {
    if (columns[static_cast<std::size_t>(j)] < 0)
      fail(where + "columns[" + std::to_string(j) +
           "] = " + std::to_string(columns[static_cast<std::size_t>(j)]) + " is negative");
    for (Index i = 0; i < j; ++i)
      if (columns[static_cast<std::size_t>(i)] == columns[static_cast<std::size_t>(j)])
        fail(where + "columns: column " + std::to_string(columns[static_cast<std::size_t>(j)]) +
             " is given twice");
  }
  if (lower.size() != r || upper.size() != r)
    fail(where + "lower and upper need " + std::to_string(r) + " values (one per column), got " +
         std::to_string(lower.size()) + " and " + std::to_string(upper.size()));
  for (Index j = 0; j < r; ++j) {
    const std::string at = "[" + std::to_string(j) + "]";
    if (!std::isfinite(lower(j))) fail(where + "lower" + at + " is " + show(lower(j)));
    if (!std::isfinite(upper(j))) fail(where + "upper" + at + " is " + show(upper(j)));
    if (lower(j) > upper(j))
      fail(where + "lower" + at + " = " + show(lower(j)) + " > upper" + at + " = " +
           show(upper(j)));
    if (!std::isfinite(upper(j) - lower(j)))
      fail(where + "upper" + at + " - lower" + at + " overflows");
  }
  if (steps < 0 || samples < 0)
    fail(where + "steps and samples must be >= 0, got " + std::to_string(steps) + " and " +
         std::to_string(samples));
  if ((steps > 0) == (samples > 0))
    fail(where + "give exactly one of steps (a grid) and samples (random draws), got steps = " +
         std::to_string(steps) + " and samples = " + std::to_string(samples));
  if (samples > kMaxCandidates)
    fail(where + "samples = " + std::to_string(samples) + " is more than " +
         std::to_string(kMaxCandidates) + " candidates");
  if (steps > 0) {
    if (steps < 2)
      fail(where + "steps must be >= 2 (the grid includes both bounds), got " +
           std::to_string(steps));
    Index count = 1;
    for (Index j = 0; j < r; ++j) {
      if (count > kMaxCandidates / steps)
        fail(where + "a grid of steps = " + std::to_string(steps) + " over " + std::to_string(r) +
             " parameters is more than " + std::to_string(kMaxCandidates) + " candidates");
      count *= steps;
    }
  }
}

void ActionSpaceOptions::validate(Index dims) const {
  validate();
  if (static_cast<Index>(columns.size()) > dims)
    fail("ActionSpaceOptions::columns: " + std::to_string(columns.size()) +
         " action parameters, but the model has only " + std::to_string(dims) + " features");
  for (std::size_t j = 0; j < columns.size(); ++j)
    if (columns[j] >= dims)
      fail("ActionSpaceOptions::columns[" + std::to_string(j) +
           "] = " + std::to_string(columns[j]) + " is outside the model's " + std::to_string(dims) +
           " features (0 to " + std::to_string(dims - 1) + ")");
}

RowMatrix action_candidates(const ActionSpaceOptions& space) {
  space.validate();
  const Index r = static_cast<Index>(space.columns.size());
  if (space.steps > 0) {
    // The product grid, first parameter slowest (as numpy's ndindex). Endpoints are set exactly
    // rather than computed, so that a bound is always a candidate.
    Index count = 1;
    for (Index j = 0; j < r; ++j) count *= space.steps;
    RowMatrix grid(count, r);
    for (Index k = 0; k < count; ++k) {
      Index rest = k;
      for (Index j = r - 1; j >= 0; --j) {
        const Index i = rest % space.steps;
        rest /= space.steps;
        const double t = static_cast<double>(i) / static_cast<double>(space.steps - 1);
        grid(k, j) = i == space.steps - 1 ? space.upper(j)
                                          : space.lower(j) + t * (space.upper(j) - space.lower(j));
      }
    }
    return grid;
  }
  // Draw (k, j) comes from its own stream of the seed, so the candidates depend on the seed
  // alone (not on a generator's implementation or on threads).
  RowMatrix draws(space.samples, r);
  for (Index k = 0; k < space.samples; ++k)
    for (Index j = 0; j < r; ++j) {
      const double lo = space.lower(j), hi = space.upper(j);
      const double u = unit_interval(stream_seed(space.seed ^ kCandidateSalt,
                                                           static_cast<std::uint64_t>(k * r + j)));
      // u < 1, but lo + u (hi - lo) can round up to hi: keep the draw inside [lo, hi).
      draws(k, j) = hi > lo ? std::min(lo + u * (hi - lo), std::nextafter(hi, lo)) : lo;
    }
  return draws;
}

std::uint64_t object_seed(std::uint64_t seed, Index object) {
  // Object 0 keeps the seed, so a batch of one is choose_action; the others get mixed streams
  // rather than seed + i, so that the batches of seeds s and s + 1 share no object's draws.
  return object == 0 ? seed : stream_seed(seed, static_cast<std::uint64_t>(object));
}

ActionChoice ActionChoices::at(Index i) const {
  if (i < 0 || i >= size())
    fail("ActionChoices::at: object " + std::to_string(i) + " of " + std::to_string(size()));
  ActionChoice c;
  c.action = actions.row(i).transpose();
  c.index = indices[static_cast<std::size_t>(i)];
  c.score = score(i);
  c.alpha = alpha(i);
  c.beta = beta(i);
  c.candidates = candidates;
  c.scores = scores.row(i).transpose();
  c.posterior.alpha = alphas.row(i).transpose();
  c.posterior.beta = betas.row(i).transpose();
  return c;
}

ActionChoices choose_actions(const SmoothedBeta& model, const Eigen::Ref<const RowMatrix>& objects,
                             const ActionSpaceOptions& space, const Criterion& criterion,
                             std::uint64_t seed) {
  const Index d = model.dims();
  space.validate(d);
  const Index r = static_cast<Index>(space.columns.size());
  const std::vector<Index> obj_cols = object_columns(space.columns, d);
  const Index q = d - r;
  if (objects.cols() != q)
    fail("choose_actions: objects have " + std::to_string(objects.cols()) +
         " features, but the model's " + std::to_string(d) + " features less " + std::to_string(r) +
         " action parameters leave " + std::to_string(q));
  const Index n = objects.rows();
  for (Index i = 0; i < n; ++i)
    for (Index k = 0; k < q; ++k)
      if (!std::isfinite(objects(i, k)))
        fail("choose_actions: object " + std::to_string(i) + ", feature " + std::to_string(k) +
             " is " + show(objects(i, k)));

  ActionChoices out;
  out.candidates = action_candidates(space);
  const Index c = out.candidates.rows();
  out.indices.assign(static_cast<std::size_t>(n), -1);
  out.actions.resize(n, r);
  out.score.resize(n);
  out.alpha.resize(n);
  out.beta.resize(n);
  out.scores.resize(n, c);
  out.alphas.resize(n, c);
  out.betas.resize(n, c);

  // Every (object, candidate) pair is one query row, object-major: the posterior (the costly
  // part, O(n c trials active)) runs over all of them in as few calls as memory allows, rather
  // than one small call per object.
  const Index per_call = std::max<Index>(1, kMaxQueriesPerCall / std::max<Index>(c, 1));
  for (Index first = 0; first < n; first += per_call) {
    const Index count = std::min(per_call, n - first);
    RowMatrix queries(count * c, d);
    for (Index i = 0; i < count; ++i)
      for (Index j = 0; j < c; ++j) {
        const Index row = i * c + j;
        for (Index k = 0; k < q; ++k)
          queries(row, obj_cols[static_cast<std::size_t>(k)]) = objects(first + i, k);
        for (Index k = 0; k < r; ++k)
          queries(row, space.columns[static_cast<std::size_t>(k)]) = out.candidates(j, k);
      }
    const BetaPosterior post = model.posterior(queries);
    for (Index i = 0; i < count; ++i) {
      const Index obj = first + i;
      const std::uint64_t obj_seed = object_seed(seed, obj);
      const auto a = post.alpha.segment(i * c, c);
      const auto b = post.beta.segment(i * c, c);
      // Eq. 14 with criterion = mean; ties go to a seeded draw, never to the first candidate
      // (a flat posterior, before any trial, would otherwise always pick the lower bound).
      const VectorXd s = criterion.score(a, b, obj_seed);
      const Index best = seeded_argmax(s, obj_seed);
      out.indices[static_cast<std::size_t>(obj)] = best;
      out.actions.row(obj) = out.candidates.row(best);
      out.score(obj) = s(best);
      out.alpha(obj) = a(best);
      out.beta(obj) = b(best);
      out.scores.row(obj) = s.transpose();
      out.alphas.row(obj) = a.transpose();
      out.betas.row(obj) = b.transpose();
    }
  }
  return out;
}

ActionChoice choose_action(const SmoothedBeta& model, const Eigen::Ref<const VectorXd>& object,
                           const ActionSpaceOptions& space, const Criterion& criterion,
                           std::uint64_t seed) {
  space.validate(model.dims());
  const Index q = model.dims() - static_cast<Index>(space.columns.size());
  if (object.size() != q)
    fail("choose_action: the object has " + std::to_string(object.size()) +
         " features, but the model's " + std::to_string(model.dims()) + " features less " +
         std::to_string(space.columns.size()) + " action parameters leave " + std::to_string(q));
  const RowMatrix one = object.transpose();
  return choose_actions(model, one, space, criterion, seed).at(0);
}

// ---------------------------------------------------------------------------------------------
// Control-error-aware point

void ControlErrorOptions::validate() const {
  if (!(std::isfinite(sigma) && sigma >= 0.0))
    fail("ControlErrorOptions::sigma must be finite and >= 0 (pixels), got " + show(sigma));
  if (!(std::isfinite(truncation) && truncation > 0.0))
    fail("ControlErrorOptions::truncation must be finite and > 0, got " + show(truncation));
  if (!(truncation * sigma <= kMaxRadius))
    fail("ControlErrorOptions: the window radius truncation * sigma = " + show(truncation * sigma) +
         " pixels is more than " + show(kMaxRadius));
  if (border != BorderRule::kConstant && border != BorderRule::kRenormalise)
    fail("ControlErrorOptions::border is not a BorderRule");
  if (!std::isfinite(outside_value))
    fail("ControlErrorOptions::outside_value must be finite, got " + show(outside_value));
}

namespace {

Index window_radius(const ControlErrorOptions& options) {
  return static_cast<Index>(std::ceil(options.truncation * options.sigma));
}

// g(0..keep) of the Gaussian of `sigma` cut at |k| <= radius, normalised so that
// sum over k in [-radius, radius] of g(|k|) = 1. Offsets beyond `keep` (past the map) are
// summed into the normaliser but not stored.
std::vector<double> gaussian_taps(double sigma, Index radius, Index keep) {
  if (radius == 0) return {1.0};
  const double c = -0.5 / (sigma * sigma);
  double total = 1.0;
  for (Index k = 1; k <= radius; ++k) total += 2.0 * std::exp(c * static_cast<double>(k * k));
  std::vector<double> g(static_cast<std::size_t>(std::min(radius, keep) + 1));
  for (std::size_t k = 0; k < g.size(); ++k)
    g[k] = std::exp(c * static_cast<double>(k * k)) / total;
  return g;
}

// The share of the 1-D window that lands inside [0, size) when aiming at each position.
std::vector<double> inside_weight(const std::vector<double>& g, Index size) {
  const Index reach = static_cast<Index>(g.size()) - 1;
  std::vector<double> w(static_cast<std::size_t>(size));
  for (Index p = 0; p < size; ++p) {
    double sum = 0.0;
    for (Index t = -std::min(reach, p); t <= std::min(reach, size - 1 - p); ++t)
      sum += g[static_cast<std::size_t>(std::abs(t))];
    w[static_cast<std::size_t>(p)] = sum;
  }
  return w;
}

}  // namespace

RowMatrix blur_control_error(const Eigen::Ref<const RowMatrix>& mean_map,
                             const ControlErrorOptions& options) {
  options.validate();
  const Index h = mean_map.rows(), w = mean_map.cols();
  if (h < 1 || w < 1)
    fail("blur_control_error: the map is " + std::to_string(h) + " x " + std::to_string(w) +
         " (it needs at least one pixel)");
  for (Index y = 0; y < h; ++y)
    for (Index x = 0; x < w; ++x)
      if (!std::isfinite(mean_map(y, x)))
        fail("blur_control_error: map value at row " + std::to_string(y) + ", column " +
             std::to_string(x) + " is " + show(mean_map(y, x)));

  const std::vector<double> g =
      gaussian_taps(options.sigma, window_radius(options), std::max(h, w) - 1);
  const Index reach = static_cast<Index>(g.size()) - 1;
  const auto tap = [&](Index t) { return g[static_cast<std::size_t>(std::abs(t))]; };
  const bool parallel = h * w * (reach + 1) > (Index{1} << 16);

  // The 2-D window is g(dy) g(dx): one horizontal pass, then one vertical, each over the
  // offsets that stay inside the map, in increasing order (every output is one thread's fixed
  // sum, so the result does not depend on the number of threads).
  RowMatrix across(h, w);
#pragma omp parallel for schedule(static) if (parallel)
  for (Index y = 0; y < h; ++y)
    for (Index x = 0; x < w; ++x) {
      double sum = 0.0;
      for (Index t = -std::min(reach, x); t <= std::min(reach, w - 1 - x); ++t)
        sum += tap(t) * mean_map(y, x + t);
      across(y, x) = sum;
    }
  RowMatrix out(h, w);
#pragma omp parallel for schedule(static) if (parallel)
  for (Index y = 0; y < h; ++y) {
    out.row(y).setZero();
    for (Index t = -std::min(reach, y); t <= std::min(reach, h - 1 - y); ++t)
      out.row(y) += tap(t) * across.row(y + t);
  }

  // The window's share inside the map at (y, x) is wy(y) wx(x). The rest landed outside: it
  // counts as outside_value (kConstant), or is dropped and the inside renormalised.
  const std::vector<double> wy = inside_weight(g, h), wx = inside_weight(g, w);
  for (Index y = 0; y < h; ++y)
    for (Index x = 0; x < w; ++x) {
      const double inside = wy[static_cast<std::size_t>(y)] * wx[static_cast<std::size_t>(x)];
      if (options.border == BorderRule::kRenormalise)
        out(y, x) /= inside;
      else if (options.outside_value != 0.0)
        out(y, x) += options.outside_value * (1.0 - inside);
    }
  return out;
}

void BestPointOptions::validate() const {
  if (score != BestScore::kMean && score != BestScore::kLower && score != BestScore::kRobust &&
      score != BestScore::kRobustLower)
    throw std::invalid_argument("BestPointOptions::score is not a BestScore");
  if (!(level > 0.0 && level < 1.0))
    throw std::invalid_argument("BestPointOptions::level must lie in (0, 1), got " +
                                std::to_string(level));
  control.validate();
}

namespace {

const char* score_name(BestScore s) {
  switch (s) {
    case BestScore::kMean:
      return "mean";
    case BestScore::kLower:
      return "lower";
    case BestScore::kRobust:
      return "robust";
    case BestScore::kRobustLower:
      return "robust-lower";
  }
  return "?";
}

}  // namespace

std::string best_rule_name(const BestPointOptions& options) {
  return std::string(score_name(options.score)) + (options.object_only ? "+object" : "");
}

std::vector<std::string> best_rule_names() {
  const BestPointOptions defaults;
  std::vector<std::string> names{best_rule_name(defaults)};
  for (BestScore s :
       {BestScore::kMean, BestScore::kLower, BestScore::kRobust, BestScore::kRobustLower})
    for (bool object : {false, true}) {
      BestPointOptions o;
      o.score = s;
      o.object_only = object;
      if (best_rule_name(o) != names.front()) names.push_back(best_rule_name(o));
    }
  return names;
}

BestPointOptions parse_best_rule(const std::string& name, BestPointOptions base) {
  for (BestScore s :
       {BestScore::kMean, BestScore::kLower, BestScore::kRobust, BestScore::kRobustLower})
    for (bool object : {false, true}) {
      base.score = s;
      base.object_only = object;
      if (best_rule_name(base) == name) return base;
    }
  std::string all;
  for (const std::string& n : best_rule_names()) all += (all.empty() ? "" : ", ") + n;
  throw std::invalid_argument("'" + name + "' is not a best-point rule (" + all + ")");
}

VectorXd best_point_scores(const BetaPosterior& posterior, Index rows, Index cols,
                           const BestPointOptions& options) {
  options.validate();
  if (rows < 1 || cols < 1 || rows * cols != posterior.size())
    throw std::invalid_argument("best_point: a grid of " + std::to_string(rows) + " x " +
                                std::to_string(cols) + " for " + std::to_string(posterior.size()) +
                                " posteriors");
  VectorXd score(posterior.size());
  const bool lower = options.score == BestScore::kLower || options.score == BestScore::kRobustLower;
  const double q = (1.0 - options.level) / 2.0;
  for (Index k = 0; k < score.size(); ++k)
    score(k) = lower ? BetaDist(posterior.alpha(k), posterior.beta(k)).quantile(q)
                     : posterior.alpha(k) / (posterior.alpha(k) + posterior.beta(k));
  if (options.score == BestScore::kRobust || options.score == BestScore::kRobustLower) {
    const RowMatrix blurred =
        blur_control_error(Eigen::Map<const RowMatrix>(score.data(), rows, cols), options.control);
    score = Eigen::Map<const VectorXd>(blurred.data(), blurred.size());
  }
  return score;
}

BestPoint best_point(const BetaPosterior& posterior, Index rows, Index cols,
                     const std::vector<unsigned char>& object, const BestPointOptions& options) {
  VectorXd score = best_point_scores(posterior, rows, cols, options);
  if (!object.empty() && static_cast<Index>(object.size()) != score.size())
    throw std::invalid_argument("best_point: " + std::to_string(object.size()) +
                                " object flags for " + std::to_string(score.size()) +
                                " candidates");
  const bool restrict = options.object_only && std::any_of(object.begin(), object.end(),
                                                           [](unsigned char o) { return o != 0; });
  VectorXd allowed = score;
  if (restrict)
    for (Index k = 0; k < score.size(); ++k)
      if (object[static_cast<std::size_t>(k)] == 0)
        allowed(k) = -std::numeric_limits<double>::infinity();
  BestPoint best;
  best.candidate = seeded_argmax(allowed, options.control.seed);
  best.score = score(best.candidate);
  best.on_object = !object.empty() && object[static_cast<std::size_t>(best.candidate)] != 0;
  return best;
}

ControlErrorPoint control_error_aware_point(const Eigen::Ref<const RowMatrix>& mean_map,
                                            const ControlErrorOptions& options) {
  ControlErrorPoint result;
  result.blurred = blur_control_error(mean_map, options);  // validates
  result.radius = window_radius(options);
  const Index w = mean_map.cols();
  const RowMatrix map = mean_map;  // contiguous, whatever the caller's strides
  const auto point = [&](Index flat) {
    MapPoint p;
    p.row = flat / w;
    p.col = flat % w;
    p.mean = map(p.row, p.col);
    p.expected = result.blurred(p.row, p.col);
    return p;
  };
  // Both through the same seeded tie-break, so with sigma = 0 (blurred == map) they coincide.
  result.plain =
      point(seeded_argmax(Eigen::Map<const VectorXd>(map.data(), map.size()), options.seed));
  result.robust = point(seeded_argmax(
      Eigen::Map<const VectorXd>(result.blurred.data(), result.blurred.size()), options.seed));
  return result;
}

}  // namespace smoothbeta
