// sim/*.hpp: the submodule smoothbeta._core.sim (filled in by the simulation binding files).
#include "common.hpp"

namespace smoothbeta::python {

void bind_sim(py::module_& m) { m.def_submodule("sim", "The simulated grasping world."); }

}  // namespace smoothbeta::python
