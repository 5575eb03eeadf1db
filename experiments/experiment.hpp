// The paper's experiments (Sec. 6), run by `smoothbeta experiment NAME`: what every experiment
// shares. Each one is seeded, writes its numbers as CSV files into one folder and draws its
// figures from those files with a plotting script (experiments/plots/NAME.py, matplotlib), so
// that a figure can always be redrawn, or checked, from the numbers beside it.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <sstream>
#include <string>
#include <vector>

#include "smoothbeta/kernel.hpp"

namespace smoothbeta::experiments {

struct ExperimentOptions {
  int runs = 0;            // independent repetitions; 0: the experiment's default
  int queries = 0;         // actively chosen trials per run; 0: the experiment's default
  std::uint64_t seed = 1;  // every random choice of the experiment derives from it
  std::string out_dir;     // created if missing; its CSV and PNG files are replaced
  bool plots = true;       // draw the PNG figures after writing the CSV files
  std::ostream* progress = nullptr;  // one line per finished step (stderr on the command line)

  void validate() const;  // std::invalid_argument naming the bad option
};

// A CSV file built in memory and written atomically: a header, then rows whose cells are text
// (criterion names, quoted as RFC 4180 says where needed) or numbers (shortest round-trip form).
class Table {
 public:
  explicit Table(std::vector<std::string> header);
  Table& text(const std::string& cell);
  Table& number(double value);
  Table& integer(long long value);
  void end_row();  // std::logic_error if the row does not have one cell per column
  Index rows() const noexcept { return rows_; }
  void write(const std::string& path) const;

 private:
  std::vector<std::string> header_;
  std::ostringstream body_;
  std::size_t cells_ = 0;
  Index rows_ = 0;
};

// The mean and the sample standard deviation (0 for fewer than 2 values) of runs' results.
double mean_of(const std::vector<double>& values);
double sd_of(const std::vector<double>& values);

// Creates `dir` (and its parents) if needed; FileError if it cannot.
void make_output_dir(const std::string& dir);

// The path of a plotting script: in SMOOTHBETA_PLOT_DIR from the environment, else in the
// folder installed beside the running program (<prefix>/share/smoothbeta/plots for
// <prefix>/bin/smoothbeta; in the build tree, build/share/smoothbeta/plots for build/bin), so
// an installed smoothbeta draws without its checkout. std::runtime_error if it is not there,
// so that an experiment can fail before its work rather than after.
std::string plot_script(const std::string& script);
// Runs `/usr/bin/python3 <plot_script(script)> <dir>`. std::runtime_error with the script's last
// output lines if it fails; the CSV files are left in place.
void draw_figures(const std::string& script, const std::string& dir);

// Writes `line` and a newline to options.progress, if set, and flushes it.
void report(const ExperimentOptions& options, const std::string& line);

// The experiments by name: "sine", "controller", "grasp-active".
std::vector<std::string> experiment_names();

}  // namespace smoothbeta::experiments
