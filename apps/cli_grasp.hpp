// The grasping experiments of `smoothbeta experiment` (paper Sec. 6.3): their options and how
// their inputs (folders of views, docs/DATASET.md) are read.
#pragma once

#include "cli_common.hpp"
#include "experiment.hpp"

namespace smoothbeta::cli {

bool is_grasp_experiment(const std::string& name);
void add_grasp_options(CLI::App* cmd, ExperimentArgs& args);
void run_grasp_experiment(const ExperimentArgs& args,
                          const experiments::ExperimentOptions& options);

}  // namespace smoothbeta::cli
