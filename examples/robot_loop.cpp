// The loop of examples/robot_loop.sh through the C++ API: a Session (session.hpp) over the
// descriptor bank's features, asked about the images of a view folder (vision/dataset.hpp)
// with vision::ask_image, each chosen pixel tried by the simulated hand (sim::ViewTrials) and
// told. Run until the session holds ITERATIONS trials, then the best pixel of the folder's last
// view, which the loop never asked about.
//
//   usage: robot_loop VIEWS DB ITERATIONS    (VIEWS: a folder `smoothbeta render` wrote)
//
// Killed at any moment, it goes on from DB when run again. A reservation never told (its
// `where` says which view and pixel) is tried and told first: one robot per session here; with
// several, each would keep its own ids. (The simulated trial is seeded by the id, so trying it
// again gives the outcome of the first try; a real robot would note the outcome before telling
// it.) ROBOT_LOOP_DIE_AFTER=ask (for tests) kills the program right after its first ask.
#include <sys/stat.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <string>
#include <vector>

#include "smoothbeta/model_file.hpp"
#include "smoothbeta/session.hpp"
#include "smoothbeta/sim/view_trial.hpp"
#include "smoothbeta/vision/dataset.hpp"
#include "smoothbeta/vision/filter_bank.hpp"
#include "smoothbeta/vision/image_session.hpp"

using namespace smoothbeta;

int main(int argc, char** argv) try {
  if (argc != 4) {
    std::cerr << "usage: robot_loop VIEWS DB ITERATIONS\n";
    return 2;
  }
  const vision::ViewSet set = vision::read_view_set(argv[1]);
  const std::string db = argv[2];
  const Index goal = std::stol(argv[3]);
  if (set.views.size() < 2) throw std::invalid_argument("the loop needs at least 2 views");
  std::vector<vision::LoadedView> views;
  for (const vision::ViewRecord& v : set.views) views.push_back(vision::load_view(set, v));
  const int asked_views = static_cast<int>(views.size()) - 1;  // the last is kept for the end

  struct stat st;
  SessionOptions options;
  options.relearn_every = 4;
  options.seed = 1;
  Session session = ::stat(db.c_str(), &st) == 0
                        ? Session::open(db)
                        : Session::create(db, vision::FilterBank().names(), options);

  sim::ViewTrials hand;
  const auto grasp = [&](int view, vision::Pixel p, TrialId id) {
    const bool ok = hand.try_grasp(set.views[static_cast<std::size_t>(view)],
                                   views[static_cast<std::size_t>(view)], p.row, p.col,
                                   static_cast<std::uint64_t>(id))
                        .success;
    session.tell(id, ok ? 1.0 : 0.0, ok ? 0.0 : 1.0);  // durable when it returns
  };

  // Resuming: what was asked and never told (leases still running or not).
  for (const Reservation& r : session.store().pending(0.0)) {
    int view = 0;
    vision::Pixel p;
    if (std::sscanf(r.where.c_str(), "{\"view\":%d,\"row\":%d,\"col\":%d}", &view, &p.row,
                    &p.col) != 3)
      continue;  // not one of this loop's
    grasp(view, p, r.id);
  }

  vision::ImagePoolOptions pool;
  pool.bank.stride = 2;
  vision::PixelPool workspace;  // the pools' memory, allocated once
  while (session.model().size() < goal) {
    const int view = static_cast<int>(session.model().size() % asked_views);
    const auto where = [view](vision::Pixel p) {
      return "{\"view\":" + std::to_string(view) + ",\"row\":" + std::to_string(p.row) +
             ",\"col\":" + std::to_string(p.col) + "}";
    };
    const vision::ImageChoice next =
        vision::ask_image(session, views[static_cast<std::size_t>(view)].image, pool, 1,
                          std::nullopt, where, &workspace)[0];
    if (const char* die = std::getenv("ROBOT_LOOP_DIE_AFTER");
        die != nullptr && std::string(die) == "ask")
      std::raise(SIGKILL);
    grasp(view, next.pixel, next.trial);
  }

  const SessionStatus status = session.status();
  std::cout << "trials " << status.trials << ", successes " << status.successes << ", pending "
            << status.pending << ", active features " << status.active.size() << "\n";
  // The model as a file (with its standardisation), and its best pixel in the unseen view.
  const ModelMetadata metadata = session.metadata();
  save_model(db + ".sbm", session.model(), metadata);
  const vision::PixelPool unseen =
      vision::ImagePool(session.model(), metadata.standardization, pool).compute(views.back().image);
  const VectorXd mean = session.model().posterior(unseen.features).mean();
  Index best = 0;
  mean.maxCoeff(&best);
  const vision::Pixel p = unseen.pixel(best);
  std::cout << "best pixel of view " << views.size() - 1 << ": row " << p.row << ", col " << p.col
            << ", mean " << mean(best) << "\n";
  return 0;
} catch (const std::exception& e) {
  std::cerr << "robot_loop: " << e.what() << "\n";
  return 2;
}
