#!/usr/bin/env python3
"""Times pinocchio.computeABADerivatives against luenberger-robot's aba_derivatives on the same
configurations, in the same run, and prints the ratio.

Robot: the Panda with its finger joints locked at 0 (Pinocchio: buildReducedModel). Ours: the
release-built example `time_derivatives`, which loads the same URDF, reads the same
configurations from a temporary JSON file and prints its timings as JSON.

Pinocchio is timed from Python, so its figure includes the Python call overhead of one binding
call (measured separately below on pinocchio.neutral, a near-empty binding call, and printed).

Run:  /work/venv/bin/python tools/bench_pinocchio.py [--passes N]
"""

import argparse
import json
import pathlib
import subprocess
import tempfile
import time

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
URDF = ROOT / "crates" / "luenberger-robot" / "tests" / "data" / "robots" / "panda.urdf"
FINGERS = ("panda_finger_joint1", "panda_finger_joint2")


def best_of(fn, passes, calls_per_pass, rounds=20):
    """Minimum over `rounds` rounds of the mean time per call (ns), each round `passes` passes
    over the configurations. The Rust side does the same (minimum over 20 chunks): the machine is
    shared, and a short round often runs undisturbed."""
    best = float("inf")
    for _ in range(rounds):
        t = time.perf_counter()
        fn(passes)
        best = min(best, (time.perf_counter() - t) / (passes * calls_per_pass) * 1e9)
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--passes", type=int, default=10, help="passes over the configurations per timed round")
    ap.add_argument("--configs", type=int, default=24)
    args = ap.parse_args()

    full = pin.buildModelFromUrdf(str(URDF))
    model = pin.buildReducedModel(full, [full.getJointId(j) for j in FINGERS], pin.neutral(full))
    data = model.createData()
    rng = np.random.default_rng(7)
    lo, hi = model.lowerPositionLimit, model.upperPositionLimit
    qs = [rng.uniform(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo)) for _ in range(args.configs)]
    vs = [rng.uniform(-2, 2, model.nv) for _ in range(args.configs)]
    taus = [rng.uniform(-5, 5, model.nv) for _ in range(args.configs)]

    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump({"q": [q.tolist() for q in qs], "v": [v.tolist() for v in vs], "tau": [t.tolist() for t in taus]}, f)
        cfg = f.name

    subprocess.run(
        ["cargo", "build", "--release", "-q", "-p", "luenberger-robot", "--example", "time_derivatives"],
        cwd=ROOT,
        check=True,
    )
    exe = ROOT / "target" / "release" / "examples" / "time_derivatives"

    def pin_loop(passes):
        for _ in range(passes):
            for q, v, t in zip(qs, vs, taus):
                pin.computeABADerivatives(model, data, q, v, t)

    def overhead_loop(passes):
        for _ in range(passes):
            for _q in qs:
                pin.neutral(model)

    passes = args.passes
    pin_ns = best_of(pin_loop, passes, len(qs))
    overhead_ns = best_of(overhead_loop, passes, len(qs))
    out = subprocess.run([str(exe), str(URDF), cfg, "--lock-fingers", "--repeat", str(20 * passes)],
                         check=True, capture_output=True, text=True)
    ours = json.loads(out.stdout)
    pin_ns2 = best_of(pin_loop, passes, len(qs))  # again, after ours, in case the load changed
    pin_best = min(pin_ns, pin_ns2)
    result = {
        "robot": "panda (fingers locked), nv = %d" % model.nv,
        "pinocchio": pin.__version__,
        "configurations": len(qs),
        "pinocchio_computeABADerivatives_ns": round(pin_best, 1),
        "python_binding_call_overhead_ns (pinocchio.neutral)": round(overhead_ns, 1),
        "ours_aba_derivatives_ns": ours["aba_derivatives_ns"],
        "ours_linearize_ns": ours["linearize_ns"],
        "ratio_ours_over_pinocchio": round(ours["aba_derivatives_ns"] / pin_best, 3),
        "ratio_ours_over_pinocchio_minus_overhead": round(ours["aba_derivatives_ns"] / max(pin_best - overhead_ns, 1.0), 3),
    }
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
