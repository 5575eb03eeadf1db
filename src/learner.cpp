#include "smoothbeta/learner.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "smoothbeta/seeds.hpp"

namespace smoothbeta {

namespace {

std::string encode_precision(const VectorXd& precision) {
  std::string out;
  char buffer[32];
  for (Index k = 0; k < precision.size(); ++k) {
    std::snprintf(buffer, sizeof buffer, "%.17g", precision(k));
    if (k > 0) out += ' ';
    out += buffer;
  }
  return out;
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
  sync();
}

ActiveLearner::ActiveLearner(const ActiveLearner& other, std::shared_ptr<TrialStore> store)
    : model_(other.model_),
      criterion_(other.criterion_),
      options_(other.options_),
      store_(std::move(store)),
      last_search_(other.last_search_),
      searched_at_(other.searched_at_) {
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
    }
  }
  if (store_->told_count() > model_.size())
    for (const Trial& t : store_->told(model_.size())) model_.add(t.x, t.successes, t.failures);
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
    try {
      summary = learn_precision(model_, b);
      char loss[32];
      std::snprintf(loss, sizeof loss, "%.17g", summary.loss);
      store_->set_setting(kLearnerPrecisionKey, encode_precision(model_.precision()));
      store_->set_setting(kLearnerSearchedAtKey, std::to_string(n));
      store_->set_setting(kLearnerLossKey, loss);
    } catch (...) {
      model_.set_precision(before);  // the model stays as the store has it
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
