#include "cli_common.hpp"

#include <sys/stat.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <string_view>
#include <system_error>

#include "smoothbeta/error.hpp"
#include "smoothbeta/limits.hpp"

namespace smoothbeta::cli {
namespace {

std::string quoted(const std::string& text) { return "'" + text + "'"; }

}  // namespace

double parse_double_option(const std::string& option, const std::string& text) {
  double value = 0.0;
  if (!parse_number(text, value))
    throw std::invalid_argument(option + ": " + quoted(text) + " is not a number");
  if (!std::isfinite(value))
    throw std::invalid_argument(option + ": " + quoted(text) + " is not a finite number");
  return value;
}

double parse_positive_option(const std::string& option, const std::string& text) {
  const double value = parse_double_option(option, text);
  if (!(value > 0.0)) throw std::invalid_argument(option + " must be > 0, got " + text);
  return value;
}

double parse_min_strength(const std::string& text, PriorMode prior) {
  if (prior != PriorMode::kAdaptive)
    throw std::invalid_argument("--min-strength bounds the adaptive prior: add --prior adaptive");
  const double value = parse_positive_option("--min-strength", text);
  const double upper = BandwidthOptions{}.prior_upper;
  if (value > upper)
    throw std::invalid_argument("--min-strength must be at most " + std::to_string(upper) +
                                ", the largest strength");
  return value;
}

std::int64_t parse_integer_option(const std::string& option, const std::string& text,
                                  std::int64_t min, std::int64_t max) {
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec == std::errc::result_out_of_range)
    throw std::invalid_argument(option + ": " + quoted(text) + " is out of range");
  if (text.empty() || result.ec != std::errc() || result.ptr != end)
    throw std::invalid_argument(option + ": " + quoted(text) + " is not an integer");
  if (value < min || value > max)
    throw std::invalid_argument(option + " must be in [" + std::to_string(min) + ", " +
                                std::to_string(max) + "], got " + text);
  return value;
}

std::string Bounds::help() const {
  return " (from " + std::to_string(min) + " to " + std::to_string(max) + ")";
}

std::int64_t parse_integer_option(const std::string& option, const std::string& text,
                                  Bounds bounds) {
  return parse_integer_option(option, text, bounds.min, bounds.max);
}

std::uint64_t parse_unsigned_option(const std::string& option, const std::string& text) {
  std::uint64_t value = 0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec == std::errc::result_out_of_range)
    throw std::invalid_argument(option + ": " + quoted(text) + " is out of range");
  if (text.empty() || result.ec != std::errc() || result.ptr != end)
    throw std::invalid_argument(option + ": " + quoted(text) + " is not a non-negative integer");
  return value;
}

void add_shared_options(CLI::App* command, LimitArgs& args) {
  const std::string footer = command->get_footer();
  command->footer(footer + (footer.empty() ? "" : "\n\n") +
                  "Outputs are written whole or not at all: to a temporary file beside them, "
                  "renamed over the old file at the end. A symbolic link is written through "
                  "(the file it names is replaced, the link stays); a device or pipe "
                  "(/dev/stdout, /dev/null) is written in place; an output that is one of the "
                  "inputs is refused.");
  const InputLimits defaults;
  const auto limit = [&](const char* name, std::string& value, const char* help,
                         const std::string& type) {
    command->add_option(name, value, help)->type_name(type)->group("Input limits");
  };
  limit("--max-input-bytes", args.max_input_bytes,
        "refuse an input file (CSV, .npy, model, views.json) larger than this; a pipe or device "
        "is read up to it",
        "BYTES=" + std::to_string(defaults.max_file_bytes));
  limit("--max-pixels", args.max_pixels,
        "refuse an image whose header declares more pixels (width x height), before decoding it",
        "N=" + std::to_string(defaults.max_image_pixels));
  limit("--max-image-memory", args.max_image_bytes,
        "refuse an image whose features (the filter bank's responses and planes, or the pool's "
        "matrix) would take more memory than this",
        "BYTES=" + std::to_string(defaults.max_image_bytes));
}

void apply_limits(const LimitArgs& args) {
  InputLimits limits;
  const auto value = [](const char* option, const std::string& text, std::uint64_t& out) {
    if (text.empty()) return;
    out = parse_unsigned_option(option, text);
    if (out == 0) throw std::invalid_argument(std::string(option) + " must be > 0");
  };
  value("--max-input-bytes", args.max_input_bytes, limits.max_file_bytes);
  value("--max-pixels", args.max_pixels, limits.max_image_pixels);
  value("--max-image-memory", args.max_image_bytes, limits.max_image_bytes);
  set_input_limits(limits);
}

VectorXd parse_precision_list(const std::string& option, const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const std::string which = option + " value " + std::to_string(values.size() + 1);
    const double value = parse_double_option(which, item);
    if (value < 0.0)
      throw std::invalid_argument(which + " is " + item + ": precisions must be >= 0");
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return Eigen::Map<const VectorXd>(values.data(), static_cast<Index>(values.size()));
}

void check_output_path(const std::string& option, const std::string& path,
                       const std::vector<NamedPath>& inputs) {
  namespace fs = std::filesystem;
  if (path.empty()) throw std::invalid_argument(option + ": empty file name");
  // One look at what is there now (following links), for every check below.
  struct stat out {};
  const bool exists = ::stat(path.c_str(), &out) == 0;
  if (exists && S_ISDIR(out.st_mode))
    throw std::invalid_argument(option + ": " + quoted(path) + " is a folder, not a file");
  // Refused before any work, as write_file_atomic would refuse them after it: an output is
  // written in place only if it is a character device (/dev/null) or a pipe.
  if (exists && (S_ISBLK(out.st_mode) || S_ISSOCK(out.st_mode)))
    throw std::invalid_argument(option + ": " + quoted(path) + " is a " +
                                (S_ISBLK(out.st_mode) ? "block device" : "socket") +
                                ", not a file");
  std::error_code ec;
  const fs::path folder = fs::path(path).parent_path();
  if (!folder.empty() && !fs::is_directory(folder, ec))
    throw std::invalid_argument(option + ": folder " + quoted(folder.string()) + " of " +
                                quoted(path) + " does not exist");
  if (!exists || !S_ISREG(out.st_mode)) return;  // a new file, a device or a pipe
  for (const NamedPath& input : inputs) {
    struct stat in {};
    if (input.path.empty() || ::stat(input.path.c_str(), &in) != 0) continue;
    if (in.st_dev == out.st_dev && in.st_ino == out.st_ino)
      throw std::invalid_argument(option + ": " + quoted(path) + " is the same file as " +
                                  input.option + " " + quoted(input.path) +
                                  ", which writing it would overwrite; choose another output");
  }
}

void check_distinct_outputs(const NamedPath& a, const NamedPath& b) {
  namespace fs = std::filesystem;
  if (a.path.empty() || b.path.empty()) return;
  std::error_code ec_a, ec_b;
  const fs::path pa = fs::weakly_canonical(a.path, ec_a), pb = fs::weakly_canonical(b.path, ec_b);
  if ((!ec_a && !ec_b && pa == pb) || a.path == b.path)
    throw std::invalid_argument(std::string(a.option) + " " + quoted(a.path) + " and " + b.option +
                                " " + quoted(b.path) +
                                " are the same file, and each needs its own");
}

Index require_column(const CsvTable& table, const std::string& name, const std::string& hint) {
  const Index column = table.column(name);
  if (column < 0)
    throw FileError(table.path, "no column named " + quoted(name) + hint +
                                    "; the columns are: " + join(table.header));
  return column;
}

RowMatrix model_queries(const CsvTable& table, const SmoothedBeta& model,
                        const std::string& model_path) {
  const std::vector<std::string>& names = model.feature_names();
  const std::string hint =
      ", a feature of the model " + model_path + " (its features are: " + join(names) + ")";
  RowMatrix queries(table.values.rows(), model.dims());
  for (Index k = 0; k < model.dims(); ++k) {
    const Index column = require_column(table, names[static_cast<std::size_t>(k)], hint);
    // (A column of a matrix without rows offsets its null data pointer: UB, so none is taken.)
    if (queries.rows() > 0) queries.col(k) = table.values.col(column);
  }
  return queries;
}

std::string format_number(double value) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string count_of(Index count, const std::string& noun) {
  return std::to_string(count) + " " + noun + (count == 1 ? "" : "s");
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += separator;
    out += items[i];
  }
  return out;
}

}  // namespace smoothbeta::cli
