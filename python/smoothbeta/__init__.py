"""smoothbeta: where an action succeeds, learned from few trials.

The smoothed Beta model of Montesano & Lopes (2012): at any feature vector, a Beta posterior of
the success probability from kernel-weighted successes and failures plus a prior (Eq. 4-8), a
Dirichlet version for several outcomes (Eq. 9), per-feature kernel precisions learned by
leave-one-out (Eq. 10), active-learning criteria (Table 1, Eq. 12-13), pool selection (Eq. 11),
controller parameters (Eq. 14), the descriptor bank of 151 image filters (Fig. 4), learners and
durable ask/tell sessions, and the simulated grasping world.

Everything is the C++ library, compiled (smoothbeta._core): numpy arrays of float64 in C order
pass without copies, long calls release the GIL and stop on Ctrl-C. smoothbeta.sklearn holds a
scikit-learn classifier.
"""

from smoothbeta._core import *  # noqa: F401,F403
from smoothbeta._core import __version__  # noqa: F401

# The submodules as modules of the package, so that smoothbeta.vision is python/smoothbeta/
# vision.py (which holds the pure-Python parts) and not the compiled submodule the star import
# above copied in under the same name; smoothbeta.sklearn is imported on demand (scikit-learn
# takes a second to import).
import importlib as _importlib  # noqa: E402

from smoothbeta import _core as _c  # noqa: E402

for _name in ("vision", "sim", "experiments"):
    if hasattr(_c, _name):
        globals()[_name] = _importlib.import_module(__name__ + "." + _name)
del _c, _name, _importlib
