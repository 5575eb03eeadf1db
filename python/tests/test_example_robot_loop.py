"""examples/python/robot_loop.py runs briefly (6 trials), makes exactly the trials that
examples/robot_loop.sh makes through the command line, and goes on where it was killed (after an
ask, after a try) to the same trials."""
import json
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

import smoothbeta

pytest.importorskip("smoothbeta.sim", reason="built without the simulated world")

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "python" / "robot_loop.py"
SCRIPT = ROOT / "examples" / "robot_loop.sh"
ITERATIONS = 6


def run_example(folder, die_after=None):
    # The example imports the smoothbeta this test imported, however this one found it.
    package_dir = os.path.dirname(os.path.dirname(os.path.abspath(smoothbeta.__file__)))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_dir, env.get("PYTHONPATH")]))
    env.pop("ROBOT_LOOP_DIE_AFTER", None)
    if die_after:
        env["ROBOT_LOOP_DIE_AFTER"] = die_after
    return subprocess.run([sys.executable, str(EXAMPLE), str(folder), str(ITERATIONS)],
                          capture_output=True, text=True, timeout=120, env=env)


def trials_of(folder):
    """The session's trials as `smoothbeta fit` reads them (the session's own export)."""
    session = smoothbeta.Session.open(str(folder / "grasps.db"), read_only=True)
    try:
        session.export_trials(str(folder / "trials.csv"))
        return session.status(), (folder / "trials.csv").read_text()
    finally:
        session.close()


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("loop") / "py"
    result = run_example(folder)
    assert result.returncode == 0, result.stderr
    return folder, result.stdout


def test_the_loop_runs_and_learns(first_run):
    folder, out = first_run
    lines = out.splitlines()
    trials = [line for line in lines if line.startswith("trial ")]
    assert len(trials) == ITERATIONS
    assert trials[0].startswith("trial 1: view 0, pixel (")
    assert lines[ITERATIONS].startswith(f"session {folder / 'grasps.db'}: {ITERATIONS} trials")
    status, _ = trials_of(folder)
    assert status.trials == ITERATIONS and status.learned and status.searched_at == 4
    best = json.loads(lines[-1])
    assert best["grid"] == [48, 64] and 0 <= best["lower"] <= best["mean"] <= best["upper"] <= 1
    assert (folder / "model.sbm").exists() and not (folder / "holding.json").exists()
    model = smoothbeta.load(str(folder / "model.sbm"))
    assert len(model) == ITERATIONS


def test_the_same_trials_as_the_shell_script(first_run, cli, tmp_path):
    folder, out = first_run
    tool = cli("--version").args[0]  # the command-line tool the cli fixture runs
    shell = tmp_path / "sh"
    result = subprocess.run(["bash", str(SCRIPT), str(tool), str(shell), str(ITERATIONS)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    # The same pixels, outcomes and features: the exported trials are the same bytes.
    _, python_trials = trials_of(folder)
    _, shell_trials = trials_of(shell)
    assert python_trials == shell_trials
    # The same grasp map of the last view, and the same best pixel.
    ours = json.loads(out.splitlines()[-1])
    theirs = json.loads(result.stdout.splitlines()[-1])
    for key in ("row", "col", "mean", "lower", "upper", "alpha", "beta", "candidate", "grid"):
        assert ours[key] == theirs[key], key
    a = np.load(folder / "predict" / "posterior.npy")
    b = np.load(shell / "predict" / "posterior.npy")
    assert_array_equal(a[..., [0, 1, 2, 4, 5]], b[..., [0, 1, 2, 4, 5]])
    # The variance: BetaPosterior.variance() and the command line's per-point BetaDist agree
    # to the last bit or two (two forms of alpha beta / ((alpha + beta)^2 (alpha + beta + 1))).
    assert_allclose(a[..., 3], b[..., 3], rtol=1e-14, atol=0)


@pytest.mark.parametrize("step", ["ask", "try"])
def test_killed_and_run_again_it_makes_the_same_trials(first_run, tmp_path, step):
    folder, _ = first_run
    again = tmp_path / step
    again.mkdir()
    shutil.copytree(folder / "views", again / "views")  # rendered once, as the loop would reuse
    killed = run_example(again, die_after=step)
    assert killed.returncode == -9, killed.stderr
    note = json.loads((again / "holding.json").read_text())
    assert ("success" in note) == (step == "try")
    result = run_example(again)
    assert result.returncode == 0, result.stderr
    assert trials_of(again)[1] == trials_of(folder)[1]
