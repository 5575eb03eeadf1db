// smoothbeta session init|ask|tell|status|export|model: a durable ask/tell loop in an SQLite
// file or on a PostgreSQL server (--db postgresql://...; session.hpp), driven one command at a
// time, as a robot's controller would.
//
// Every option is checked, and every input file read, before the database is written; a
// refused command leaves the database as it was (each write is one transaction). Commands that
// only read (status, export, model) open the file read-only. The verbs on images (ask --image,
// tell --image --pixel) are in cli_session_image.cpp (cli_heavy.hpp): this file includes no
// OpenCV, so that a tell by trial id starts without the image libraries.
#include <cmath>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "cli_common.hpp"
#include "cli_heavy.hpp"
#include "cli_session.hpp"
#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/model_file.hpp"
#include "smoothbeta/npy.hpp"
#include "smoothbeta/session.hpp"

namespace smoothbeta::cli {
namespace {

constexpr Bounds kSessionRelearnBounds{0, 1'000'000'000};

using Json = nlohmann::ordered_json;

CLI::Option* add_db(CLI::App* cmd, SessionArgs& args, const std::string& what) {
  return cmd->add_option("--db", args.db, what + ", or a postgresql:// URL")
      ->required()
      ->type_name("DB");
}

bool ends_with(const std::string& text, const std::string& tail) {
  return text.size() >= tail.size() && text.compare(text.size() - tail.size(), tail.size(), tail) == 0;
}

// The pool as rows of the model's features: a CSV's columns found by name (as score and select
// read it), or a 2-D .npy whose columns are the features in order.
RowMatrix read_pool(const std::string& path, const SmoothedBeta& model, const std::string& db) {
  if (!ends_with(path, ".npy")) {
    const CsvTable table = read_csv(path);
    if (table.values.rows() == 0) throw FileError(path, "the pool has no rows");
    return model_queries(table, model, db);
  }
  const NpyArray array = read_npy(path);
  if (array.shape.size() != 2)
    throw FileError(path, "a pool .npy must be 2-D (candidates x features); this one is " +
                              std::to_string(array.shape.size()) + "-D");
  const Index rows = static_cast<Index>(array.shape[0]);
  const Index cols = static_cast<Index>(array.shape[1]);
  if (cols != model.dims())
    throw FileError(path, "the pool has " + count_of(cols, "column") + "; the session's model has " +
                              count_of(model.dims(), "feature") + " (" +
                              join(model.feature_names()) + "), in that order");
  if (rows == 0) throw FileError(path, "the pool has no rows");
  const RowMatrix pool = Eigen::Map<const RowMatrix>(array.values.data(), rows, cols);
  for (Index i = 0; i < rows; ++i)
    for (Index k = 0; k < cols; ++k)
      if (!std::isfinite(pool(i, k)))
        throw FileError(path, "row " + std::to_string(i) + ", feature " +
                                  model.feature_names()[static_cast<std::size_t>(k)] +
                                  ": not a finite number");
  return pool;
}

// "a,b,c" -> {"a", "b", "c"} (empty items kept, for the caller to refuse).
std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    items.push_back(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return items;
    start = comma + 1;
  }
}

// Comma-separated finite numbers.
std::vector<double> number_list(const std::string& option, const std::string& text) {
  std::vector<double> values;
  for (const std::string& item : split_commas(text))
    values.push_back(parse_double_option(option + " value " + std::to_string(values.size() + 1), item));
  return values;
}

}  // namespace

Session open_session(const SessionArgs& args, bool write) {
  SqliteStoreOptions options;
  options.read_only = !write;
  return Session::open(args.db, options);
}

std::pair<double, double> tell_outcome(const SessionArgs& args) {
  const int given = int{args.success} + int{args.failure} + int{!args.counts.empty()};
  if (given != 1)
    throw std::invalid_argument("give exactly one of --success, --failure, --counts S,F");
  if (args.success) return {1.0, 0.0};
  if (args.failure) return {0.0, 1.0};
  const std::vector<double> c = number_list("--counts", args.counts);
  if (c.size() != 2 || c[0] < 0.0 || c[1] < 0.0 || !(c[0] + c[1] > 0.0) || c[0] > kMaxCount ||
      c[1] > kMaxCount)
    throw std::invalid_argument("--counts " + args.counts +
                                ": two counts S,F, both >= 0, at most 2^53 and not both 0");
  return {c[0], c[1]};
}

void write_or_print(const std::string& out, const std::string& text) {
  if (out.empty()) {
    std::cout << text;
  } else {
    write_file_atomic(out, text);
  }
}

AskSettings ask_settings(const SessionArgs& args) {
  AskSettings settings;
  settings.count = parse_integer_option("--count", args.count, kCountBounds);
  if (!args.lease.empty()) settings.lease = parse_positive_option("--lease", args.lease);
  if (!args.out.empty())
    check_output_path("--out", args.out,
                      {{"--db", args.db}, {"--pool", args.pool}, {"--image", args.image.image}});
  return settings;
}

std::pair<int, int> pixel_option(const std::string& text) {
  const std::vector<std::string> items = split_commas(text);
  if (items.size() != 2)
    throw std::invalid_argument("--pixel: expected ROW,COL (two integers), got '" + text + "'");
  constexpr std::int64_t kMax = std::numeric_limits<int>::max();
  return {static_cast<int>(parse_integer_option("--pixel row", items[0], 0, kMax)),
          static_cast<int>(parse_integer_option("--pixel column", items[1], 0, kMax))};
}

void print_tell(const TellResult& result) {
  std::cout << "trial " << result.trial << ": "
            << (result.status == RecordStatus::kRecorded
                    ? "recorded"
                    : "recorded before with the same outcome; nothing changed")
            << "\n";
}

namespace {

// --stride and --roi are checked here already, so that the image half (which may be another
// program, cli_heavy.hpp) is reached only with options that parse.
void check_image_options(const SessionArgs& args) {
  parse_integer_option("--stride", args.image.stride, kStrideBounds);
  if (!args.image.roi_given) return;
  const std::vector<std::string> parts = split_commas(args.image.roi);
  if (parts.size() != 4)
    throw std::invalid_argument("--roi: '" + args.image.roi +
                                "' is not x,y,w,h (four integers, e.g. 10,20,64,48)");
  for (std::size_t i = 0; i < 4; ++i)
    parse_integer_option("--roi", parts[i], i < 2 ? 0 : 1, std::numeric_limits<int>::max());
}

void run_init(const SessionArgs& args) {
  if (args.model.empty() == args.features.empty())
    throw std::invalid_argument("give exactly one of --model M.sbm and --features NAMES");
  SessionOptions options;
  options.criterion = args.criterion.empty() ? options.criterion : args.criterion;
  if (!args.relearn.empty())
    options.relearn_every = parse_integer_option("--relearn", args.relearn, kSessionRelearnBounds);
  if (!args.seed.empty()) options.seed = parse_unsigned_option("--seed", args.seed);
  if (!args.lease.empty()) options.lease_seconds = parse_positive_option("--lease", args.lease);
  try {
    options.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--") + e.what());
  }
  if (!is_postgres_url(args.db)) check_output_path("--db", args.db);
  ModelMetadata metadata;  // the model file's standardisation comes into the session
  const auto create = [&] {
    if (!args.model.empty())
      return Session::create(args.db, load_beta_model(args.model, &metadata), options,
                             metadata.standardization);
    try {
      return Session::create(args.db, split_commas(args.features), options);
    } catch (const std::invalid_argument& e) {  // the names' problems: say which option
      throw std::invalid_argument(std::string("--features: ") + e.what());
    }
  };
  Session session = create();
  const SmoothedBeta& model = session.model();
  std::cout << "created " << session.path() << ": " << count_of(model.dims(), "feature") << " ("
            << join(model.feature_names()) << "), " << count_of(model.size(), "trial")
            << ", criterion " << options.criterion << ", relearning "
            << (options.relearn_every > 0 ? "every " + count_of(options.relearn_every, "trial")
                                          : std::string("never"))
            << ", seed " << options.seed
            << (session.standardization() ? ", with the model's standardisation" : "") << "\n";
}

void run_ask(const SessionArgs& args) {
  if (args.pool.empty() == args.image.image.empty())
    throw std::invalid_argument("give exactly one of --pool FILE and --image IMG");
  if (args.image.image.empty() &&
      (args.image.roi_given || args.image.stride != "1" || !args.image.depth.empty()))
    throw std::invalid_argument("--stride, --roi and --depth need --image");
  const AskSettings settings = ask_settings(args);
  if (!args.image.image.empty()) {
    check_image_options(args);
    return session_ask_image(args);
  }
  Session session = open_session(args, true);
  const RowMatrix pool = read_pool(args.pool, session.model(), args.db);
  if (settings.count > pool.rows())
    throw std::invalid_argument("--count " + args.count + " is more than the " +
                                count_of(pool.rows(), "candidate") + " of " + args.pool);
  // The reservations and the output land together: one transaction, so that an output that
  // cannot be written (a full disk, a folder without permission) leaves nothing reserved. (If
  // the commit itself failed after the output's rename, the output would name trials that do
  // not exist, and telling them would say so.)
  session.exclusive([&] {
    std::ostringstream csv;
    csv << "trial,pool_row,score\n";
    for (const Choice& c : session.ask(pool, settings.count, settings.lease))
      csv << c.trial << "," << c.index << "," << format_number(c.score) << "\n";
    write_or_print(args.out, csv.str());
  });
}

void run_tell(const SessionArgs& args) {
  if (args.image.image.empty() != args.pixel.empty())
    throw std::invalid_argument("--image and --pixel go together");
  if (args.image.image.empty() && !args.image.depth.empty())
    throw std::invalid_argument("--depth needs --image and --pixel");
  const int sources = int{!args.trial.empty()} + int{!args.values.empty()} +
                      int{!args.image.image.empty()};
  if (sources != 1)
    throw std::invalid_argument(
        "give exactly one of --trial ID, --features V1,V2,... and --image IMG --pixel R,C");
  const auto [s, f] = tell_outcome(args);
  if (!args.image.image.empty()) {
    pixel_option(args.pixel);
    return session_tell_pixel(args);
  }
  const TrialId id = args.trial.empty()
                         ? 0
                         : parse_integer_option("--trial", args.trial, 1,
                                                std::numeric_limits<std::int64_t>::max());
  const std::vector<double> x =
      args.values.empty() ? std::vector<double>{} : number_list("--features", args.values);
  Session session = open_session(args, true);
  TellResult result;
  if (args.trial.empty()) {
    const std::vector<std::string>& names = session.model().feature_names();
    if (x.size() != names.size())
      throw std::invalid_argument("--features has " + count_of(static_cast<Index>(x.size()), "value") +
                                  "; the session's model has " +
                                  count_of(static_cast<Index>(names.size()), "feature") + " (" +
                                  join(names) + ")");
    result = session.tell(Eigen::Map<const VectorXd>(x.data(), static_cast<Index>(x.size())), s, f);
  } else {
    result = session.tell(id, s, f);
  }
  print_tell(result);
}

Json status_json(Session& session) {
  const SessionStatus s = session.status();
  Json active = Json::array();
  for (const Index k : s.active) active.push_back(s.features[static_cast<std::size_t>(k)]);
  Json precision = Json::array();
  for (Index k = 0; k < s.precision.size(); ++k) precision.push_back(s.precision(k));
  Json out;
  out["trials"] = s.trials;
  out["successes"] = s.successes;
  out["failures"] = s.failures;
  out["pending"] = s.pending;
  out["features"] = s.features;
  out["precision"] = std::move(precision);
  out["active_features"] = std::move(active);
  out["loss"] = std::isnan(s.loss) ? Json(nullptr) : Json(s.loss);
  out["loss_name"] = s.loss_name;
  out["learned"] = s.learned;
  out["searched_at"] = s.searched_at;
  out["relearn_due"] = s.relearn_due;
  out["criterion"] = s.criterion;
  out["relearn"] = s.relearn_every;
  out["seed"] = s.seed;
  out["lease_seconds"] = s.lease_seconds;
  out["standardized"] = session.standardization().has_value();
  return out;
}

}  // namespace

CLI::App* add_session_command(CLI::App& app, SessionArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "session",
      "A durable ask/tell loop in an SQLite file or on a PostgreSQL server: init, ask, tell, "
      "status, export, model");
  cmd->require_subcommand(1);
  cmd->footer(
      "A session keeps every trial on disk before a command returns, so a run survives a crash "
      "and several processes may share one file. Relearning the precisions happens in ask, when "
      "--relearn trials have arrived since the last search; tell only writes the trial. For a "
      "fleet of robots, --db may be a PostgreSQL URL, postgresql://[USER@]HOST[:PORT]/DATABASE"
      "[?session=NAME] (libpq's URL; the session lives in schema NAME, default smoothbeta): "
      "every command then works on the server, which many machines can share.");
  const SessionOptions defaults;

  args.init = cmd->add_subcommand("init", "Create a session (never overwrites a file)");
  add_db(args.init, args, "session file to create");
  args.init->add_option("--model", args.model, "start from this model: features, prior, precisions and its trials")
      ->type_name("SBM");
  args.init->add_option("--features", args.features,
                        "comma-separated feature names; precisions start at default_precision(d)")
      ->type_name("NAMES");
  args.init->add_option("--criterion", args.criterion, "active-learning criterion (as select's)")
      ->default_str(defaults.criterion)
      ->type_name("NAME");
  args.init
      ->add_option("--relearn", args.relearn,
                   "learn the precisions again after this many new trials (0: never)" +
                       kSessionRelearnBounds.help())
      ->default_str(std::to_string(defaults.relearn_every))
      ->type_name("K");
  args.init->add_option("--seed", args.seed, "seed of the selections and searches")
      ->default_str(std::to_string(defaults.seed))
      ->type_name("S");
  args.init->add_option("--lease", args.lease, "seconds an asked candidate stays reserved")
      ->default_str(format_number(defaults.lease_seconds))
      ->type_name("SECONDS");

  args.ask = cmd->add_subcommand(
      "ask", "Choose and reserve the next trials; prints trial,pool_row,score (trial,row,col,score "
             "for an image)");
  add_db(args.ask, args, "session file");
  CLI::Option* pool =
      args.ask
          ->add_option("--pool", args.pool,
                       "candidates: CSV with the model's feature columns by name, or a 2-D .npy "
                       "whose columns are the features in order")
          ->type_name("FILE");
  args.ask
      ->add_option("--image", args.image.image,
                   "candidates: every --stride-th pixel of this image, described by the "
                   "descriptor bank and standardised as the session says")
      ->type_name("IMG")
      ->excludes(pool);
  args.ask
      ->add_option("--stride", args.image.stride,
                   "with --image: keep every K-th row and column" + kStrideBounds.help())
      ->capture_default_str()
      ->type_name("K");
  args.ask
      ->add_option("--roi", args.image.roi,
                   "with --image: region of interest (default: the whole image)")
      ->type_name("x,y,w,h")
      ->each([&args](const std::string&) { args.image.roi_given = true; });
  args.ask
      ->add_option("--depth", args.image.depth,
                   "with --image: its depth image (float TIFF or .npy), for sessions of "
                   "height: or object: features")
      ->type_name("FILE");
  args.ask->footer(
      "With --image, the features are the descriptor bank's (the session's features must be "
      "bank features: 'smoothbeta features --names'), computed only for the features of "
      "non-zero precision. A session without a standardisation (one begun with --features) "
      "takes it from the first image it is asked about: the mean and sd of each feature over "
      "every pixel of that image, stored with the first reservation. Rows and columns are "
      "full-resolution pixels; the reservation records the image and the pixel.");
  args.ask
      ->add_option("--count", args.count, "candidates to choose and reserve" + kCountBounds.help())
      ->capture_default_str()
      ->type_name("K");
  args.ask->add_option("--lease", args.lease, "seconds the candidates stay reserved")
      ->default_str("the session's")
      ->type_name("SECONDS");
  args.ask->add_option("--out", args.out, "CSV file to write instead of the standard output")
      ->type_name("CSV");

  args.tell = cmd->add_subcommand("tell", "Record an outcome, durable on disk before it returns");
  add_db(args.tell, args, "session file");
  args.tell->add_option("--trial", args.trial, "id printed by ask")->type_name("ID");
  args.tell->add_option("--features", args.values, "a trial made without asking: its features")
      ->type_name("V1,V2,...");
  args.tell
      ->add_option("--image", args.image.image,
                   "a trial made without asking at --pixel of this image: the descriptor bank's "
                   "features there, standardised as the session says")
      ->type_name("IMG");
  args.tell->add_option("--pixel", args.pixel, "with --image: the pixel, row and column")
      ->type_name("R,C");
  args.tell
      ->add_option("--depth", args.image.depth, "with --image: its depth image, as ask's --depth")
      ->type_name("FILE");
  args.tell->add_flag("--success", args.success, "the trial succeeded");
  args.tell->add_flag("--failure", args.failure, "the trial failed");
  args.tell->add_option("--counts", args.counts, "successes and failures of a repeated trial")
      ->type_name("S,F");

  args.status = cmd->add_subcommand("status", "What the session holds, as JSON");
  add_db(args.status, args, "session file");
  args.status->footer(
      "Keys: trials, successes, failures, pending (reservations not told whose lease has not run "
      "out), features, precision, active_features, loss (leave-one-out at the precisions, null "
      "below 2 trials), loss_name, learned, searched_at, relearn_due, criterion, relearn, seed, "
      "lease_seconds, standardized.");

  args.export_ = cmd->add_subcommand("export", "The trials as the CSV that fit reads");
  add_db(args.export_, args, "session file");
  args.export_->add_option("--out", args.out, "CSV file to write")->required()->type_name("CSV");

  args.model_cmd = cmd->add_subcommand("model", "The session's model as a model file");
  add_db(args.model_cmd, args, "session file");
  args.model_cmd->add_option("--out", args.out, "model file to write")->required()->type_name("SBM");
  return cmd;
}

void run_session(const SessionArgs& args) {
  if (args.init->parsed()) return run_init(args);
  if (args.ask->parsed()) return run_ask(args);
  if (args.tell->parsed()) return run_tell(args);
  if (args.status->parsed()) {
    Session session = open_session(args, false);
    std::cout << status_json(session).dump(2, ' ', false, Json::error_handler_t::replace) << "\n";
    return;
  }
  check_output_path("--out", args.out, {{"--db", args.db}});
  Session session = open_session(args, false);
  if (args.export_->parsed()) {
    session.export_trials(args.out);
    std::cout << "wrote " << count_of(session.model().size(), "trial") << " to " << args.out << "\n";
    return;
  }
  save_model(args.out, session.model(), session.metadata());
  std::cout << "saved " << args.out << ": " << count_of(session.model().size(), "trial") << ", "
            << count_of(session.model().dims(), "feature") << "\n";
}

}  // namespace smoothbeta::cli
