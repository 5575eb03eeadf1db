// vision/*.hpp: the submodule smoothbeta._core.vision (filled in by the vision binding files).
#include "common.hpp"

namespace smoothbeta::python {

void bind_vision(py::module_& m) { m.def_submodule("vision", "The descriptor bank and images."); }

}  // namespace smoothbeta::python
