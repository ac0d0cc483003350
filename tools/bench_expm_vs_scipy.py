#!/usr/bin/env python3
"""Times luenberger's expm and ZOH discretize against scipy.linalg.expm and
scipy.signal.cont2discrete on the same matrices, in the same run, and prints time ratios and
accuracy differences.

Matrices: seeded Gaussian / sqrt(n) (so ||A||_2 is about 2), B with n/2 columns, C with 2 rows,
Ts = 0.05, for n = 4, 14, 50, 200. Accuracy: relative 1-norm difference between our result and
scipy's (they are independent implementations of the same algorithm family) and, for n <= 50,
each against a 40-digit mpmath reference.

Both sides report the best per-call time over several batches (timeit-style minimum), which is
the figure least disturbed by other load on the machine. The Rust side is the release-built
example crates/luenberger/examples/expm_timing.rs. scipy runs with OPENBLAS_NUM_THREADS=1
(set below, before numpy is imported).

Run from the repository root: /work/venv/bin/python tools/bench_expm_vs_scipy.py [--rounds 3]
[--native]. With --native the Rust side is built with RUSTFLAGS="-C target-cpu=native" (AVX2/FMA or
AVX-512 in our own kernels, as OpenBLAS picks at run time) into target/native, so the default
build's artefacts are not invalidated; without it, the default x86-64 target (SSE2 in our own
kernels; matrixmultiply, used for n > 16, detects AVX2/AVX-512 at run time either way).
"""
import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse
import json
import subprocess
import sys
import tempfile
import timeit

import numpy as np
import scipy
import scipy.linalg as sla
import scipy.signal as ss

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def best_time(f, min_batch=0.02, batches=7):
    f()
    t = timeit.timeit(f, number=1)
    reps = max(1, int(min_batch / max(t, 1e-9)))
    return min(timeit.repeat(f, number=reps, repeat=batches)) / reps


def rel1(x, r):
    return float(np.linalg.norm(np.asarray(x) - r, 1) / np.linalg.norm(r, 1))


def mp_reference(a):
    try:
        import mpmath as mp
    except ImportError:
        return None
    mp.mp.dps = 40
    e = mp.expm(mp.matrix(a.tolist()))
    return np.array([[float(e[i, j]) for j in range(a.shape[1])] for i in range(a.shape[0])])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds; the best is kept")
    ap.add_argument("--sizes", default="4,14,50,200")
    ap.add_argument("--native", action="store_true", help="build the Rust side with -C target-cpu=native")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    rng = np.random.default_rng(20261213)
    cases = []
    for n in sizes:
        m = max(n // 2, 1)
        a = rng.standard_normal((n, n)) / np.sqrt(n)
        cases.append({"n": n, "a": a, "b": rng.standard_normal((n, m)), "c": rng.standard_normal((2, n)), "ts": 0.05})
    tmp = tempfile.NamedTemporaryFile("w", suffix=".json", delete=False)
    json.dump([{k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in c.items()} for c in cases], tmp)
    tmp.close()
    env = dict(os.environ)
    target = os.path.join(ROOT, "target")
    if args.native:
        target = os.path.join(ROOT, "target", "native")
        env["RUSTFLAGS"] = (env.get("RUSTFLAGS", "") + " -C target-cpu=native").strip()
        env["CARGO_TARGET_DIR"] = target
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "luenberger", "--example", "expm_timing"], cwd=ROOT, check=True, env=env)
    exe = os.path.join(target, "release", "examples", "expm_timing")

    best = {c["n"]: {"ours_expm": np.inf, "ours_zoh": np.inf, "scipy_expm": np.inf, "scipy_zoh": np.inf} for c in cases}
    ours_results = None
    for _ in range(args.rounds):
        out = subprocess.run([exe, tmp.name], capture_output=True, text=True, check=True)
        ours_results = {r["n"]: r for r in json.loads(out.stdout)}
        for c in cases:
            n = c["n"]
            d = np.zeros((2, c["b"].shape[1]))
            best[n]["ours_expm"] = min(best[n]["ours_expm"], ours_results[n]["expm_seconds"])
            best[n]["ours_zoh"] = min(best[n]["ours_zoh"], ours_results[n]["zoh_seconds"])
            best[n]["scipy_expm"] = min(best[n]["scipy_expm"], best_time(lambda: sla.expm(c["a"])))
            best[n]["scipy_zoh"] = min(best[n]["scipy_zoh"], best_time(lambda: ss.cont2discrete((c["a"], c["b"], c["c"], d), c["ts"], method="zoh")))
    os.unlink(tmp.name)

    build = "target-cpu=native" if args.native else "default target"
    print(f"scipy {scipy.__version__}, numpy {np.__version__}, OPENBLAS_NUM_THREADS=1; ours: {build}; best of {args.rounds} rounds")
    print(f"{'n':>4} {'expm ours':>11} {'scipy':>11} {'scipy/ours':>10} | {'ZOH ours':>11} {'scipy':>11} {'scipy/ours':>10} | "
          f"{'|ours-scipy|':>12} {'ours err':>9} {'scipy err':>9}")
    rows = []
    for c in cases:
        n = c["n"]
        b = best[n]
        e_ours = np.array(ours_results[n]["expm"])
        e_sp = sla.expm(c["a"])
        ad, bd, *_ = ss.cont2discrete((c["a"], c["b"], c["c"], np.zeros((2, c["b"].shape[1]))), c["ts"], method="zoh")
        zoh_diff = max(rel1(ours_results[n]["ad"], ad), rel1(ours_results[n]["bd"], bd))
        ref = mp_reference(c["a"]) if n <= 50 else None
        err_ours = rel1(e_ours, ref) if ref is not None else float("nan")
        err_sp = rel1(e_sp, ref) if ref is not None else float("nan")
        diff = rel1(e_ours, e_sp)
        row = dict(n=n, **{k: float(v) for k, v in b.items()}, expm_ratio=b["scipy_expm"] / b["ours_expm"],
                   zoh_ratio=b["scipy_zoh"] / b["ours_zoh"], expm_rel_diff=diff, zoh_rel_diff=zoh_diff,
                   ours_err=err_ours, scipy_err=err_sp)
        rows.append(row)
        print(f"{n:>4} {b['ours_expm']*1e6:>9.2f}us {b['scipy_expm']*1e6:>9.2f}us {row['expm_ratio']:>10.2f} | "
              f"{b['ours_zoh']*1e6:>9.2f}us {b['scipy_zoh']*1e6:>9.2f}us {row['zoh_ratio']:>10.2f} | "
              f"{diff:>12.1e} {err_ours:>9.1e} {err_sp:>9.1e}")
    print("(ZOH max rel. difference ours vs scipy over Ad, Bd: " + ", ".join(f"n={r['n']}: {r['zoh_rel_diff']:.1e}" for r in rows) + ")")
    json.dump(rows, sys.stderr)
    print(file=sys.stderr)


if __name__ == "__main__":
    main()
