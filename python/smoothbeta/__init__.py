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

# The submodules as modules of the package (import smoothbeta.vision works, and they hold the
# pure-Python parts); smoothbeta.sklearn is imported on demand (scikit-learn takes a second).
from smoothbeta import vision  # noqa: E402
from smoothbeta import _core as _c  # noqa: E402

if hasattr(_c, "sim"):
    from smoothbeta import sim  # noqa: F401,E402
if hasattr(_c, "experiments"):
    from smoothbeta import experiments  # noqa: F401,E402
del _c
