#include "experiment.hpp"

#include <sys/wait.h>

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <ostream>
#include <stdexcept>

#include "smoothbeta/atomic_file.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/interrupt.hpp"

namespace smoothbeta::experiments {

void ExperimentOptions::validate() const {
  if (runs < 0) throw std::invalid_argument("--runs must be >= 1, got " + std::to_string(runs));
  if (queries < 0)
    throw std::invalid_argument("--queries must be >= 1, got " + std::to_string(queries));
  if (out_dir.empty()) throw std::invalid_argument("--out: empty folder name");
}

Table::Table(std::vector<std::string> header) : header_(std::move(header)) {}

Table& Table::text(const std::string& cell) {
  body_ << (cells_ == 0 ? "" : ",");
  if (cell.find_first_of(",\"\n\r") == std::string::npos) {
    body_ << cell;
  } else {  // RFC 4180 quoting (a folder name with a comma): quotes doubled inside quotes
    body_ << '"';
    for (const char c : cell) body_ << (c == '"' ? "\"\"" : std::string(1, c));
    body_ << '"';
  }
  ++cells_;
  return *this;
}

Table& Table::number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return text(std::string(buffer, result.ptr));
}

Table& Table::integer(long long value) { return text(std::to_string(value)); }

void Table::end_row() {
  if (cells_ != header_.size())
    throw std::logic_error("Table: a row of " + std::to_string(cells_) + " cells under " +
                           std::to_string(header_.size()) + " columns");
  body_ << '\n';
  cells_ = 0;
  ++rows_;
}

void Table::write(const std::string& path) const {
  std::string contents;
  for (std::size_t i = 0; i < header_.size(); ++i) contents += (i ? "," : "") + header_[i];
  contents += '\n';
  contents += body_.str();
  write_file_atomic(path, contents);
}

double mean_of(const std::vector<double>& values) {
  double sum = 0.0;
  for (const double x : values) sum += x;
  return sum / static_cast<double>(values.size());
}

double sd_of(const std::vector<double>& values) {
  if (values.size() < 2) return 0.0;
  const double m = mean_of(values);
  double sum = 0.0;
  for (const double x : values) sum += (x - m) * (x - m);
  return std::sqrt(sum / static_cast<double>(values.size() - 1));
}

void make_output_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir))
    throw FileError(dir, "cannot create the output folder" + (ec ? ": " + ec.message() : ""));
}

namespace {

// <folder of the running program>/SMOOTHBETA_PLOT_RELDIR: <prefix>/bin/smoothbeta finds
// <prefix>/share/smoothbeta/plots, and a program of the build tree (build/bin) the copy CMake
// puts in build/share/smoothbeta/plots. Empty if the program's path cannot be read.
std::filesystem::path plot_dir_beside_program() {
  std::error_code ec;
  const std::filesystem::path program = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec || program.empty()) return {};
  return (program.parent_path() / SMOOTHBETA_PLOT_RELDIR).lexically_normal();
}

}  // namespace

std::string plot_script(const std::string& script) {
  const char* env = std::getenv("SMOOTHBETA_PLOT_DIR");
  const std::filesystem::path plots = env && *env ? env : plot_dir_beside_program();
  const std::filesystem::path path = plots / script;
  if (plots.empty() || !std::filesystem::is_regular_file(path))
    throw std::runtime_error("plotting script " + path.string() +
                             " not found (it is installed in share/smoothbeta/plots beside "
                             "bin/smoothbeta; set SMOOTHBETA_PLOT_DIR to a folder of the "
                             "experiments/plots scripts, or use --no-plots)");
  return path.string();
}

void draw_figures(const std::string& script, const std::string& dir) {
  const std::filesystem::path path = plot_script(script);
  // Quoted for the shell: paths with spaces or quotes must not break the command.
  const auto quote = [](const std::string& s) {
    std::string q = "'";
    for (const char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
  };
  const std::string command =
      "MPLBACKEND=Agg /usr/bin/python3 " + quote(path.string()) + " " + quote(dir) + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw std::runtime_error("cannot start /usr/bin/python3 for " + path.string());
  std::string output;
  std::array<char, 4096> buffer;
  while (std::size_t got = std::fread(buffer.data(), 1, buffer.size(), pipe))
    output.append(buffer.data(), got);
  const int status = pclose(pipe);
  if (status != 0) {
    // The last lines of a Python traceback say what went wrong.
    const std::size_t keep = output.size() > 600 ? output.size() - 600 : 0;
    std::string tail = output.substr(keep);
    for (char& c : tail)
      if (c == '\n') c = ' ';
    throw std::runtime_error("drawing the figures with " + path.string() + " failed (status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : status) +
                             "; is python3-matplotlib installed? scripts/install-deps.sh): " +
                             tail + " The CSV files are in " + dir);
  }
}

void report(const ExperimentOptions& options, const std::string& line) {
  if (options.progress) *options.progress << line << std::endl;
  throw_if_interrupted();  // between steps (interrupt.hpp): a caller's Ctrl-C ends the run here
}

std::vector<std::string> experiment_names() {
  return {"sine",           "controller",    "grasp-active", "grasp-single",
          "grasp-transfer", "grasp-ceiling", "cornell"};
}

}  // namespace smoothbeta::experiments
