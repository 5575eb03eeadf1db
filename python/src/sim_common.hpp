// What the simulation binding files share (built only with SMOOTHBETA_PYTHON_HAVE_SIM).
//
// MuJoCo's worlds and OpenGL contexts are not for two threads at once, and every long call here
// runs without the GIL, so each World, Renderer and ViewTrials object bound to Python carries a
// mutex taken (after the GIL is released, so that no thread waits for one while holding the
// other) by every call that uses it.
#pragma once

#include <memory>
#include <mutex>

#include "smoothbeta/sim/renderer.hpp"
#include "smoothbeta/sim/view_trial.hpp"
#include "smoothbeta/sim/world.hpp"
#include "vision_common.hpp"

namespace smoothbeta::python {

struct WorldBox {
  explicit WorldBox(sim::World w) : world(std::move(w)) {}
  sim::World world;
  std::mutex mutex;
};

struct RendererBox {
  explicit RendererBox(const sim::RendererOptions& options) : renderer(options) {}
  sim::Renderer renderer;
  std::mutex mutex;
};

struct ViewTrialsBox {
  explicit ViewTrialsBox(sim::RenderViewsOptions options) : trials(std::move(options)) {}
  sim::ViewTrials trials;
  std::mutex mutex;
};

// An options struct from None (its defaults) or an instance of its bound class.
template <class Options>
Options options_or_default(const py::object& value) {
  return value.is_none() ? Options{} : value.cast<Options>();
}

}  // namespace smoothbeta::python
