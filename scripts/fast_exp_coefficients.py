#!/usr/bin/python3
"""Prints the polynomial coefficients of src/fast_exp.hpp: the degree-11 Chebyshev interpolant of
exp(r) on [-ln(2)/2, ln(2)/2], computed in 40-digit arithmetic (Debian's python3-mpmath) and
converted to the power basis, with its largest relative error on a fine grid. Chebyshev
interpolation is within a small factor of the minimax polynomial, and degree 11 brings the
approximation error (about 1e-18) well below double rounding, two degrees fewer than Taylor."""
import mpmath

mpmath.mp.dps = 40
DEGREE = 11
h = mpmath.log(2) / 2
N = DEGREE + 1
nodes = [mpmath.cos(mpmath.pi * (k + mpmath.mpf(0.5)) / N) for k in range(N)]
values = [mpmath.exp(h * t) for t in nodes]
cheb = [sum(values[k] * mpmath.cos(mpmath.pi * j * (k + mpmath.mpf(0.5)) / N) for k in range(N)) * 2 / N
        for j in range(N)]
cheb[0] /= 2
# T_j as power series in t, then t = r / h.
T = [[mpmath.mpf(1)], [mpmath.mpf(0), mpmath.mpf(1)]]
for j in range(2, N):
    nxt = [mpmath.mpf(0)] * (j + 1)
    for i, a in enumerate(T[j - 1]):
        nxt[i + 1] += 2 * a
    for i, a in enumerate(T[j - 2]):
        nxt[i] -= a
    T.append(nxt)
power = [mpmath.mpf(0)] * N
for j in range(N):
    for i, a in enumerate(T[j]):
        power[i] += cheb[j] * a / h ** i
worst = 0
for s in range(-2000, 2001):
    r = h * s / 2000
    p = mpmath.mpf(0)
    for a in reversed(power):
        p = p * r + a
    worst = max(worst, abs(p / mpmath.exp(r) - 1))
for i, a in enumerate(power):
    print(f"c{i} = {float(a)!r}")
print(f"max relative error of the exact-coefficient polynomial: {float(worst):.3g}")
