// smoothbeta: the command-line tool. Parses the command line, runs the chosen subcommand and
// turns every failure into one line "smoothbeta: error: ..." on stderr and exit status 2.
//
// Compiled three times (cli_heavy.hpp): as smoothbeta-full with every subcommand, and with
// SMOOTHBETA_LIGHT as smoothbeta and smoothbeta-image, which have the same subcommands (fit,
// predict, info, score, select, session) and hand every other command line (help, features,
// render, try, experiment) over to smoothbeta-full; smoothbeta also hands the image parts of
// its subcommands to smoothbeta-image (apps/cli_light.cpp).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "smoothbeta/error.hpp"
#ifdef SMOOTHBETA_MPI
#include <optional>

#include "mpi_group.hpp"
#endif
#ifdef SMOOTHBETA_LIGHT
#include <cstring>

#include "full_binary.hpp"
#else
#include "cli_render.hpp"
#endif

namespace {

constexpr int kErrorStatus = 2;

#ifdef SMOOTHBETA_MPI
smoothbeta::cli::MpiRun* mpi_run = nullptr;  // set while main runs under mpirun
#endif

// One line whatever the message holds (a file's bytes quoted in it, a name with a line break).
int report_error(const std::string& message) {
  std::cerr << "smoothbeta: error: " << smoothbeta::printable(message) << std::endl;
#ifdef SMOOTHBETA_MPI
  // A session's ask waits on every rank: one that fails alone ends them all (MpiRun).
  if (mpi_run != nullptr) mpi_run->after_error(smoothbeta::printable(message), kErrorStatus);
#endif
  return kErrorStatus;
}

// CLI11's messages say what is wrong but not in which subcommand, nor where to look.
std::string usage_message(const CLI::App& app, const CLI::ParseError& error, int argc,
                          char** argv) {
  // Without a subcommand CLI11 only says one is required, even when the user mistyped one:
  // name the word that is not one (argv[at]), and the choices.
  const auto missing_subcommand = [&](const CLI::App& parent, const std::string& prefix, int at) {
    std::vector<std::string> names;
    for (const CLI::App* sub : parent.get_subcommands([](const CLI::App*) { return true; }))
      names.push_back(sub->get_name());
    const std::string help =
        "(see 'smoothbeta " + prefix + (prefix.empty() ? "" : " ") + "--help')";
    const std::string word = argv[at];
    const std::string where = prefix.empty() ? "" : prefix + ": ";
    if (word[0] == '-')
      return where + "'" + word + "' comes before any subcommand: choose one of " +
             smoothbeta::cli::join(names) + " first " + help;
    return where + "unknown subcommand '" + word + "': choose one of " +
           smoothbeta::cli::join(names) + " " + help;
  };
  const std::vector<CLI::App*> chosen = app.get_subcommands();
  if (!chosen.empty()) {
    const CLI::App& sub = *chosen.front();
    const std::string name = sub.get_name();
    if (sub.get_require_subcommand_min() > 0 && sub.get_subcommands().empty() && argc > 2)
      return missing_subcommand(sub, name, 2);
    return name + ": " + error.what() + " (see 'smoothbeta " + name + " --help')";
  }
  if (argc > 1) return missing_subcommand(app, "", 1);
  return std::string(error.what()) + " (see 'smoothbeta --help')";
}

#ifdef SMOOTHBETA_LIGHT
// Whether the light program runs this command line itself: a subcommand it has, or --version.
// Everything else (the full help, the other subcommands, a mistyped name) is smoothbeta-full's.
bool runs_here(int argc, char** argv) {
  if (argc < 2) return false;
  for (const char* name : {"fit", "predict", "info", "score", "select", "session", "--version"})
    if (std::strcmp(argv[1], name) == 0) return true;
  return false;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  namespace cli = smoothbeta::cli;
#ifdef SMOOTHBETA_MPI
  // smoothbeta-mpi: fit, predict and session ask split across the ranks of mpirun
  // (apps/mpi_group.hpp).
  cli::MpiRun mpi(argc, argv);
  try {
    mpi.prepare(argc, argv);
  } catch (const std::exception& e) {
    // Every rank fails alike (the same command line): one says so.
    if (mpi.rank() == 0) report_error(e.what());
    return kErrorStatus;
  }
  mpi_run = &mpi;
#endif
#ifdef SMOOTHBETA_LIGHT
  cli::save_command_line(argc, argv);
#ifdef SMOOTHBETA_MPI_HANDOVER
  // Started by mpirun with more than one process: smoothbeta-mpi splits the work, where each
  // of these would otherwise do all of it and write the same outputs.
  if (cli::launcher_size() > 1) {
    try {
      cli::run_mpi_binary();
    } catch (const std::exception& e) {
      return report_error(e.what());
    }
  }
#endif
  if (!runs_here(argc, argv)) {
    try {
      cli::run_full_binary();
    } catch (const std::exception& e) {
      return report_error(e.what());
    }
  }
#endif
  CLI::App app{
      "smoothbeta: success probabilities from few trials with smoothed Beta distributions "
      "(Montesano & Lopes 2012)",
      "smoothbeta"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "smoothbeta " SMOOTHBETA_VERSION);
  app.footer("Run 'smoothbeta <subcommand> --help' for the options of each subcommand.");

  cli::FitArgs fit_args;
  cli::PredictArgs predict_args;
  cli::InfoArgs info_args;
#ifndef SMOOTHBETA_LIGHT
  cli::FeaturesArgs features_args;
  cli::ExperimentArgs experiment_args;
  cli::RenderArgs render_args;
  cli::TryArgs try_args;
#endif
  cli::ScoreArgs score_args;
  cli::SelectArgs select_args;
  cli::SessionArgs session_args;
  CLI::App* fit = cli::add_fit_command(app, fit_args);
  CLI::App* predict = cli::add_predict_command(app, predict_args);
  CLI::App* info = cli::add_info_command(app, info_args);
#ifndef SMOOTHBETA_LIGHT
  CLI::App* features = cli::add_features_command(app, features_args);
#endif
  CLI::App* score = cli::add_score_command(app, score_args);
  CLI::App* select = cli::add_select_command(app, select_args);
#ifndef SMOOTHBETA_LIGHT
  CLI::App* experiment = cli::add_experiment_command(app, experiment_args);
  CLI::App* render = cli::add_render_command(app, render_args);
  CLI::App* try_cmd = cli::add_try_command(app, try_args);
#endif
  CLI::App* session = cli::add_session_command(app, session_args);

  // Every command that runs (the leaves: `session ask`, not `session`) takes the input limits.
  cli::LimitArgs limit_args;
  const auto all = [](const CLI::App*) { return true; };
  std::vector<CLI::App*> open{&app};
  while (!open.empty()) {
    CLI::App* command = open.back();
    open.pop_back();
    const std::vector<CLI::App*> children = command->get_subcommands(all);
    if (children.empty() && command != &app) cli::add_shared_options(command, limit_args);
    open.insert(open.end(), children.begin(), children.end());
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version arrive as "errors" with a success status.
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    return report_error(usage_message(app, e, argc, argv));
  }

  try {
    cli::apply_limits(limit_args);
    if (fit->parsed()) cli::run_fit(fit_args);
    if (predict->parsed()) cli::run_predict(predict_args);
    if (info->parsed()) cli::run_info(info_args);
#ifndef SMOOTHBETA_LIGHT
    if (features->parsed()) cli::run_features(features_args);
#endif
    if (score->parsed()) cli::run_score(score_args);
    if (select->parsed()) cli::run_select(select_args);
#ifndef SMOOTHBETA_LIGHT
    if (experiment->parsed()) cli::run_experiment(experiment_args);
    if (render && render->parsed()) cli::run_render(render_args);
    if (try_cmd && try_cmd->parsed()) cli::run_try(try_args);
#endif
    if (session->parsed()) cli::run_session(session_args);
  } catch (const std::bad_alloc&) {
    return report_error(
        "out of memory: the input needs more memory than this machine has (the input limits, "
        "--max-input-bytes, --max-pixels and --max-image-memory, can refuse it sooner)");
  } catch (const std::exception& e) {
    return report_error(e.what());
  } catch (...) {
    return report_error("unexpected failure");
  }
  std::cout.flush();
  if (!std::cout) return report_error("cannot write to the standard output");
  return 0;
}
