#!/usr/bin/python3
"""Writes cli_train.csv and cli_query.csv, the data of tests/cli_test.sh (run once, committed).

40 trials of 3 attempts each on two features u, v in [0, 1]; the success rate rises with u and
falls with v. There is no random generator: outcomes come from a fixed low-discrepancy
sequence, so the files come out the same on every machine.
"""
import math

rows = ["u,v,successes,failures"]
for i in range(40):
    u = i / 39
    v = ((i * 17) % 40) / 39
    p = 1 / (1 + math.exp(-(4 * u - 3 * v)))
    s = sum(1 for k in range(3) if ((i * 0.6180339887 + k * 0.381966) % 1.0) < p)
    rows.append(f"{u:.6g},{v:.6g},{s},{3 - s}")
with open("cli_train.csv", "w") as f:
    f.write("\n".join(rows) + "\n")

# The query's columns are in another order, with an extra one, to check lookup by name.
query = ["v,id,u"]
points = [(0.0, 0.0), (0.25, 0.75), (0.5, 0.5), (0.75, 0.25), (1.0, 1.0), (1.0, 0.0)]
for j, (u, v) in enumerate(points):
    query.append(f"{v},{j},{u}")
with open("cli_query.csv", "w") as f:
    f.write("\n".join(query) + "\n")
