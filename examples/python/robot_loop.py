#!/usr/bin/python3
"""A robot's grasp-learning loop through a smoothbeta session, with the simulated hand as the
robot: examples/robot_loop.sh, in Python.

    ask_image(session, image)  ->  the robot tries the pixel  ->  session.tell(trial, ...)

It renders a few small views of an object, begins a session over the descriptor bank's 151
features (paper Sec. 5.2) that relearns the precisions every 4 trials (Eq. 10) and chooses
pixels by expected improvement (Eq. 12), and runs until the session holds ITERATIONS trials,
asking about the views in turn except the last; then prints the session's status, saves its
model and applies it to the last view, which the loop never asked about.

    usage: PYTHONPATH=build/python /usr/bin/python3 examples/python/robot_loop.py \\
               [FOLDER] [ITERATIONS]                     (defaults: robot_loop, 12)

Everything lives in FOLDER: the views, the session (grasps.db, the only state that matters) and
the robot's note of the trial it holds (holding.json). Killed at any moment, the program goes on
from there when run again: a trial asked and not tried is tried (a lease that ran out does not
matter: a late tell is still recorded), a trial tried and not acknowledged is told again (a
no-op if the first tell had landed). It makes the same trials as the shell script: the same
pixels, outcomes and features (python/tests/test_example_robot_loop.py compares them).

Environment: OBJECT (default box), VIEWS_COUNT (3); ROBOT_LOOP_DIE_AFTER=ask|try (for tests)
kills the process right after that step of its first iteration, as a crash would.
"""

import json
import os
import signal
import sys

import numpy as np

import smoothbeta as sb
import smoothbeta.vision as vision
from smoothbeta.sim import GroundTruthOptions, ViewTrials, render_view_set

FOLDER = sys.argv[1] if len(sys.argv) > 1 else "robot_loop"
ITERATIONS = int(sys.argv[2]) if len(sys.argv) > 2 else 12
OBJECT = os.environ.get("OBJECT", "box")
VIEWS = int(os.environ.get("VIEWS_COUNT", "3"))
DB = os.path.join(FOLDER, "grasps.db")
HOLD = os.path.join(FOLDER, "holding.json")
VIEWS_DIR = os.path.join(FOLDER, "views")
LEVEL = 0.95  # the credible intervals of the final map, as `smoothbeta predict`'s default


def die_after(step):
    """ROBOT_LOOP_DIE_AFTER: end the process here, once, without any clean-up (a crash)."""
    if os.environ.get("ROBOT_LOOP_DIE_AFTER") == step:
        os.environ.pop("ROBOT_LOOP_DIE_AFTER")
        os.kill(os.getpid(), signal.SIGKILL)


def hold(note):
    """The robot's note, replaced atomically: a crash leaves the old note or the new one."""
    with open(HOLD + ".new", "w") as f:
        json.dump(note, f)
    os.replace(HOLD + ".new", HOLD)


def view_image(view):
    return os.path.join(VIEWS_DIR, f"view{view}.png")


os.makedirs(FOLDER, exist_ok=True)

# 1. The views: small ones, so that the whole loop takes seconds. The ground truth's cache sits
#    in the folder (Python's default is no cache; the command line's is ~/.cache/smoothbeta).
if os.path.exists(os.path.join(VIEWS_DIR, "views.json")):
    views = vision.read_view_set(VIEWS_DIR)
else:
    views = render_view_set(
        OBJECT, VIEWS_DIR, views=VIEWS, hidden=0, width=64, height=48,
        truth=GroundTruthOptions(trials=1, spacing=0.04,
                                 cache_dir=os.path.join(FOLDER, "cache")))

# 2. The session, over every feature of the bank; its standardisation comes from the first
#    image it is asked about.
if os.path.exists(DB):
    session = sb.Session.open(DB)
else:
    session = sb.Session.create(DB, vision.feature_names(), relearn_every=4, seed=1)

robot = ViewTrials()  # the simulated hand; its worlds are built once and kept
workspace = vision.PixelPool()  # the image pool's memory, reused from ask to ask

# 3. The loop. holding.json: {trial, view, row, col} once asked, then "success" once tried.
while True:
    if not os.path.exists(HOLD):
        n = session.status().trials
        if n >= ITERATIONS:
            break
        view = n % (VIEWS - 1)  # the last view is kept for the end
        path = view_image(view)
        # Every second pixel of the image is a candidate; the reservation records the image's
        # path and the pixel, as `session ask --image` does.
        (choice,) = vision.ask_image(session, vision.read_image(path), 1, stride=2, where=path,
                                     workspace=workspace)
        hold({"trial": choice.trial, "view": view, "row": choice.row, "col": choice.col})
        die_after("ask")
    with open(HOLD) as f:
        note = json.load(f)
    if "success" not in note:
        # The robot's side: one grasp at the pixel (here simulated; the trial's id seeds it,
        # so a grasp tried again after a crash is the same grasp).
        result = robot.try_grasp(views, note["view"], note["row"], note["col"],
                                 seed=note["trial"])
        note["success"] = result.success
        hold(note)
        die_after("try")
    session.tell(note["trial"], *((1, 0) if note["success"] else (0, 1)))
    print(f"trial {note['trial']}: view {note['view']}, pixel ({note['row']}, {note['col']}): "
          f"{'success' if note['success'] else 'failure'}")
    os.remove(HOLD)

# 4. What was learned, and where the model would grasp in a view it never saw.
status = session.status()
active = [status.features[k] for k in status.active]
print(f"session {DB}: {status.trials} trials ({status.successes:g} successes, "
      f"{status.failures:g} failures), precisions learned at {status.searched_at} trials; "
      f"{len(active)} active features: {', '.join(active)}; leave-one-out loss "
      f"{status.loss:.6g} ({status.loss_name})")
model = session.model
sb.save_model(os.path.join(FOLDER, "model.sbm"), model, session.metadata())

last = view_image(VIEWS - 1)
image = vision.read_image(last)
# Only the active features are filtered; every pixel is a candidate (stride 1).
pool = vision.ImagePool(model, session.standardization()).compute(image)
posterior = model.posterior(pool.features)
lower, upper = posterior.interval(LEVEL)
mean = posterior.mean()
# The best pixel, by the rule `smoothbeta predict --image` uses by default: the largest lower
# end of the credible interval among the pixels that segmentation (colour alone: no depth
# here) calls the object.
mask = vision.segment_object(image, None)
on_object = mask[pool.roi[1]::pool.stride, pool.roi[0]::pool.stride][:pool.grid_rows, :pool.grid_cols]
best = sb.best_point(posterior, pool.grid_rows, pool.grid_cols, on_object.ravel(), level=LEVEL)
i = best.candidate
pixel = pool.pixel(i)
table = np.stack([posterior.alpha, posterior.beta, mean, posterior.variance(), lower, upper],
                 axis=1).reshape(pool.grid_rows, pool.grid_cols, 6)
os.makedirs(os.path.join(FOLDER, "predict"), exist_ok=True)
np.save(os.path.join(FOLDER, "predict", "posterior.npy"), table)
print(json.dumps({"image": last, "row": pixel.row, "col": pixel.col, "mean": mean[i],
                  "lower": lower[i], "upper": upper[i], "alpha": posterior.alpha[i],
                  "beta": posterior.beta[i], "candidate": i,
                  "grid": [pool.grid_rows, pool.grid_cols]}))
session.close()
