#!/usr/bin/python3
"""Writes digits_3_8.csv: the 8x8 handwritten digits 3 and 8 of scikit-learn's copy of the UCI
optical-digits test set, one row per image (64 pixel features p00..p77, values 0-16), with
successes = 1 for an 8 and failures = 1 for a 3. Run with Debian's /usr/bin/python3
(python3-sklearn); the output is committed so the tests do not need Python."""
import sys
from sklearn.datasets import load_digits

digits = load_digits()
out = open(sys.argv[1] if len(sys.argv) > 1 else "digits_3_8.csv", "w")
names = [f"p{r}{c}" for r in range(8) for c in range(8)]
out.write(",".join(names + ["successes", "failures"]) + "\n")
for image, label in zip(digits.data, digits.target):
    if label not in (3, 8):
        continue
    s = 1 if label == 8 else 0
    out.write(",".join(str(int(v)) for v in image) + f",{s},{1 - s}\n")
