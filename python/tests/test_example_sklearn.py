"""examples/python/sklearn_comparison.py runs (--quick), prints a table a program can read, and
SmoothedBetaClassifier's Brier score there beats the rule that learns nothing."""
import math
import os
import pathlib
import subprocess
import sys

import smoothbeta

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "python" / "sklearn_comparison.py"
MODELS = ["smoothbeta", "gaussian_process", "knn_15_distance", "logistic_regression", "dummy_prior"]
COLUMNS = ["brier", "brier_sd", "log_loss", "accuracy", "fit_s"]


def parse_table(text):
    """{model: {column: value}} from the rows after the header line."""
    lines = text.splitlines()
    header = next(i for i, line in enumerate(lines) if line.split()[:1] == ["model"])
    assert lines[header].split() == ["model"] + COLUMNS
    table = {}
    for line in lines[header + 1:]:
        name, *values = line.split()
        assert len(values) == len(COLUMNS), line
        table[name] = dict(zip(COLUMNS, map(float, values)))
    return table


def test_quick_comparison_runs_and_smoothbeta_beats_the_base_rate():
    # The example imports the smoothbeta this test imported, however this one found it.
    package_dir = os.path.dirname(os.path.dirname(os.path.abspath(smoothbeta.__file__)))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [package_dir, env.get("PYTHONPATH")]))
    result = subprocess.run([sys.executable, str(EXAMPLE), "--quick"], capture_output=True,
                            text=True, timeout=120, env=env)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("breast cancer: 200 tumours, 30 standardised features")
    table = parse_table(result.stdout)
    assert list(table) == MODELS
    for name, row in table.items():
        assert all(math.isfinite(v) for v in row.values()), name
        assert 0.0 <= row["brier"] <= 1.0 and 0.0 <= row["accuracy"] <= 1.0, name
    assert table["smoothbeta"]["brier"] < table["dummy_prior"]["brier"]
    assert table["smoothbeta"]["log_loss"] < table["dummy_prior"]["log_loss"]
    assert table["smoothbeta"]["accuracy"] > table["dummy_prior"]["accuracy"]
