"""A small synthetic view set in the dataset layout of grasp-active (smoothbeta/vision/dataset.hpp):
21 views of a red disc with a blue handle (the grasp points, true probability 0.9) at 18
angles, and 3 views with the handle hidden. Usage: make_views.py DIR [VARIANT] (Debian's python3
with numpy and matplotlib); VARIANT 1, 2, ... changes the colours and sizes: another object."""
import json, sys, os
import numpy as np
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
d = sys.argv[1]; os.makedirs(d, exist_ok=True)
variant = int(sys.argv[2]) if len(sys.argv) > 2 else 0
body = [[0.86, 0.12, 0.12], [0.12, 0.7, 0.2], [0.9, 0.75, 0.1]][variant % 3]
handle = [[0.1, 0.25, 0.86], [0.8, 0.1, 0.8], [0.1, 0.7, 0.8]][variant % 3]
radius = [5, 4.2, 5.8][variant % 3]
h, w = 24, 32
views = []
yy, xx = np.mgrid[0:h, 0:w]
for i in range(21):
    img = np.full((h, w, 3), [0.70, 0.69, 0.67])
    disc = (yy - h / 2) ** 2 + (xx - w / 2) ** 2 < (h / radius) ** 2
    img[disc] = body
    mask = np.zeros((h, w), bool)
    if i < 18:
        a = i * 2 * np.pi / 18
        for t in np.linspace(h / radius, h / 2.8, 20):
            r, c = int(h / 2 + t * np.sin(a)), int(w / 2 + t * np.cos(a))
            mask[max(r - 1, 0):r + 2, max(c - 1, 0):c + 2] = True
        img[mask] = handle
    plt.imsave(os.path.join(d, "view%d.png" % i), img)
    plt.imsave(os.path.join(d, "view%d_mask.png" % i), mask.astype(float), cmap="gray", vmin=0, vmax=1)
    np.save(os.path.join(d, "view%d_p.npy" % i), np.where(mask, 0.9, 0.0).astype(np.float32))
    views.append({"index": i, "image": "view%d.png" % i, "mask": "view%d_mask.png" % i,
                  "probability": "view%d_p.npy" % i, "graspable": bool(mask.any())})
json.dump({"object": "synthetic%d" % variant, "views": views}, open(os.path.join(d, "views.json"), "w"), indent=1)
