#!/usr/bin/python3
"""Python's overhead on the posterior (issue 12): the posterior of every pixel of a 640 x 480
image (m = 307,200 queries, d = 151 features of which 12 are active, n = 550 trials, as
bench/posterior_bench.cpp's BM_Posterior) called from Python, against the same call made from
C++ inside the module on the same memory (smoothbeta._core._time_posterior). Both are timed in
one process, interleaved, so that the ratio does not depend on the machine's load or speed.

    PYTHONPATH=build/python /usr/bin/python3 bench/python_overhead.py [REPEATS]

`make bench` runs it after the Google Benchmark suite. Prints the CPU, the median time of each
and the overhead in per cent; docs/PERFORMANCE.md keeps the figure.
"""

import statistics
import sys
import time

import numpy as np

import smoothbeta as sb

repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 20
m, n, d, active = 307_200, 550, 151, 12
rng = np.random.default_rng(1)
trials = rng.uniform(size=(n, d))
s = (rng.uniform(size=n) < 0.3).astype(float)
model = sb.SmoothedBeta(trials, s, 1.0 - s, np.zeros(d))
w = np.zeros(d)
w[[k * (d // active) for k in range(active)]] = 20.0  # spread over the bank, as BM_Posterior
model.precision = w
queries = rng.uniform(size=(m, d))  # C-contiguous float64: read where it lies



def from_python():
    start = time.perf_counter()
    p = model.posterior(queries)
    alpha, beta = p.alpha, p.beta  # what a caller reads: views, no copy
    seconds = time.perf_counter() - start
    del p, alpha, beta
    return seconds


def from_cpp():
    return sb._core._time_posterior(model, queries, 1)[0]


def from_cpp_polled():
    # The same, with the Ctrl-C check installed as the Python call has it (interrupt.hpp).
    return sb._core._time_posterior(model, queries, 1, True)[0]


python_s, cpp_s, polled_s = [], [], []
model.posterior(queries)  # first-use costs out of the way
# In turn, and in either order half the time: the second of two calls in a row was measured
# up to 5 % faster or slower than the first, whichever it was, on a loaded machine.
for i in range(repeats):
    if i % 2 == 0:
        python_s.append(from_python())
        cpp_s.append(from_cpp())
        polled_s.append(from_cpp_polled())
    else:
        polled_s.append(from_cpp_polled())
        cpp_s.append(from_cpp())
        python_s.append(from_python())

cpu = "unknown CPU"
try:
    with open("/proc/cpuinfo") as f:
        cpu = next(l.split(":", 1)[1].strip() for l in f if l.startswith("model name"))
except (OSError, StopIteration):
    pass
py_ms, cpp_ms = statistics.median(python_s) * 1e3, statistics.median(cpp_s) * 1e3
print(f"CPU: {cpu}")
print(f"posterior of {m} queries, d = {d} ({active} active), n = {n}; median of {repeats}")
print(f"  from C++ (in the module): {cpp_ms:8.2f} ms")
print(f"  the same, Ctrl-C polled:  {statistics.median(polled_s) * 1e3:8.2f} ms")
print(f"  from Python:              {py_ms:8.2f} ms")
print(f"  Python's overhead:        {100 * (py_ms / cpp_ms - 1):+8.2f} %")
