// The grasping experiments of `smoothbeta experiment` (paper Sec. 6.3): their options and how
// their inputs (folders of views, docs/DATASET.md) are read.
#pragma once

#include "cli_common.hpp"
#include "experiment.hpp"

namespace smoothbeta::cli {

// The experiments' counts (issue 11, item 7: each has an upper bound that the help states).
inline constexpr Bounds kRunsBounds{1, 100'000};
inline constexpr Bounds kQueriesBounds{1, 1'000'000};
inline constexpr Bounds kRelearnBounds{0, 1'000'000};
inline constexpr Bounds kEpochsBounds{1, 100'000};
inline constexpr Bounds kSingleTrialsBounds{1, 100'000};
inline constexpr Bounds kTransferTrialsBounds{2, 10'000'000};
inline constexpr Bounds kGraspStrideBounds{1, 4096};
inline constexpr Bounds kCeilingTrialsBounds{0, 100'000};

bool is_grasp_experiment(const std::string& name);
void add_grasp_options(CLI::App* cmd, ExperimentArgs& args);
void run_grasp_experiment(const ExperimentArgs& args,
                          const experiments::ExperimentOptions& options);

}  // namespace smoothbeta::cli
