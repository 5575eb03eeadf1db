#include "smoothbeta/session.hpp"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <utility>

#include "session_group.hpp"
#include "smoothbeta/csv.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/parallel.hpp"
#include "split_text.hpp"

namespace smoothbeta {
namespace {

// The session's own settings; the learner keeps its state under "learner.*".
constexpr const char* kFeatures = "session.features";  // one name a line
constexpr const char* kPrior = "session.prior";        // alpha0,beta0
constexpr const char* kStartPrecision = "session.start_precision";
constexpr const char* kCriterion = "session.criterion";
constexpr const char* kRelearn = "session.relearn_every";
constexpr const char* kLease = "session.lease_seconds";
constexpr const char* kBatch = "session.batch";
constexpr const char* kLoss = "session.loss";
constexpr const char* kSeed = "session.seed";
// One line per feature: name, mean and sd separated by tabs (the names make the file readable
// on its own and are checked against the features when read).
constexpr const char* kStandardization = "session.standardization";

std::string shortest(double value) {
  char buffer[32];
  return std::string(buffer, std::to_chars(buffer, buffer + sizeof buffer, value).ptr);
}

std::string join_numbers(const double* values, Index n) {
  std::string out;
  for (Index i = 0; i < n; ++i) out += (i > 0 ? "," : "") + shortest(values[i]);
  return out;
}

using internal::split;

[[noreturn]] void damaged(const std::string& path, const std::string& key,
                          const std::string& why) {
  throw FileError(path, "the session's setting '" + key + "' is damaged: " + why);
}

std::vector<double> parse_numbers(const std::string& path, const std::string& key,
                                  const std::string& text, std::size_t expected) {
  std::vector<double> out;
  for (const std::string& item : split(text, ',')) {
    double value = 0.0;
    if (!parse_number(item, value) || !std::isfinite(value))
      damaged(path, key, "'" + item + "' is not a finite number");
    out.push_back(value);
  }
  if (out.size() != expected)
    damaged(path, key, std::to_string(out.size()) + " values, expected " +
                           std::to_string(expected));
  return out;
}

void check_names(const std::vector<std::string>& names) {
  if (names.empty()) throw std::invalid_argument("a session needs at least one feature");
  std::set<std::string> seen;
  for (const std::string& name : names) {
    if (name.empty()) throw std::invalid_argument("a feature name is empty");
    if (name == "successes" || name == "failures")
      throw std::invalid_argument("a feature may not be called '" + name +
                                  "': the exported trials have a column of that name");
    if (name.find_first_of(",\"\r\n\t") != std::string::npos)
      throw std::invalid_argument("feature name '" + name +
                                  "' holds a comma, quote, tab or line break");
    if (!seen.insert(name).second)
      throw std::invalid_argument("feature name '" + name + "' appears twice");
  }
}

const char* batch_name(BatchMode mode) { return mode == BatchMode::kTop ? "top" : "greedy"; }

Criterion criterion_of(const std::string& name) {
  try {
    return parse_criterion(name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("criterion: ") + e.what());
  }
}

// What a create that failed half-way leaves: the files, or the session's schema on the server.
void remove_session(const std::string& path, const SessionOptions& options) {
  if (is_postgres_url(path)) {
    try {
      PostgresTrialStore::remove(path, options.postgres);
    } catch (...) {  // the create's own failure is the one reported
    }
    return;
  }
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) ::unlink((path + suffix).c_str());
}

std::string encode_standardization(const Standardization& z,
                                   const std::vector<std::string>& names) {
  z.validate(static_cast<Index>(names.size()));
  std::string text;
  for (std::size_t k = 0; k < names.size(); ++k) {
    const Index i = static_cast<Index>(k);
    text += (k > 0 ? "\n" : "") + names[k] + "\t" + shortest(z.mean(i)) + "\t" + shortest(z.sd(i));
  }
  return text;
}

}  // namespace

void SessionOptions::validate() const {
  criterion_of(criterion);
  if (relearn_every < 0) throw std::invalid_argument("relearn_every must be >= 0");
  if (!(lease_seconds > 0.0) || !std::isfinite(lease_seconds))
    throw std::invalid_argument("lease_seconds must be finite and > 0");
  store.validate();
  if (store.read_only) throw std::invalid_argument("store.read_only: a new session is written");
  postgres.validate();
  if (postgres.read_only)
    throw std::invalid_argument("postgres.read_only: a new session is written");
}

namespace {

// The learner writes its state into an empty store when it is built, which a read-only file
// refuses: a session opened read-only runs its learner over a copy of the log in memory.
std::shared_ptr<TrialStore> copy_for_reading(const std::shared_ptr<TrialStore>& store) {
  auto copy = std::make_shared<MemoryTrialStore>(store->dims());
  for (const Trial& t : store->told()) copy->append(t);
  for (const char* key :
       {kLearnerPrecisionKey, kLearnerSearchedAtKey, kLearnerLossKey, kLearnerPriorKey})
    if (const std::optional<std::string> value = store->setting(key)) copy->set_setting(key, *value);
  return copy;
}

}  // namespace

Session::Session(std::string path, std::shared_ptr<TrialStore> store, SessionOptions options,
                 SmoothedBeta model, bool read_only)
    : path_(std::move(path)),
      store_(std::move(store)),
      options_(std::move(options)),
      read_only_(read_only) {
  start_ = std::make_unique<SmoothedBeta>(model.precision(), model.alpha0(), model.beta0());
  start_->set_feature_names(model.feature_names());
  const ProcessGroup* group = process_group();
  rank_ = group != nullptr ? group->rank() : 0;
  if (read_only_) {
    learner_store_ = copy_for_reading(store_);
  } else if (rank_ > 0) {
    mirror_ = std::make_shared<internal::RankMirrorStore>(store_);
    learner_store_ = mirror_;
  } else {
    learner_store_ = store_;
  }
  learner_ =
      std::make_unique<ActiveLearner>(std::move(model), criterion_of(options_.criterion),
                                      learner_options(options_.lease_seconds), learner_store_);
}

Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;
Session::~Session() = default;

LearnerOptions Session::learner_options(double lease_seconds) const {
  LearnerOptions o;
  o.relearn_every = options_.relearn_every;
  o.relearn_in_tell = false;  // a tell only writes the trial; the search waits for an ask
  o.bandwidth.loss = options_.loss;
  o.batch = options_.batch;
  o.lease_seconds = lease_seconds;
  o.seed = options_.seed;
  return o;
}

Session Session::create(const std::string& path, SmoothedBeta model,
                        const SessionOptions& options, const Standardization& standardization) {
  options.validate();
  check_names(model.feature_names());
  const std::string z_text = standardization.empty()
                                 ? std::string()
                                 : encode_standardization(standardization, model.feature_names());
  std::shared_ptr<TrialStore> store;
  std::string shown = path;  // a URL without its password
  if (is_postgres_url(path)) {
    std::shared_ptr<PostgresTrialStore> server =
        PostgresTrialStore::create(path, model.dims(), options.postgres);
    shown = server->url();
    store = std::move(server);
  } else {
    store = SqliteTrialStore::create(path, model.dims(), options.store);
  }
  try {
    std::optional<Session> session;
    // One transaction: a crash leaves either a whole session or an empty file.
    store->exclusive([&] {
      store->set_setting(kFeatures, [&] {
        std::string lines;
        for (const std::string& name : model.feature_names())
          lines += (lines.empty() ? "" : "\n") + name;
        return lines;
      }());
      const double prior[2] = {model.alpha0(), model.beta0()};
      store->set_setting(kPrior, join_numbers(prior, 2));
      store->set_setting(kStartPrecision,
                         join_numbers(model.precision().data(), model.precision().size()));
      store->set_setting(kCriterion, options.criterion);
      store->set_setting(kRelearn, std::to_string(options.relearn_every));
      store->set_setting(kLease, shortest(options.lease_seconds));
      store->set_setting(kBatch, batch_name(options.batch));
      store->set_setting(kLoss, to_string(options.loss));
      store->set_setting(kSeed, std::to_string(options.seed));
      if (!z_text.empty()) store->set_setting(kStandardization, z_text);
      // The learner writes the model's own trials, if any, as the log's first.
      session.emplace(Session(shown, store, options, std::move(model), false));
    });
    return std::move(*session);
  } catch (...) {
    store.reset();
    remove_session(path, options);
    throw;
  }
}

Session Session::create(const std::string& path, const std::vector<std::string>& feature_names,
                        const SessionOptions& options) {
  check_names(feature_names);
  const Index d = static_cast<Index>(feature_names.size());
  SmoothedBeta model(default_precision(d));
  model.set_feature_names(feature_names);
  return create(path, std::move(model), options);
}

Session Session::open(const std::string& path, const SqliteStoreOptions& store_options) {
  if (is_postgres_url(path)) {
    PostgresStoreOptions server;
    server.read_only = store_options.read_only;
    return open(path, server);
  }
  SessionOptions options;
  options.store = store_options;
  options.store.read_only = false;
  return open_store(path, SqliteTrialStore::open(path, store_options), std::move(options),
                    store_options.read_only);
}

Session Session::open(const std::string& url, const PostgresStoreOptions& server_options) {
  std::shared_ptr<PostgresTrialStore> store = PostgresTrialStore::open(url, server_options);
  SessionOptions options;
  options.postgres = server_options;
  options.postgres.read_only = false;
  const std::string shown = store->url();
  return open_store(shown, std::move(store), std::move(options), server_options.read_only);
}

Session Session::open_store(const std::string& path, std::shared_ptr<TrialStore> store,
                            SessionOptions options, bool read_only) {
  const auto need = [&](const char* key) {
    const std::optional<std::string> value = store->setting(key);
    if (!value) throw FileError(path, std::string("the session has no setting '") + key + "'");
    return *value;
  };
  const Index d = store->dims();
  const std::vector<std::string> names = split(need(kFeatures), '\n');
  if (static_cast<Index>(names.size()) != d)
    damaged(path, kFeatures, std::to_string(names.size()) + " names for " +
                                 std::to_string(d) + " features");
  const std::vector<double> prior = parse_numbers(path, kPrior, need(kPrior), 2);
  const std::vector<double> start =
      parse_numbers(path, kStartPrecision, need(kStartPrecision), static_cast<std::size_t>(d));
  options.criterion = need(kCriterion);
  const auto integer = [&](const char* key) {
    const std::string text = need(key);
    std::uint64_t value = 0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), value);
    if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size())
      damaged(path, key, "'" + text + "' is not a non-negative integer");
    return value;
  };
  options.relearn_every = static_cast<Index>(integer(kRelearn));
  options.seed = integer(kSeed);
  options.lease_seconds = parse_numbers(path, kLease, need(kLease), 1)[0];
  const std::string batch = need(kBatch);
  if (batch != "greedy" && batch != "top") damaged(path, kBatch, "'" + batch + "'");
  options.batch = batch == "top" ? BatchMode::kTop : BatchMode::kGreedy;
  try {
    options.loss = parse_loss(need(kLoss));
    options.validate();
    SmoothedBeta model(Eigen::Map<const VectorXd>(start.data(), d), prior[0], prior[1]);
    model.set_feature_names(names);
    return Session(path, std::move(store), std::move(options), std::move(model), read_only);
  } catch (const FileError&) {
    throw;
  } catch (const std::invalid_argument& e) {
    throw FileError(path, std::string("the session's settings are damaged: ") + e.what());
  } catch (const std::runtime_error& e) {  // the learner's settings, read from the store
    throw FileError(path, e.what());
  }
}

std::vector<Choice> Session::ask(const RowMatrix& pool, Index count,
                                 std::optional<double> lease_seconds, const AskHooks& hooks) {
  require_writable("ask");
  if (pool.cols() != store_->dims())
    throw std::invalid_argument("the pool has " + std::to_string(pool.cols()) +
                                " features; the session's model has " +
                                std::to_string(store_->dims()));
  if (count < 1 || count > pool.rows())
    throw std::invalid_argument("count " + std::to_string(count) + " is not in [1, " +
                                std::to_string(pool.rows()) + "], the pool's rows");
  if (lease_seconds && *lease_seconds != learner_->options().lease_seconds) {
    if (!(*lease_seconds > 0.0) || !std::isfinite(*lease_seconds))
      throw std::invalid_argument("the lease must be finite and > 0 seconds");
    // The learner's options are fixed when it is built: a learner for this lease, rebuilt
    // from the log (the model is the same; only the pool caches start afresh).
    learner_ = std::make_unique<ActiveLearner>(*start_, learner_->criterion(),
                                               learner_options(*lease_seconds), learner_store_);
  }
  ProcessGroup* group = process_group();
  const int rank = group != nullptr ? group->rank() : 0;
  if (rank != rank_)  // a rank other than 0 runs its learner over a mirror made at the opening
    throw std::logic_error(
        "the process group changed since the session was opened: open it "
        "again on every rank");
  if (group == nullptr || group->size() <= 1) return learner_->ask(pool, count, hooks);
  return ask_in_group(*group, pool, count, hooks);
}

std::vector<Choice> Session::ask_built_pool(const PoolBuilder& build, Index count,
                                            std::optional<double> lease_seconds,
                                            const AskHooks& hooks) {
  require_writable("ask");
  if (const ProcessGroup* group = process_group(); group != nullptr && group->size() > 1)
    throw std::logic_error(
        "an ask whose pool the session builds runs on one process, not "
        "under a process group of " +
        std::to_string(group->size()) + " ranks");
  std::vector<Choice> out;
  try {
    store_->exclusive([&] {
      learner_->sync();
      if (learner_->relearn_due()) learner_->relearn();
      const RowMatrix& pool = build(learner_->model());
      out = ask(pool, count, lease_seconds, hooks);
      learner_->forget_pool(pool);  // the next call builds another pool, maybe at this address
    });
  } catch (...) {
    // The transaction was undone, a relearning included: the learner in memory goes back to
    // what the file holds (best effort; the first failure is the one reported).
    try {
      learner_ = std::make_unique<ActiveLearner>(*start_, learner_->criterion(),
                                                 learner_->options(), store_);
    } catch (...) {
    }
    throw;
  }
  return out;
}

void Session::require_writable(const char* what) const {
  if (read_only_)
    throw FileError(path_, std::string("the session was opened read-only: cannot ") + what);
}

void Session::exclusive(const std::function<void()>& body) {
  if (rank_ > 0) return body();
  store_->exclusive(body);
}

void Session::require_rank_zero(const char* what) const {
  if (rank_ > 0)
    throw std::logic_error(std::string("under a process group only rank 0 may ") + what +
                           "; this is rank " + std::to_string(rank_));
}

TellResult Session::tell(TrialId trial, double successes, double failures) {
  require_writable("tell");
  require_rank_zero("tell");
  return learner_->tell(trial, successes, failures);
}

TellResult Session::tell(const Eigen::Ref<const VectorXd>& x, double successes, double failures,
                         const std::string& where) {
  require_writable("tell");
  require_rank_zero("tell");
  if (x.size() != store_->dims())
    throw std::invalid_argument("the trial has " + std::to_string(x.size()) +
                                " features; the session's model has " +
                                std::to_string(store_->dims()));
  return learner_->tell(x, successes, failures, where);
}

const SmoothedBeta& Session::model() {
  learner_->sync();
  return learner_->model();
}

ModelMetadata Session::metadata() {
  const SmoothedBeta& m = model();
  ModelMetadata meta;
  // The learner writes its precision key at the start too; the loss only after a search.
  meta.learned = store_->setting(kLearnerLossKey).has_value();
  meta.prior = "fixed";  // a session's learner keeps the prior it was created with
  if (m.size() >= 2) {
    meta.loss = loo_loss(m, m.precision(), options_.loss, false).value;
    meta.loss_name = to_string(options_.loss);
  }
  if (std::optional<Standardization> z = standardization()) meta.standardization = std::move(*z);
  return meta;
}

SessionStatus Session::status() {
  const ModelMetadata meta = metadata();
  const SmoothedBeta& m = learner_->model();
  SessionStatus s;
  s.trials = m.size();
  s.successes = m.successes().sum();
  s.failures = m.failures().sum();
  s.pending = static_cast<Index>(store_->pending(store_clock_now()).size());
  s.features = m.feature_names();
  s.precision = m.precision();
  s.active = active_features(m.precision());
  s.loss = meta.loss;
  s.loss_name = to_string(options_.loss);
  s.learned = meta.learned;
  s.searched_at = learner_->searched_at();
  s.relearn_due = learner_->relearn_due();
  s.criterion = options_.criterion;
  s.relearn_every = options_.relearn_every;
  s.seed = options_.seed;
  s.lease_seconds = options_.lease_seconds;
  return s;
}

void Session::export_trials(const std::string& csv_path) {
  const SmoothedBeta& m = model();
  std::vector<std::string> header = m.feature_names();
  header.push_back("successes");
  header.push_back("failures");
  RowMatrix values(m.size(), m.dims() + 2);
  if (m.size() > 0) {  // (a column of a matrix without rows would offset a null pointer: UB)
    values.leftCols(m.dims()) = m.trials();
    values.col(m.dims()) = m.successes();
    values.col(m.dims() + 1) = m.failures();
  }
  write_csv(csv_path, header, values);
}

std::optional<Standardization> Session::standardization() const {
  const std::optional<std::string> text = store_->setting(kStandardization);
  if (!text) return std::nullopt;
  const std::vector<std::string>& names = start_->feature_names();
  const std::vector<std::string> lines = split(*text, '\n');
  if (lines.size() != names.size())
    damaged(path_, kStandardization, std::to_string(lines.size()) + " lines for " +
                                         std::to_string(names.size()) + " features");
  Standardization out;
  out.mean.resize(static_cast<Index>(names.size()));
  out.sd.resize(static_cast<Index>(names.size()));
  for (std::size_t k = 0; k < lines.size(); ++k) {
    const std::vector<std::string> parts = split(lines[k], '\t');
    if (parts.size() != 3) damaged(path_, kStandardization, "a line without 3 fields");
    if (parts[0] != names[k])
      damaged(path_, kStandardization, "line " + std::to_string(k + 1) + " names '" + parts[0] +
                                           "', the session's feature is '" + names[k] + "'");
    const std::vector<double> values =
        parse_numbers(path_, kStandardization, parts[1] + "," + parts[2], 2);
    out.mean(static_cast<Index>(k)) = values[0];
    out.sd(static_cast<Index>(k)) = values[1];
  }
  try {
    out.validate(static_cast<Index>(names.size()));
  } catch (const std::invalid_argument& e) {
    damaged(path_, kStandardization, e.what());
  }
  return out;
}

void Session::set_standardization(const Standardization& standardization) {
  require_writable("set the standardisation");
  require_rank_zero("set the standardisation");
  const std::string text = encode_standardization(standardization, start_->feature_names());
  store_->exclusive([&] {
    const std::optional<std::string> stored = store_->setting(kStandardization);
    if (stored && *stored != text)
      throw std::invalid_argument(
          "the session has a standardisation already, with which its trials were scaled");
    if (!stored) store_->set_setting(kStandardization, text);
  });
}

}  // namespace smoothbeta
