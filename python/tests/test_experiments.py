"""The paper's sine experiment from Python (experiments/sine.hpp, Sec. 6.1): the same CSV files
as `smoothbeta experiment sine`, progress lines through a callback, and Ctrl-C."""

import signal
import threading
import time

import pytest

import smoothbeta as sb

experiments = pytest.importorskip("smoothbeta.experiments")


def test_sine_from_python_writes_what_the_cli_writes(cli, tmp_path):
    lines = []
    sb.experiments.run_sine(str(tmp_path / "py"), runs=2, queries=12, seed=4, plots=False,
                            progress=lines.append)
    cli("experiment", "sine", "--runs", 2, "--queries", 12, "--seed", 4, "--no-plots",
        "--out", tmp_path / "cli")
    written = sorted(p.name for p in (tmp_path / "py").iterdir())
    assert written and written == sorted(p.name for p in (tmp_path / "cli").iterdir())
    for name in written:
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes()
    assert lines and all(isinstance(line, str) and line for line in lines)


def test_sine_draws_its_figures_with_the_packaged_scripts(tmp_path):
    sb.experiments.run_sine(str(tmp_path), runs=1, queries=5, seed=1)
    assert list(tmp_path.glob("*.png"))


def test_ctrl_c_stops_an_experiment_within_a_second(tmp_path):
    sent = {}

    def interrupt():
        time.sleep(0.5)
        sent["at"] = time.monotonic()
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)

    threading.Thread(target=interrupt).start()
    with pytest.raises(KeyboardInterrupt):
        sb.experiments.run_sine(str(tmp_path), runs=200, queries=200, plots=False,
                                relearn_every=5)
    assert time.monotonic() - sent["at"] < 1.0


def test_a_raising_progress_callback_stops_the_run(tmp_path):
    def fail(line):
        raise RuntimeError("stop here: " + line)

    with pytest.raises(RuntimeError, match="stop here"):
        sb.experiments.run_sine(str(tmp_path), runs=2, queries=5, plots=False, progress=fail)
