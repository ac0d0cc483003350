#!/usr/bin/env python3
"""Times luenberger's DARE against scipy.linalg.solve_discrete_are on the same problems, in the
same run, and prints time ratios and residuals.

Problems: seeded Gaussian A scaled to spectral radius 1.1 (some unstable modes), B with
max(1, n/4) columns, Q = I, R = I, for n = 4, 8, 14, 30, 50, 100, 200. Both sides report the best
per-call wall-clock time over several batches (timeit-style minimum) and a per-call CPU time
(Rust: the mean over the batches from /proc/self/schedstat; Python: the minimum of
time.process_time over the batches), the latter being the figure a shared, loaded machine
distorts least. The Rust side is the release-built
example crates/luenberger/examples/riccati_timing.rs. scipy runs with OPENBLAS_NUM_THREADS=1
(set below, before numpy is imported). The residual is the same scaled DARE residual for both
(||Res||_F / (||Q||_F + ||X||_F + ||A^T X A||_F + ||(A^T X B) K||_F)).

Run from the repository root: python3 tools/bench_riccati.py [--sizes 4,8,14,200]
"""
import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse
import json
import subprocess
import tempfile
import time
import timeit

import numpy as np
import scipy
import scipy.linalg as sla

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def best_time(f, min_batch=0.05, batches=5, timer=time.perf_counter):
    f()
    t = timeit.timeit(f, number=1)
    reps = max(1, int(min_batch / max(t, 1e-9)))
    return min(timeit.repeat(f, number=reps, repeat=batches, timer=timer)) / reps


def residual(a, b, q, r, x):
    xa = x @ a
    atxa = a.T @ xa
    bxa = b.T @ xa
    k = np.linalg.solve(r + b.T @ x @ b, bxa)
    quad = bxa.T @ k
    res = atxa - x - quad + q
    return float(np.linalg.norm(res) / (np.linalg.norm(q) + np.linalg.norm(x) + np.linalg.norm(atxa)
                                        + np.linalg.norm(quad)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="4,8,14,30,50,100,200")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    rng = np.random.default_rng(14)
    cases = []
    for n in sizes:
        a = rng.standard_normal((n, n))
        a *= 1.1 / max(abs(np.linalg.eigvals(a)))
        m = max(1, n // 4)
        b = rng.standard_normal((n, m))
        cases.append({"n": n, "a": a.tolist(), "b": b.tolist(), "q": np.eye(n).tolist(), "r": np.eye(m).tolist()})
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(cases, f)
        path = f.name
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "luenberger", "--example", "riccati_timing"],
                   cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "examples", "riccati_timing")
    ours = json.loads(subprocess.run([exe, path], capture_output=True, text=True, check=True).stdout)
    os.unlink(path)
    print(f"numpy {np.__version__}, scipy {scipy.__version__}, OPENBLAS_NUM_THREADS=1")
    print(f"load average before the run: {os.getloadavg()[0]:.2f} (1 min) on {os.cpu_count()} cores")
    print("wall: best wall-clock time per call; cpu: CPU time per call (ours: mean over the batches,")
    print("scipy: best batch; a loaded machine inflates it much less); ratio = scipy / ours")
    print(f"{'n':>4} {'m':>3} {'ours wall':>10} {'scipy wall':>11} {'ratio':>7} {'ours cpu':>9} {'scipy cpu':>10} "
          f"{'ratio':>7} {'res ours':>9} {'res scipy':>9} {'rel diff':>8} {'steps':>5}   [us]")
    for case, o in zip(cases, ours):
        a, b, q, r = (np.array(case[k]) for k in ("a", "b", "q", "r"))
        xs = sla.solve_discrete_are(a, b, q, r)
        ts = best_time(lambda: sla.solve_discrete_are(a, b, q, r))
        tsc = best_time(lambda: sla.solve_discrete_are(a, b, q, r), timer=time.process_time)
        if "error" in o:
            print(f"{case['n']:>4} ours failed: {o['error']}")
            continue
        x = np.array(o["x"])
        diff = float(np.abs(x - xs).max() / np.abs(xs).max())
        oc = o.get("cpu_seconds")
        cpu = f"{oc * 1e6:>9.1f} {tsc * 1e6:>10.1f} {tsc / oc:>6.1f}x" if oc else f"{'-':>9} {tsc * 1e6:>10.1f} {'-':>7}"
        print(f"{case['n']:>4} {b.shape[1]:>3} {o['seconds'] * 1e6:>10.1f} {ts * 1e6:>11.1f} {ts / o['seconds']:>6.1f}x "
              f"{cpu} {residual(a, b, q, r, x):>9.1e} {residual(a, b, q, r, xs):>9.1e} {diff:>8.1e} "
              f"{o['iterations']:>3}+{o['refinement_steps']}")


if __name__ == "__main__":
    main()
