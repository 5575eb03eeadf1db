#!/usr/bin/python3
"""Writes grasp_toy.csv and grasp_toy_query.csv, the built-in example of scripts/demo.sh.

A toy version of the paper's grasping experiments: 150 grasp attempts on objects described by
three features, each attempt a success or a failure.
  width   object width at the grasp point, cm (the gripper closes well on 3-7 cm)
  height  height of the grasp point above the table, cm (too low and the fingers hit the table)
  noise   a descriptor that has nothing to do with the outcome
The success probability depends on width and height only, so a good bandwidth search should
switch `noise` off (precision 0). Seeded, so the files come out the same every time; they are
committed, and this script only documents (and can redo) how they were made.
"""
import math
import random

rng = random.Random(2012)


def success_probability(width, height):
    fits_hand = math.exp(-0.5 * ((width - 5.0) / 1.5) ** 2)
    clears_table = 1.0 / (1.0 + math.exp(-(height - 6.0) / 1.0))
    return 0.05 + 0.9 * fits_hand * clears_table


with open("grasp_toy.csv", "w") as out:
    out.write("width,height,noise,successes,failures\n")
    for _ in range(150):
        width = rng.uniform(1.0, 11.0)
        height = rng.uniform(1.0, 16.0)
        noise = rng.uniform(0.0, 1.0)
        success = rng.random() < success_probability(width, height)
        out.write(f"{width:.3f},{height:.3f},{noise:.3f},{int(success)},{int(not success)}\n")

with open("grasp_toy_query.csv", "w") as out:
    out.write("width,height,noise\n")
    for height in (3.0, 10.0):
        for width in (2.0, 3.5, 5.0, 6.5, 8.0, 10.0):
            out.write(f"{width},{height},0.5\n")
