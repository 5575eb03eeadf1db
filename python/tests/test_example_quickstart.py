"""examples/python/quickstart.py runs, switches the noise feature off, and its numbers are the
library's (the same fit and posterior computed here)."""

import pathlib
import subprocess
import sys

import numpy as np

import smoothbeta as sb

EXAMPLE = pathlib.Path(__file__).resolve().parents[2] / "examples" / "python" / "quickstart.py"


def test_quickstart_runs_and_prints_the_librarys_numbers():
    out = subprocess.run([sys.executable, str(EXAMPLE)], capture_output=True, text=True,
                         check=True, timeout=120).stdout
    assert "2 of 3 features active" in out and "noise" not in out.splitlines()[1:3]
    rows = [line.split() for line in out.splitlines() if line[:6].strip().replace(".", "").isdigit()]
    assert len(rows) == 12
    # The first query's mean, recomputed: the fit the example makes, then Eq. 7.
    import csv
    with open(EXAMPLE.parent.parent / "grasp_toy.csv") as f:
        t = np.array([[float(r[c]) for c in ("width", "height", "noise", "successes", "failures")]
                      for r in csv.DictReader(f)])
    model = sb.SmoothedBeta(t[:, :3], t[:, 3], t[:, 4], sb.default_precision(3))
    sb.learn_precision(model, restarts=2, seed=1)
    mean = model.posterior(np.array([[float(v) for v in rows[0][:3]]])).mean()[0]
    assert rows[0][3] == f"{mean:.3f}"
    assert "next trial (ei)" in out
