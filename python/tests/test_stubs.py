"""The .pyi stubs are what python/tools/make_stubs.py writes from the module as built, and are
valid Python: editors and type checkers see the signatures help() shows."""

import ast
import pathlib
import re
import subprocess
import sys

import smoothbeta

PACKAGE = pathlib.Path(__file__).resolve().parents[1] / "smoothbeta"
TOOL = pathlib.Path(__file__).resolve().parents[1] / "tools" / "make_stubs.py"


def test_stubs_are_current_and_parse(tmp_path):
    subprocess.run([sys.executable, str(TOOL), str(tmp_path)], check=True)
    written = sorted(p.name for p in tmp_path.glob("*.pyi"))
    assert "_core.pyi" in written
    for name in written:
        text = (tmp_path / name).read_text()
        ast.parse(text, name)  # valid Python
        unknown = re.findall(r"\w+::[\w:]+", text)
        assert not unknown, f"{name} names C++ types pybind11 did not know: {unknown}"
        committed = PACKAGE / name
        assert committed.exists(), f"python/smoothbeta/{name} is missing: run {TOOL.name}"
        assert committed.read_text() == text, f"python/smoothbeta/{name} is stale: run {TOOL.name}"


def test_signatures_and_docstrings_are_visible():
    doc = smoothbeta.learn_precision.__doc__
    assert "restarts: int = 0" in doc and "Ctrl-C" in doc
    assert "numpy.typing.ArrayLike" in smoothbeta.SmoothedBeta.__init__.__doc__
    assert "each query row" in smoothbeta.SmoothedBeta.posterior.__doc__
