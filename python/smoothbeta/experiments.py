"""The paper's sine (Sec. 6.1) and controller (Sec. 6.2) experiments, run from Python.

Each writes the same CSV files and figures as ``smoothbeta experiment sine|controller`` into a
folder, with the same seed giving the same numbers. ``progress`` (a callable of one str) gets
the line the command line prints after each step; Ctrl-C stops a run with KeyboardInterrupt.
The grasping experiments (Tables 2-3) run from the command line, which sets up their views and
the simulated hand.
"""

import os as _os

from smoothbeta import _core

# The plotting scripts travel with the package (smoothbeta/plots); the library looks for them
# in SMOOTHBETA_PLOT_DIR, or beside the running program, which here is the Python interpreter.
_PLOTS = _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), "plots")


def _find_plots():
    if "SMOOTHBETA_PLOT_DIR" not in _os.environ and _os.path.isdir(_PLOTS):
        _os.environ["SMOOTHBETA_PLOT_DIR"] = _PLOTS


def run_sine(out_dir, **options):
    _find_plots()
    return _core.experiments.run_sine(out_dir, **options)


def run_controller(out_dir, **options):
    _find_plots()
    return _core.experiments.run_controller(out_dir, **options)


run_sine.__doc__ = _core.experiments.run_sine.__doc__
run_controller.__doc__ = _core.experiments.run_controller.__doc__
