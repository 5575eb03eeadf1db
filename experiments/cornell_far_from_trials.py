#!/usr/bin/python3
"""The adaptive prior far from every trial, on real photographs (docs/RESULTS.md, "The
adaptive prior far from every trial").

A model is fitted with `smoothbeta fit --pixels --prior adaptive` to one trial at every
rectangle centre of the Cornell images 100-139 (a positive rectangle a success, a negative one
a failure) and no background trial, so that the table and the room around the objects hold no
trial at all. Then `predict --image --depth` maps the images 140-149 at stride 8, and the
posterior mean is summarised off the object and on it (the object as vision.segment_object
finds it from colour and depth): its largest value, its median, and the share of off-object
grid points above 0.9. The fit runs once with --min-strength 0.001 (the bound the strength
had before it got a floor of its own) and once with the default floor, 1.

    /usr/bin/python3 experiments/cornell_far_from_trials.py --data ../shared/data/cornell \
        [--build build] [--work DIR]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

TRAIN = range(100, 140)
TEST = range(140, 150)
STRIDE = 8


def rectangles(path):
    """The rectangles of a Cornell cpos/cneg file: 4 corner lines each, those with a NaN
    corner left out."""
    points = []
    for line in open(path):
        parts = line.split()
        if len(parts) >= 2:
            points.append((float(parts[0]), float(parts[1])))
    out = []
    for i in range(0, len(points) - 3, 4):
        r = np.array(points[i:i + 4])
        if np.isfinite(r).all():
            out.append(r)
    return out


def trials_csv(data, path):
    rows = []
    for i in TRAIN:
        stem = os.path.join(data, "pcd%04d" % i)
        for kind, success in (("cpos", 1), ("cneg", 0)):
            for r in rectangles(stem + kind + ".txt"):
                x, y = r.mean(axis=0)
                rows.append("%sr.png,%d,%d,%d,%d,%sd.tiff" % (stem, round(y), round(x), success,
                                                             1 - success, stem))
    with open(path, "w") as f:
        f.write("image,row,col,successes,failures,depth\n" + "\n".join(rows) + "\n")
    return len(rows)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--data", required=True, help="the Cornell folder")
    parser.add_argument("--build", default="build")
    parser.add_argument("--work", default=None, help="where the models and maps go (a temporary folder)")
    args = parser.parse_args()
    args.data = os.path.abspath(args.data)  # the trials file names the images absolutely
    sys.path.insert(0, os.path.join(args.build, "python"))
    import smoothbeta.vision as vision

    binary = os.path.join(args.build, "bin", "smoothbeta")
    work = args.work or tempfile.mkdtemp(prefix="cornell_far_")
    os.makedirs(work, exist_ok=True)
    trials = os.path.join(work, "trials.csv")
    count = trials_csv(args.data, trials)
    print("least strength,where,largest mean,median mean,share above 0.9,strength")
    for label, extra in (("0.001", ["--min-strength", "0.001"]), ("1 (default)", [])):
        model = os.path.join(work, "model_%s.sbm" % label.split()[0])
        subprocess.run([binary, "fit", "--pixels", trials, "--model", model, "--prior", "adaptive"]
                       + extra, check=True, stdout=subprocess.DEVNULL)
        info = subprocess.run([binary, "info", "--model", model], check=True,
                              capture_output=True, text=True).stdout
        strength = json.loads(info)["adaptive_prior"]["strength"]
        off, on = [], []
        for i in TEST:
            stem = os.path.join(args.data, "pcd%04d" % i)
            out = os.path.join(work, "map_%s_%d" % (label.split()[0], i))
            subprocess.run([binary, "predict", "--model", model, "--image", stem + "r.png",
                            "--depth", stem + "d.tiff", "--stride", str(STRIDE), "--best", "mean",
                            "--out", out], check=True, stdout=subprocess.DEVNULL)
            mean = np.load(os.path.join(out, "posterior.npy"))[:, :, 2]
            mask = np.asarray(vision.segment_object(vision.read_image(stem + "r.png"),
                                                    vision.read_depth(stem + "d.tiff")))
            grid = mask[::STRIDE, ::STRIDE][:mean.shape[0], :mean.shape[1]] > 0
            off.append(mean[~grid])
            on.append(mean[grid])
        for where, values in (("off the object", np.concatenate(off)),
                              ("on the object", np.concatenate(on))):
            print("%s,%s,%.4f,%.3f,%.3f,%.4g" % (label, where, values.max(), np.median(values),
                                                 (values > 0.9).mean(), strength))
    print("(%d trials of %d images; %d test images at stride %d)" % (count, len(TRAIN), len(TEST),
                                                                    STRIDE), file=sys.stderr)


if __name__ == "__main__":
    main()
