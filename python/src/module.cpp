// The compiled part of the Python package: smoothbeta._core, which smoothbeta/__init__.py
// re-exports. One binding file per public header (bind_*.cpp); common.hpp holds what they share.
#include "common.hpp"

PYBIND11_MODULE(_core, m) {
  namespace sp = smoothbeta::python;
  m.doc() =
      "smoothbeta's C++ library: the smoothed Beta model, its precision search, active-learning "
      "criteria and selection, learners and sessions, the descriptor bank and the simulated "
      "world. Use it through the package smoothbeta.";
  m.attr("__version__") = SMOOTHBETA_VERSION;
  sp::bind_error(m);
  sp::bind_beta(m);
  sp::bind_kernel(m);
  sp::bind_model(m);
  sp::bind_loo_loss(m);
  sp::bind_bandwidth(m);
  sp::bind_model_file(m);
  sp::bind_acquisition(m);
  sp::bind_active(m);
  sp::bind_control(m);
  sp::bind_store(m);
  sp::bind_learner(m);
  sp::bind_session(m);
  sp::bind_experiments(m);
  sp::bind_vision(m);
#ifdef SMOOTHBETA_PYTHON_HAVE_SIM
  sp::bind_sim(m);
#endif
}
