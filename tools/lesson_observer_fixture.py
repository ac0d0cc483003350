#!/usr/bin/env python3
"""Reference data for the lesson's 2-DOF observer experiment (observer-design-lesson.txt, section 6).

Reproduces the lesson's Python program with scipy: two decoupled damped double integrators
(d = 1, b = 5), ZOH at Ts = 1 ms via the block exponential, observer poles {0.3, 0.35, 0.4, 0.45}
placed with scipy.signal.place_poles on the dual pair (Ad^T, C^T), then 1000 steps from
x0 = [0.1, 0, -0.2, 0] (lesson order), x_hat0 = 0, u = 0.

The lesson orders the state per joint, [q1, qd1, q2, qd2]; luenberger orders it [q; qd] =
[q1, q2, qd1, qd2]. The matrices are written in our order (P x with the permutation below) and
the permutation is stored, so the Rust test needs no reordering.

Run: /work/venv/bin/python tools/lesson_observer_fixture.py
Writes crates/luenberger-runtime/tests/data/lesson_2dof.json.
"""
import datetime
import json
import pathlib

import numpy as np
import scipy
from scipy.linalg import expm
from scipy.signal import place_poles

d, b, ts = 1.0, 5.0, 0.001
# Lesson order [q1, qd1, q2, qd2].
Ac = np.array([[0, 1, 0, 0], [0, -d, 0, 0], [0, 0, 0, 1], [0, 0, 0, -d]], dtype=float)
Bc = np.array([[0, 0], [b, 0], [0, 0], [0, b]], dtype=float)
Cc = np.array([[1, 0, 0, 0], [0, 0, 1, 0]], dtype=float)
blk = np.zeros((6, 6))
blk[:4, :4] = Ac
blk[:4, 4:] = Bc
e = expm(blk * ts)
Ad_l, Bd_l = e[:4, :4], e[:4, 4:]
poles = np.array([0.3, 0.35, 0.4, 0.45])
pp = place_poles(Ad_l.T, Cc.T, poles)
Ld_l = pp.gain_matrix.T

# The lesson's experiment, in its own order.
x_true = np.array([0.1, 0.0, -0.2, 0.0])
x_hat = np.zeros(4)
u = np.zeros(2)
for _ in range(1000):
    x_true = Ad_l @ x_true + Bd_l @ u
    y = Cc @ x_true
    x_hat = Ad_l @ x_hat + Bd_l @ u + Ld_l @ (y - Cc @ x_hat)

# perm[i] = lesson index of our state i: ours [q1, q2, qd1, qd2] = lesson [0, 2, 1, 3].
perm = [0, 2, 1, 3]
P = np.eye(4)[perm]
Ad, Bd, C, Ld = P @ Ad_l @ P.T, P @ Bd_l, Cc @ P.T, P @ Ld_l
achieved = np.sort(np.linalg.eigvals(Ad - Ld @ C).real)

out = {
    "provenance": {
        "script": "tools/lesson_observer_fixture.py",
        "date": datetime.date.today().isoformat(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "method": "scipy.signal.place_poles(Ad.T, C.T, poles) (default method YT), L = K.T",
        "source": "observer-design-lesson.txt section 6 (2-DOF damped double integrators)",
        "state_order": "ours [q1, q2, qd1, qd2]; lesson [q1, qd1, q2, qd2]; perm maps ours -> lesson",
    },
    "perm_ours_to_lesson": perm,
    "ts": ts,
    "ad": Ad.tolist(),
    "bd": Bd.tolist(),
    "c": C.tolist(),
    "observer_gain": Ld.tolist(),
    "requested_poles": poles.tolist(),
    "achieved_poles": achieved.tolist(),
    "x0_lesson_order": [0.1, 0.0, -0.2, 0.0],
    "x0": (P @ np.array([0.1, 0.0, -0.2, 0.0])).tolist(),
    "steps": 1000,
    "scipy_final_x_true": (P @ x_true).tolist(),
    "scipy_final_error": (P @ (x_true - x_hat)).tolist(),
}
path = pathlib.Path(__file__).resolve().parents[1] / "crates/luenberger-runtime/tests/data/lesson_2dof.json"
path.write_text(json.dumps(out, indent=2) + "\n")
print(f"wrote {path}")
print("L (ours) =", Ld)
print("final error (scipy) =", out["scipy_final_error"])
