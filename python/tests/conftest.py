"""What the Python tests share: the build folder (for the command-line tool they compare with)
and the repository's fixtures."""

import os
import pathlib
import subprocess

import pytest

import smoothbeta

REPO = pathlib.Path(__file__).resolve().parents[2]


def build_dir():
    """The build folder: SMOOTHBETA_BUILD_DIR (set by ctest), else the one holding the package."""
    env = os.environ.get("SMOOTHBETA_BUILD_DIR")
    if env:
        return pathlib.Path(env)
    return pathlib.Path(smoothbeta.__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs the command-line tool; skips when the build has none (SMOOTHBETA_BUILD_APPS=OFF)."""
    tool = build_dir() / "bin" / "smoothbeta"
    if not tool.exists():
        pytest.skip("the command-line tool is not built")

    def run(*args, check=True):
        result = subprocess.run([str(tool), *map(str, args)], capture_output=True, text=True)
        if check and result.returncode != 0:
            raise AssertionError(f"smoothbeta {' '.join(map(str, args))}: {result.stderr}")
        return result

    return run


@pytest.fixture(scope="session")
def repo():
    return REPO
