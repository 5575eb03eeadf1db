#include "smoothbeta/learner.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

#include "smoothbeta/seeds.hpp"

namespace smoothbeta {

namespace {

// Appends `value` to `out`, space-separated, to 17 significant digits (it reads back exactly).
void append_number(std::string& out, double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  if (!out.empty()) out += ' ';
  out += buffer;
}

std::string encode_precision(const VectorXd& precision) {
  std::string out;
  for (Index k = 0; k < precision.size(); ++k) append_number(out, precision(k));
  return out;
}

// kLearnerPriorKey's text for the model's prior (learner.hpp says the layout).
std::string encode_prior(const SmoothedBeta& model) {
  std::string out;
  for (const double v : {model.alpha0(), model.beta0(), model.count_weight()})
    append_number(out, v);
  if (const AdaptivePrior* a = model.adaptive_prior()) {
    const PriorMean& m = a->mean;
    out += " adaptive";
    append_number(out, a->strength);
    append_number(out, m.lambda);
    out += ' ' + std::to_string(m.features.size());
    for (const Index f : m.features) out += ' ' + std::to_string(f);
    for (const VectorXd* v : {&m.center, &m.scale})
      for (Index k = 0; k < v->size(); ++k) append_number(out, (*v)(k));
    for (Index k = 0; k < m.coefficients.cols(); ++k) append_number(out, m.coefficients(0, k));
    if (m.reference.rows() > 0) {
      out += " trust";
      append_number(out, m.reach);
      out += ' ' + std::to_string(m.reference.rows());
      for (Index c = 0; c < m.base.size(); ++c) append_number(out, m.base(c));
      for (Index i = 0; i < m.reference.rows(); ++i)
        for (Index k = 0; k < m.reference.cols(); ++k) append_number(out, m.reference(i, k));
    }
  }
  return out;
}

// A model's prior, kept to be put back: copying the model would copy its trials.
struct PriorState {
  double alpha0, beta0, weight;
  std::optional<AdaptivePrior> adaptive;
  explicit PriorState(const SmoothedBeta& m)
      : alpha0(m.alpha0()), beta0(m.beta0()), weight(m.count_weight()) {
    if (m.adaptive_prior()) adaptive = *m.adaptive_prior();
  }
  void restore(SmoothedBeta& m) const {
    m.set_prior(alpha0, beta0, weight);
    if (adaptive) m.set_adaptive_prior(*adaptive);
  }
};

// Sets the prior kLearnerPriorKey's `text` holds on `model`; std::runtime_error naming the
// setting if it does not hold one for a model of model.dims() features (the model unchanged).
void decode_prior(const std::string& text, SmoothedBeta& model) {
  const auto bad = [&](const std::string& why) {
    return std::runtime_error(std::string("the store's setting ") + kLearnerPriorKey + " " + why);
  };
  const char* p = text.c_str();
  const auto number = [&] {
    // Not errno: a subnormal coefficient reads back exactly but sets ERANGE; an overflow is inf.
    char* end = nullptr;
    const double v = std::strtod(p, &end);
    if (end == p || !std::isfinite(v)) throw bad("is not a list of numbers");
    p = end;
    return v;
  };
  const double alpha0 = number(), beta0 = number(), weight = number();
  while (*p == ' ') ++p;
  const PriorState before(model);
  try {
    if (*p == '\0') {
      model.set_prior(alpha0, beta0, weight);
    } else {
      if (std::strncmp(p, "adaptive", 8) != 0) throw bad("has text after its three numbers");
      p += 8;
      AdaptivePrior a;
      a.strength = number();
      a.mean.lambda = number();
      const double features = number();
      if (!(features >= 0.0 && features <= static_cast<double>(model.dims())) ||
          features != std::floor(features))
        throw bad("does not give a count of features");
      const Index f = static_cast<Index>(features);
      a.mean.features.resize(static_cast<std::size_t>(f));
      for (Index& k : a.mean.features) {
        const double v = number();
        if (v != std::floor(v) || !(v >= 0.0 && v < static_cast<double>(model.dims())))
          throw bad("names a feature the model does not have");
        k = static_cast<Index>(v);
      }
      a.mean.center.resize(f);
      a.mean.scale.resize(f);
      a.mean.coefficients.resize(1, f + 1);
      for (Index k = 0; k < f; ++k) a.mean.center(k) = number();
      for (Index k = 0; k < f; ++k) a.mean.scale(k) = number();
      for (Index k = 0; k <= f; ++k) a.mean.coefficients(0, k) = number();
      while (*p == ' ') ++p;
      if (std::strncmp(p, "trust", 5) == 0) {
        p += 5;
        a.mean.reach = number();
        const double rows = number();
        if (!(rows >= 1.0 && rows <= static_cast<double>(kPriorReferenceRows)) ||
            rows != std::floor(rows))
          throw bad("does not give a count of reference rows");
        a.mean.base.resize(2);
        for (Index c = 0; c < 2; ++c) a.mean.base(c) = number();
        a.mean.reference.resize(static_cast<Index>(rows), f);
        for (Index i = 0; i < a.mean.reference.rows(); ++i)
          for (Index k = 0; k < f; ++k) a.mean.reference(i, k) = number();
        while (*p == ' ') ++p;
      }
      if (*p != '\0') throw bad("holds more numbers than its adaptive prior");
      model.set_prior(alpha0, beta0, weight);
      model.set_adaptive_prior(std::move(a));
    }
  } catch (const std::invalid_argument& e) {
    before.restore(model);
    throw bad(std::string("does not hold a valid prior: ") + e.what());
  }
}

VectorXd decode_precision(const std::string& text, Index dims) {
  VectorXd precision(dims);
  const char* p = text.c_str();
  for (Index k = 0; k < dims; ++k) {
    char* end = nullptr;
    errno = 0;
    precision(k) = std::strtod(p, &end);
    if (end == p || errno == ERANGE || !(precision(k) >= 0.0) || !std::isfinite(precision(k)))
      throw std::runtime_error(std::string("the store's setting ") + kLearnerPrecisionKey +
                               " does not hold " + std::to_string(dims) + " precisions >= 0");
    p = end;
  }
  while (*p == ' ') ++p;
  if (*p != '\0')
    throw std::runtime_error(std::string("the store's setting ") + kLearnerPrecisionKey +
                             " holds more than " + std::to_string(dims) + " precisions");
  return precision;
}

Index decode_count(const std::string& text) {
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (end == text.c_str() || *end != '\0' || value < 0)
    throw std::runtime_error(std::string("the store's setting ") + kLearnerSearchedAtKey +
                             " is not a count: " + text);
  return static_cast<Index>(value);
}

}  // namespace

void LearnerOptions::validate() const {
  if (relearn_every < 0)
    throw std::invalid_argument("LearnerOptions::relearn_every must be >= 0, got " +
                                std::to_string(relearn_every));
  if (batch != BatchMode::kGreedy && batch != BatchMode::kTop)
    throw std::invalid_argument("LearnerOptions::batch is not a BatchMode");
  if (!(std::isfinite(lease_seconds) && lease_seconds > 0.0))
    throw std::invalid_argument("LearnerOptions::lease_seconds must be finite and > 0");
  if (max_cached_pools < 1)
    throw std::invalid_argument("LearnerOptions::max_cached_pools must be >= 1");
}

// A pool's cache, found again by the pool's address and shape.
struct ActiveLearner::CachedPool {
  const RowMatrix* pool;
  Index rows, cols;
  PoolCache cache;
};

ActiveLearner::ActiveLearner(SmoothedBeta model, Criterion criterion, LearnerOptions options,
                             std::shared_ptr<TrialStore> store)
    : model_(std::move(model)),
      criterion_(std::move(criterion)),
      options_(std::move(options)),
      store_(store ? std::move(store) : std::make_shared<MemoryTrialStore>(model_.dims())) {
  options_.validate();
  options_.bandwidth.validate(model_.dims());
  if (store_->dims() != model_.dims())
    throw std::invalid_argument("ActiveLearner: the store holds " +
                                std::to_string(store_->dims()) + " features, the model " +
                                std::to_string(model_.dims()));
  store_->exclusive([&] {
    if (store_->told_count() == 0) {
      // A new log: the model's own trials come first, and the schedule counts from after them.
      const auto counts = model_.engine().counts();
      for (Index i = 0; i < model_.size(); ++i)
        store_->append(Trial{0, model_.trials().row(i).transpose(), counts(i, 0), counts(i, 1), {}});
      searched_at_ = model_.size();
      // Written only when they differ, so that reopening an empty log (a session asked nothing
      // yet) leaves the file as it was.
      const auto put = [&](const char* key, const std::string& value) {
        if (store_->setting(key) != value) store_->set_setting(key, value);
      };
      put(kLearnerPrecisionKey, encode_precision(model_.precision()));
      put(kLearnerSearchedAtKey, std::to_string(searched_at_));
    } else if (model_.size() > 0) {
      throw std::invalid_argument(
          "ActiveLearner: the store already holds trials, so the model must hold none (it is "
          "rebuilt from the store)");
    }
  });
  sync_prior();  // a learned prior the store holds; later syncs read it after a search only
  sync();
}

ActiveLearner::ActiveLearner(const ActiveLearner& other, std::shared_ptr<TrialStore> store)
    : model_(other.model_),
      criterion_(other.criterion_),
      options_(other.options_),
      store_(std::move(store)),
      last_search_(other.last_search_),
      searched_at_(other.searched_at_),
      prior_text_(other.prior_text_) {
  if (!store_ || store_->dims() != model_.dims() || store_->told_count() != model_.size())
    throw std::invalid_argument(
        "ActiveLearner copy: the store must hold the trials of the learner copied");
  for (const auto& c : other.caches_) caches_.push_back(std::make_unique<CachedPool>(*c));
}

ActiveLearner::ActiveLearner(ActiveLearner&&) noexcept = default;
ActiveLearner& ActiveLearner::operator=(ActiveLearner&&) noexcept = default;
ActiveLearner::~ActiveLearner() = default;

void ActiveLearner::sync() {
  // The precisions a search stored (ours or another process's), then the trials told since.
  const std::optional<std::string> at = store_->setting(kLearnerSearchedAtKey);
  const std::optional<std::string> precision = store_->setting(kLearnerPrecisionKey);
  if (at && precision) {
    const Index searched_at = decode_count(*at);
    if (searched_at != searched_at_ || encode_precision(model_.precision()) != *precision) {
      model_.set_precision(decode_precision(*precision, model_.dims()));
      searched_at_ = searched_at;
      // A search that learns the prior stores it with the precisions: read only after one.
      sync_prior();
    }
  }
  if (store_->told_count() > model_.size())
    for (const Trial& t : store_->told(model_.size())) model_.add(t.x, t.successes, t.failures);
}

void ActiveLearner::sync_prior() {
  if (const std::optional<std::string> prior = store_->setting(kLearnerPriorKey);
      prior && *prior != prior_text_) {
    decode_prior(*prior, model_);
    prior_text_ = *prior;
  }
}

bool ActiveLearner::relearn_due() const {
  return options_.relearn_every > 0 && model_.size() >= 2 &&
         model_.size() - searched_at_ >= options_.relearn_every;
}

BandwidthSummary ActiveLearner::relearn() {
  BandwidthSummary summary;
  store_->exclusive([&] {
    sync();
    const Index n = model_.size();
    if (n < 2)
      throw std::invalid_argument("ActiveLearner::relearn needs >= 2 trials, the model holds " +
                                  std::to_string(n));
    BandwidthOptions b = options_.bandwidth;
    b.seed = stream_seed(stream_seed(options_.seed, kLearnerSearchStream),
                         static_cast<std::uint64_t>(n));
    const VectorXd before = model_.precision();
    const PriorState prior_before(model_);
    try {
      summary = learn_precision(model_, b);
      char loss[32];
      std::snprintf(loss, sizeof loss, "%.17g", summary.loss);
      store_->set_setting(kLearnerPrecisionKey, encode_precision(model_.precision()));
      store_->set_setting(kLearnerSearchedAtKey, std::to_string(n));
      store_->set_setting(kLearnerLossKey, loss);
      if (b.prior != PriorMode::kFixed) {
        std::string text = encode_prior(model_);
        store_->set_setting(kLearnerPriorKey, text);
        prior_text_ = std::move(text);
      }
    } catch (...) {
      // The model stays as the store has it.
      model_.set_precision(before);
      prior_before.restore(model_);
      throw;
    }
    searched_at_ = n;
  });
  last_search_ = summary;
  return summary;
}

PoolCache& ActiveLearner::cache_for(const RowMatrix& pool) {
  const auto same = [&](const std::unique_ptr<CachedPool>& c) {
    return c->pool == &pool && c->rows == pool.rows() && c->cols == pool.cols();
  };
  auto it = std::find_if(caches_.begin(), caches_.end(), same);
  if (it == caches_.end()) {
    caches_.push_back(
        std::make_unique<CachedPool>(CachedPool{&pool, pool.rows(), pool.cols(), PoolCache(model_, pool)}));
    if (caches_.size() > options_.max_cached_pools) caches_.erase(caches_.begin());
    return caches_.back()->cache;
  }
  std::rotate(it, it + 1, caches_.end());  // the most recently used last
  PoolCache& cache = caches_.back()->cache;
  cache.sync(model_);
  return cache;
}

const PoolCache& ActiveLearner::pool_cache(const RowMatrix& pool) {
  sync();
  return cache_for(pool);
}

void ActiveLearner::forget_pool(const RowMatrix& pool) {
  caches_.erase(std::remove_if(caches_.begin(), caches_.end(),
                               [&](const std::unique_ptr<CachedPool>& c) { return c->pool == &pool; }),
                caches_.end());
}

std::vector<Choice> ActiveLearner::ask(const RowMatrix& pool, Index count,
                                       const AskHooks& hooks) {
  if (pool.cols() != model_.dims())
    throw std::invalid_argument("ActiveLearner::ask: the pool has " +
                                std::to_string(pool.cols()) + " features, the model " +
                                std::to_string(model_.dims()));
  std::vector<Choice> out;
  store_->exclusive([&] {
    sync();
    if (!options_.relearn_in_tell && relearn_due()) relearn();
    const PoolCache& cache = cache_for(pool);
    SelectOptions select_options;
    select_options.count = count;
    select_options.batch = options_.batch;
    select_options.seed = stream_seed(stream_seed(options_.seed, kLearnerSelectStream),
                                      static_cast<std::uint64_t>(model_.size()));
    // Candidates another ask handed out and nobody has told yet are left to their holder.
    const std::vector<Index> active = active_features(model_.precision());
    const auto same = [&](Index i, const VectorXd& x) {
      if (!hooks.features) return pool.row(i) == x.transpose();
      for (const Index k : active)
        if (pool(i, k) != x(k)) return false;
      return true;
    };
    for (const Reservation& r : store_->pending(hooks.now.value_or(store_clock_now())))
      for (Index i = 0; i < pool.rows(); ++i)
        if (same(i, r.x)) select_options.exclude.push_back(i);
    const Selection selection = select(cache, criterion_, select_options);
    std::vector<Reservation> candidates;
    for (std::size_t j = 0; j < selection.indices.size(); ++j) {
      const Index i = selection.indices[j];
      candidates.push_back(Reservation{
          0, hooks.features ? hooks.features(i) : VectorXd(pool.row(i).transpose()),
          hooks.where ? hooks.where(i) : "{\"pool_row\":" + std::to_string(i) + "}",
          selection.scores[j], 0.0});
    }
    const std::vector<Reservation> reserved = store_->reserve(candidates, options_.lease_seconds);
    for (std::size_t j = 0; j < reserved.size(); ++j)
      out.push_back(Choice{reserved[j].id, selection.indices[j], selection.scores[j]});
  });
  return out;
}

void ActiveLearner::after_tell(TellResult& result) {
  sync();
  if (options_.relearn_in_tell && relearn_due()) result.search = relearn();
}

TellResult ActiveLearner::tell(TrialId trial, double successes, double failures) {
  TellResult result;
  result.trial = trial;
  result.status = store_->record(trial, successes, failures);
  after_tell(result);
  return result;
}

TellResult ActiveLearner::tell(const Eigen::Ref<const VectorXd>& x, double successes,
                               double failures, const std::string& where) {
  if (x.size() != model_.dims())
    throw std::invalid_argument("ActiveLearner::tell: x has " + std::to_string(x.size()) +
                                " features, the model " + std::to_string(model_.dims()));
  TellResult result;
  result.trial = store_->append(Trial{0, x, successes, failures, where});
  after_tell(result);
  return result;
}

}  // namespace smoothbeta
