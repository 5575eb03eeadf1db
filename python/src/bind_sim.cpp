// sim/*.hpp: the submodule smoothbeta._core.sim (re-exported as smoothbeta.sim), the simulated
// grasping world of paper Sec. 5.1 and 6.3: objects, world, hand and grasp protocol, renderer,
// ground truth, view folders and trials at a view's pixels. One binding file per header
// (bind_sim_*.cpp); built only with the world (SMOOTHBETA_PYTHON_HAVE_SIM).
#ifdef SMOOTHBETA_PYTHON_HAVE_SIM  // compiled only with the simulated world (python/CMakeLists.txt)
#include "sim_common.hpp"

namespace smoothbeta::python {

void bind_sim(py::module_& m) {
  py::module_ s = m.def_submodule(
      "sim",
      "The simulated grasping world (MuJoCo, rendered off-screen with OSMesa): objects, the "
      "hand and its grasp protocol, views rendered into view folders, and simulated grasps at "
      "a view's pixels. Images follow smoothbeta.vision's conventions (B, G, R uint8).");
  // The camera type is vision's (a view folder records it); here it is also sim.Camera.
  s.attr("Camera") = m.attr("vision").attr("OrbitCamera");
  bind_sim_objects(s);
  bind_sim_world(s);
  bind_sim_hand(s);
  bind_sim_renderer(s);
  bind_sim_ground_truth(s);
  bind_sim_view_set(s);
  bind_sim_view_trial(s);
  set_public_module(s, "smoothbeta.sim");  // as bind_vision does, for pickle and help()
}

}  // namespace smoothbeta::python

#endif  // SMOOTHBETA_PYTHON_HAVE_SIM
