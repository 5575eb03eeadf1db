// smoothbeta try: one simulated grasp at a pixel of a view that `render` wrote, the outcome as
// JSON on standard output. The robot's side of a loop driven by `session ask` and `session
// tell` when the robot is the simulated hand (examples/robot_loop.sh).
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "cli_common.hpp"
#include "cli_render.hpp"
#include "smoothbeta/error.hpp"
#ifdef SMOOTHBETA_HAVE_SIM
#include "smoothbeta/sim/view_trial.hpp"
#endif

namespace smoothbeta::cli {

#ifndef SMOOTHBETA_HAVE_SIM

CLI::App* add_try_command(CLI::App&, TryArgs&) { return nullptr; }
void run_try(const TryArgs&) {}

#else

CLI::App* add_try_command(CLI::App& app, TryArgs& args) {
  CLI::App* cmd =
      app.add_subcommand("try", "One simulated grasp at a pixel of a rendered view (MuJoCo)");
  cmd->footer(
      "The pixel's 3-D point (the view's depth and camera, as `render` writes them) is the "
      "target of the simulated hand, in a world of the view's object. Prints "
      "{\"success\": true|false, ...} as JSON; the exit status is 0 for either outcome, 2 for bad "
      "input. The same seed gives the same outcome (it seeds the hand's positioning error).");
  cmd->add_option("--views", args.views, "a view folder written by render (docs/DATASET.md)")
      ->required()
      ->type_name("DIR");
  cmd->add_option("--view", args.view, "the view: its position in views.json (render's view<V>)")
      ->required()
      ->type_name("V");
  cmd->add_option("--pixel", args.pixel, "the pixel, row and column at full resolution")
      ->required()
      ->type_name("R,C");
  cmd->add_option("--object", args.object,
                  "the object to grasp (a name from 'render --list' or an MJCF file); default: "
                  "the one the view was rendered from")
      ->type_name("NAME|FILE");
  cmd->add_option("--seed", args.seed, "seed of the trial")->capture_default_str()->type_name("S");
  return cmd;
}

namespace {

struct PixelArg {
  int row, col;
};

PixelArg parse_pixel(const std::string& text) {
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos)
    throw std::invalid_argument("--pixel: expected ROW,COL, got '" + text + "'");
  return {static_cast<int>(parse_integer_option("--pixel", text.substr(0, comma), 0, 1 << 20)),
          static_cast<int>(parse_integer_option("--pixel", text.substr(comma + 1), 0, 1 << 20))};
}

nlohmann::ordered_json point_json(const Eigen::Vector3d& p) {
  if (!p.allFinite()) return nullptr;
  return {p.x(), p.y(), p.z()};
}

}  // namespace

void run_try(const TryArgs& args) {
  const vision::ViewSet set = vision::read_view_set(args.views);
  const std::size_t index = static_cast<std::size_t>(parse_integer_option(
      "--view", args.view, 0, static_cast<std::int64_t>(set.views.size()) - 1));
  const PixelArg pixel = parse_pixel(args.pixel);
  const std::uint64_t seed = parse_unsigned_option("--seed", args.seed);
  const vision::ViewRecord& view = set.views[index];
  const vision::LoadedView data = vision::load_view(set, view);
  if (pixel.row >= data.image.rows || pixel.col >= data.image.cols)
    throw std::invalid_argument("--pixel " + args.pixel + " is outside view " + args.view +
                                "'s " + std::to_string(data.image.cols) + " x " +
                                std::to_string(data.image.rows) + " image");
  // An unknown name is reported before the world is built.
  if (!args.object.empty() && !sim::is_object_file(args.object)) sim::make_object(args.object);
  sim::ViewTrials trials;
  const sim::GraspResult r = [&] {
    try {
      return trials.try_grasp(view, data, pixel.row, pixel.col, seed, args.object);
    } catch (const std::invalid_argument& e) {  // the view's problem: name its folder's index
      throw FileError(set.dir + "/views.json", e.what());
    }
  }();
  nlohmann::ordered_json out;
  out["success"] = r.success;
  out["outcome"] = sim::to_string(r.outcome);
  out["reason"] = r.reason;
  out["object"] = args.object.empty() ? view.camera->object : args.object;
  out["view"] = index;
  out["row"] = pixel.row;
  out["col"] = pixel.col;
  out["seed"] = seed;
  out["target"] = point_json(r.target);
  out["commanded"] = r.steps > 0 ? point_json(r.commanded) : nullptr;
  std::cout << out.dump() << "\n";
}

#endif

}  // namespace smoothbeta::cli
