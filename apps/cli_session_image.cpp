// smoothbeta session ask --image and tell --image --pixel (cli_heavy.hpp): the session's verbs
// on images, which need OpenCV and the descriptor bank; cli_session.cpp checks their options
// and calls them.
//
// The work is vision/image_session.hpp's; here are the options, the messages and the output.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>
#include <stdexcept>

#include "cli_heavy.hpp"
#include "cli_image.hpp"
#include "cli_session.hpp"
#include "smoothbeta/error.hpp"
#include "smoothbeta/vision/filter_bank.hpp"
#include "smoothbeta/vision/image_session.hpp"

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
  // The image first: smoothbeta-image hands over to smoothbeta-full an image it cannot read
  // (cli_image.hpp), which must happen before the session is opened.
  const cv::Mat image = read_image(path);
  const cv::Mat depth =
      args.image.depth.empty() ? cv::Mat() : read_depth_image(args.image.depth, image, "--depth");
  if (args.image.roi_given) check_roi(options.bank.roi, args.image.roi, image, path);
  Session session = open_session(args, true);
  const std::vector<std::string> names = session.model().feature_names();
  check_bank_features(names, session.path());

  const cv::Rect roi =
      options.bank.roi.area() > 0 ? options.bank.roi : cv::Rect(0, 0, image.cols, image.rows);
  const int stride = options.bank.stride;
  const Index candidates = static_cast<Index>((roi.height + stride - 1) / stride) *
                           ((roi.width + stride - 1) / stride);
  if (settings.count > candidates)
    throw std::invalid_argument("--count " + args.count + " is more than the " +
                                count_of(candidates, "candidate") + " of " + path +
                                " at stride " + args.image.stride);
  // As session ask --pool: the reservations and the output in one transaction.
  session.store().exclusive([&] {
    const std::vector<vision::ImageChoice> chosen = on_image(path, [&] {
      return vision::ask_image(
          session, image, options, settings.count, settings.lease,
          [&](vision::Pixel p) { return where_json(path, p); }, nullptr, depth);
    });
    std::ostringstream csv;
    csv << "trial,row,col,score\n";
    for (const vision::ImageChoice& c : chosen)
      csv << c.trial << "," << c.pixel.row << "," << c.pixel.col << "," << format_number(c.score)
          << "\n";
    write_or_print(args.out, csv.str());
  });
}

void session_tell_pixel(const SessionArgs& args) {
  const auto counts = tell_outcome(args);
  const auto [row, col] = pixel_option(args.pixel);
  const std::string& path = args.image.image;
  const cv::Mat image = read_image(path);  // first, as in session_ask_image
  const cv::Mat depth =
      args.image.depth.empty() ? cv::Mat() : read_depth_image(args.image.depth, image, "--depth");
  Session session = open_session(args, true);
  const std::vector<std::string> names = session.model().feature_names();
  check_bank_features(names, session.path());
  const std::optional<Standardization> standardization = session.standardization();
  if (!standardization)
    throw std::invalid_argument(
        "the session " + session.path() +
        " has no standardisation yet, so the features at a pixel cannot be scaled: ask about an "
        "image first ('session ask --image' takes it from the first image), or begin the "
        "session from a model file that carries one ('session init --model')");
  if (row >= image.rows || col >= image.cols)
    throw std::invalid_argument("--pixel " + args.pixel + " is outside " + path + " (" +
                                std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                                " pixels, rows 0.." + std::to_string(image.rows - 1) +
                                ", columns 0.." + std::to_string(image.cols - 1) + ")");
  const vision::Pixel pixel{row, col};
  print_tell(on_image(path, [&] {
    // (Copies: a lambda may not capture a structured binding before C++20, as clang enforces.)
    return vision::tell_pixel(session, image, pixel, counts.first, counts.second,
                              where_json(path, pixel), depth);
  }));
}

}  // namespace smoothbeta::cli
