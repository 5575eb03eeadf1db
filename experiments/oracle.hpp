// Where the grasping experiments' outcomes come from (protocol policy): the simulated hand for
// views rendered from the simulated world, the labels for the rest. The oracles themselves are
// GraspOracle (grasp_common.hpp); this file adds the simulated hand and the choice between them.
#pragma once

#include <cstdint>
#include <string>

#include "grasp_common.hpp"
#ifdef SMOOTHBETA_HAVE_SIM
#include "smoothbeta/sim/view_trial.hpp"
#endif

namespace smoothbeta::experiments {

#ifdef SMOOTHBETA_HAVE_SIM
// Trials by the simulated hand (sim::ViewTrials): the pixel's 3-D point is the target of
// sim::try_grasp in a world of the view's object. Views without camera, object or depth are
// refused with a clear error.
class SimOracle : public GraspOracle {
 public:
  explicit SimOracle(sim::RenderViewsOptions options = {}) : trials_(std::move(options)) {}
  bool try_grasp(const ViewRecord& view, const LoadedView& data, int row, int col,
                 std::uint64_t seed) override {
    return trials_.try_grasp(view, data, row, col, seed).success;
  }
  std::string name() const override { return "simulated hand"; }
  static bool can_try(const ViewRecord& view, const LoadedView& data) {
    return sim::ViewTrials::can_try(view, data);
  }

 private:
  sim::ViewTrials trials_;
};
#endif

// The simulated hand where a view was rendered from the simulated world (SimOracle::can_try),
// the labels elsewhere (LabelOracle with its defaults: a folder of real images with masks).
// Without the simulated world, the labels everywhere.
class AutoOracle : public GraspOracle {
 public:
#ifdef SMOOTHBETA_HAVE_SIM
  explicit AutoOracle(sim::RenderViewsOptions options = {}) : sim_(std::move(options)) {}
#endif
  bool try_grasp(const ViewRecord& view, const LoadedView& data, int row, int col,
                 std::uint64_t seed) override;
  std::string name() const override;

 private:
#ifdef SMOOTHBETA_HAVE_SIM
  SimOracle sim_;
#endif
  LabelOracle labels_;
};

}  // namespace smoothbeta::experiments
