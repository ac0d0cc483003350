#!/usr/bin/env python3
"""Times the closed-loop simulation of the nonlinear Panda (fingers locked), 10 s at 1 kHz, RK4
with one sub-step per period, a predictor observer and the state-feedback controller
u = u0 - K (x_hat - x0) in the loop: ours (luenberger::simulate_plant with the deployed runtime,
the release-built example `time_simulate`) against the same loop written with Pinocchio's `aba`
and numpy, in the same run. Prints both times, the ratio, and how far the final states differ.

The example prints its designs (Ad, Bd, C, L, K, operating point) as JSON, so both loops run
identical gains. Joint damping -d qdot is added to the torque on both sides (Pinocchio's aba has
none, as ours). Set OPENBLAS_NUM_THREADS=1 for a fair single-thread figure.

Run:  OPENBLAS_NUM_THREADS=1 python3 tools/bench_simulate.py [--repeat N]
"""

import argparse
import json
import os
import pathlib
import subprocess
import time

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF = ROOT / "crates" / "luenberger-robot" / "tests" / "data" / "robots" / "panda.urdf"
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


def run_pinocchio(model, data, d, damping):
    ad, bd, c = np.array(d["ad"]), np.array(d["bd"]), np.array(d["c"])
    l, k = np.array(d["l"]), np.array(d["k"])
    xo, uo, yo = np.array(d["op_x"]), np.array(d["op_u"]), np.array(d["op_y"])
    ts, steps = d["ts"], d["steps"]
    n = model.nv
    x = np.array(d["x0"], dtype=float)
    xhat = np.zeros(2 * n)  # deviation estimate (starts at the operating point)

    def f(x, tau):
        q, v = x[:n], x[n:]
        return np.concatenate([v, pin.aba(model, data, q, v, tau - damping * v)])

    for _ in range(steps):
        y = x[:n] - yo
        u = uo - k @ xhat
        xhat = ad @ xhat + bd @ (u - uo) + l @ (y - c @ xhat)
        k1 = f(x, u)
        k2 = f(x + 0.5 * ts * k1, u)
        k3 = f(x + 0.5 * ts * k2, u)
        k4 = f(x + ts * k3, u)
        x = x + ts / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3, help="runs per side; the best is kept")
    args = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "luenberger-robot", "--example", "time_simulate"],
                   cwd=ROOT, check=True)
    exe = pathlib.Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "release" / "examples" / "time_simulate"
    ours = json.loads(subprocess.run([str(exe), "--repeat", str(max(args.repeat, 5))], check=True,
                                     capture_output=True, text=True).stdout)

    full = pin.buildModelFromUrdf(str(URDF))
    model = pin.buildReducedModel(full, [full.getJointId(j) for j in FINGERS], pin.neutral(full))
    data = model.createData()
    damping = np.array(ours["damping"])
    best = float("inf")
    final = None
    for _ in range(args.repeat):
        t = time.perf_counter()
        final = run_pinocchio(model, data, ours, damping)
        best = min(best, time.perf_counter() - t)
    diff = float(np.max(np.abs(final - np.array(ours["final_state"]))))
    print(json.dumps({
        "robot": "panda (fingers locked), nv = %d" % model.nv,
        "loop": "%d steps at %g s, RK4 1 sub-step, predictor observer + state feedback" % (ours["steps"], ours["ts"]),
        "pinocchio": pin.__version__,
        "numpy": np.__version__,
        "ours_best_s": round(ours["best_s"], 5),
        "pinocchio_numpy_best_s": round(best, 4),
        "ratio_pinocchio_over_ours": round(best / ours["best_s"], 2),
        "max_abs_final_state_difference": diff,
    }, indent=1))


if __name__ == "__main__":
    main()
