#include "oracle.hpp"

namespace smoothbeta::experiments {

bool AutoOracle::try_grasp(const ViewRecord& view, const LoadedView& data, int row, int col,
                           std::uint64_t seed) {
#ifdef SMOOTHBETA_HAVE_SIM
  if (SimOracle::can_try(view, data)) return sim_.try_grasp(view, data, row, col, seed);
#endif
  return labels_.try_grasp(view, data, row, col, seed);
}

std::string AutoOracle::name() const {
#ifdef SMOOTHBETA_HAVE_SIM
  return "simulated hand where the views are rendered, labels elsewhere";
#else
  return labels_.name();
#endif
}

}  // namespace smoothbeta::experiments
