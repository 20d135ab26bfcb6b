#!/usr/bin/env python3
"""The kinematic balance of keyframed actions: for every 30 Hz frame of each action file, the
zero moment point of the clip's own motion (eqs. 2.11-2.12, the clip's accelerations) against
the support polygon of the feet the clip puts on the ground (2.3.3).  Dynamic control (2.5) can
move the ZMP only a few centimetres; an action whose ZMP leaves the stance sole by more while a
foot flies tips its figure over (docs/reactions.md, session 7).  Prints the worst margin (m,
negative: outside) per file, and every frame with -v.  Run from the repo root:
    .venv/bin/python tools/check_action_balance.py data/actions/kick.json [-v]
"""

import sys

import numpy as np

from kinedyn import core
from kinedyn.paths import DEFAULT_MODEL


def margin(polygon, point) -> float:
    """Signed distance of `point` inside the convex `polygon` ((k, 2), ground (x, z))."""
    c = core.closest_point_in_polygon(polygon, point)
    if not c["inside"]:
        return -c["distance"]
    n = len(polygon)
    if n < 3:
        return 0.0
    d = []
    for i in range(n):
        p0, p1 = polygon[i], polygon[(i + 1) % n]
        e = p1 - p0
        d.append(abs(np.dot(point - p0, np.array([e[1], -e[0]]) / np.linalg.norm(e))))
    return min(d)


def main(argv) -> int:
    verbose = "-v" in argv
    paths = [a for a in argv if a != "-v"]
    if not paths:
        print(__doc__)
        return 2
    model = core.Model.load(str(DEFAULT_MODEL))
    ws = core.DynamicsWorkspace(model)
    for path in paths:
        clip = core.load_keyframed_action(path, model)
        worst, worst_t = np.inf, 0.0
        for t in np.arange(0.0, clip.t_total + 1e-9, 1.0 / 30.0):
            s = clip.sample(t)
            q = np.concatenate([s["root_position"], s["root_orientation"], s["q"]])
            v = np.concatenate([s["root_linear_velocity"], s["root_angular_velocity"], s["qd"]])
            a = np.concatenate([s["root_linear_acceleration"], s["root_angular_acceleration"], s["qdd"]])
            b = core.balance(model, ws, q, v, a)
            polygon = np.asarray(b["polygon"])
            zmp = np.asarray(b["zmp"]["point"])
            m = margin(polygon, zmp) if len(polygon) else -np.inf
            if m < worst:
                worst, worst_t = m, t
            if verbose:
                print(f"{path} t {t:.2f} zmp ({zmp[0]:+.3f}, {zmp[1]:+.3f}) margin {m:+.3f} m")
        print(f"{path}: worst ZMP margin {worst:+.3f} m at t = {worst_t:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
