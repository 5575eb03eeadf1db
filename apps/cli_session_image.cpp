// smoothbeta session ask --image and tell --image --pixel (cli_heavy.hpp): the session's verbs
// on images, which need OpenCV and the descriptor bank; cli_session.cpp checks their options
// and calls them.
//
// The session's features must be descriptor-bank features. Their standardisation is the
// session's (session.hpp); a session without one takes it from the first image an ask sees
// (every pixel of that image, as `features --fit-standardize` and `fit --pixels` compute it),
// stored in the same transaction as that ask's reservations.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>

#include "cli_heavy.hpp"
#include "cli_image.hpp"
#include "cli_session.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/vision/feature_scaler.hpp"
#include "smoothbeta/vision/filter_bank.hpp"
#include "smoothbeta/vision/image_pool.hpp"

namespace smoothbeta::cli {
namespace {

// The session's features as the bank's; otherwise say which are not and where to look.
void check_bank_features(const std::vector<std::string>& names, const std::string& db) {
  vision::FilterBankOptions options;
  options.features = names;
  try {
    const vision::FilterBank bank(options);
  } catch (const std::invalid_argument& e) {
    throw FileError(db, std::string("the session's features are not all descriptor-bank "
                                    "features ('smoothbeta features --names' lists them): ") +
                            e.what());
  }
}

template <typename F>
auto on_image(const std::string& path, F&& body) {
  try {
    return body();
  } catch (const cv::Exception& e) {
    throw std::runtime_error(opencv_message(e, path));
  }
}

// The mean and sd of each of the session's features over every pixel of the image.
Standardization fit_on(const cv::Mat& image, const std::vector<std::string>& names) {
  vision::FilterBankOptions options;
  options.features = names;
  const cv::Mat responses = vision::FilterBank(options).compute(image);
  return vision::FeatureScaler::fit(responses, names).standardization(names);
}

// Every feature of the session at one pixel, standardised: a pool of the one-pixel region with
// every feature active. The bank's region samples the whole image's responses, and the pool
// scales them with the same float arithmetic as its columns, so the features agree bit for bit
// with the pool's columns that an ask chose from (and with `features --standardize`).
VectorXd pixel_features(const cv::Mat& image, const std::vector<std::string>& names,
                        const Standardization& standardization, vision::Pixel pixel) {
  vision::ImagePoolOptions options;
  options.bank.roi = cv::Rect(pixel.col, pixel.row, 1, 1);
  const vision::ImagePool pool(names, VectorXd::Ones(static_cast<Index>(names.size())),
                               standardization, options);
  return pool.compute(image).features.row(0).transpose();
}

// Where a trial was made, for the reservation or the log: the image as given and the pixel.
std::string where_json(const std::string& image, vision::Pixel pixel) {
  nlohmann::ordered_json where;
  where["image"] = image;
  where["row"] = pixel.row;
  where["col"] = pixel.col;
  return where.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

void session_ask_image(const SessionArgs& args) {
  const AskSettings settings = ask_settings(args);
  const vision::ImagePoolOptions options = image_pool_options(args.image);
  const std::string& path = args.image.image;
  Session session = open_session(args, true);
  const std::vector<std::string> names = session.model().feature_names();
  check_bank_features(names, args.db);
  const cv::Mat image = read_image(path);
  if (args.image.roi_given) check_roi(options.bank.roi, args.image.roi, image, path);

  vision::PixelPool pool;
  Standardization standardization;
  // Runs under the session's lock, after a due relearning: the pool holds the features that
  // are active now.
  const auto build = [&](const SmoothedBeta& model) -> const RowMatrix& {
    std::optional<Standardization> stored = session.standardization();
    if (!stored) {
      stored = on_image(path, [&] { return fit_on(image, names); });
      session.set_standardization(*stored);
    }
    standardization = *stored;
    on_image(path, [&] {
      vision::ImagePool(model, standardization, options).compute(image, pool);
      return 0;
    });
    if (settings.count > pool.size())
      throw std::invalid_argument("--count " + args.count + " is more than the " +
                                  count_of(pool.size(), "candidate") + " of " + path +
                                  " at stride " + args.image.stride);
    return pool.features;
  };
  AskHooks hooks;
  hooks.where = [&](Index i) { return where_json(path, pool.pixel(i)); };
  hooks.features = [&](Index i) {
    return on_image(path, [&] { return pixel_features(image, names, standardization, pool.pixel(i)); });
  };
  const std::vector<Choice> chosen =
      session.ask_built_pool(build, settings.count, settings.lease, hooks);
  std::ostringstream csv;
  csv << "trial,row,col,score\n";
  for (const Choice& c : chosen) {
    const vision::Pixel p = pool.pixel(c.index);
    csv << c.trial << "," << p.row << "," << p.col << "," << format_number(c.score) << "\n";
  }
  write_or_print(args.out, csv.str());
}

void session_tell_pixel(const SessionArgs& args) {
  const auto [successes, failures] = tell_outcome(args);
  const auto [row, col] = pixel_option(args.pixel);
  const std::string& path = args.image.image;
  Session session = open_session(args, true);
  const std::vector<std::string> names = session.model().feature_names();
  check_bank_features(names, args.db);
  const std::optional<Standardization> standardization = session.standardization();
  if (!standardization)
    throw std::invalid_argument(
        "the session " + args.db +
        " has no standardisation yet, so the features at a pixel cannot be scaled: ask about an "
        "image first ('session ask --image' takes it from the first image), or begin the "
        "session from a model file that carries one ('session init --model')");
  const cv::Mat image = read_image(path);
  if (row >= image.rows || col >= image.cols)
    throw std::invalid_argument("--pixel " + args.pixel + " is outside " + path + " (" +
                                std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                                " pixels, rows 0.." + std::to_string(image.rows - 1) +
                                ", columns 0.." + std::to_string(image.cols - 1) + ")");
  const vision::Pixel pixel{row, col};
  const VectorXd x =
      on_image(path, [&] { return pixel_features(image, names, *standardization, pixel); });
  print_tell(session.tell(x, successes, failures, where_json(path, pixel)));
}

}  // namespace smoothbeta::cli
