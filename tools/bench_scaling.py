#!/usr/bin/env python3
"""Scaling of the analyses and placements with the number of states (issue #16).

Times luenberger's `observability`, `controllability` and `place` (Robust and Schur) at
n = 50 ... 1000 on seeded random problems (A = randn(n, n) / sqrt(n), B and C with m = p = 2 columns
and rows, real poles -1 - k/n), and in the same run SLICOT SB01BD (python-control `place_varga`)
and scipy's `place_poles` (YT) where they apply. The Rust side is the release-built example
crates/luenberger/examples/scaling_timing.rs, one call per problem, wall and CPU time. scipy and
SLICOT run with OPENBLAS_NUM_THREADS=1 (set below, before numpy is imported); the Rust PBH test
evaluates the modes on rayon's threads (CPU time is reported too).

Prints each curve's times and its log-log slope (least squares over the sizes measured), and
writes a plot of time against n (scaling.png) when matplotlib is installed.

Run from the repository root:
    python3 tools/bench_scaling.py [--sizes 50,100,200,300,500,1000] [--place-sizes 50,...,1000]
        [--m 2] [--scipy-max 200] [--plot scaling.png] [--write-cases FILE]

`--write-cases FILE` writes the seeded problems in the example's input format and stops, so that
`target/release/examples/scaling_timing FILE` can be rerun on them alone. An empty `--sizes ""`
skips the analyses (or `--place-sizes ""` the placements).

`--scipy-max` caps the sizes at which scipy's YT runs. Its cost grows faster than n³, and its
update loop is Python code. At 300 states it had not finished after about 15 minutes here
(load 3-9; the whole reference process had used 8.5 minutes of CPU), so the default cap is
200. Each Rust call and each reference runs once. The load average is printed before and after
(the machine may be shared).
"""
import os

os.environ["OPENBLAS_NUM_THREADS"] = "1"
os.environ["OMP_NUM_THREADS"] = "1"

import argparse
import json
import subprocess
import tempfile
import time

import numpy as np

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def problem(n, m, rng):
    a = rng.standard_normal((n, n)) / np.sqrt(n)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((m, n))
    poles = np.array([-1.0 - k / n for k in range(n)])
    return a, b, c, poles


def slope(ns, ts):
    pts = [(np.log(n), np.log(t)) for n, t in zip(ns, ts) if t and t > 0]
    if len(pts) < 2:
        return float("nan")
    x, y = np.array(pts).T
    return float(np.polyfit(x, y, 1)[0])


def timed(f):
    c0, t0 = time.process_time(), time.perf_counter()
    try:
        f()
        ok = True
    except Exception as e:  # noqa: BLE001 - a failed reference is reported, not fatal
        ok = str(e)[:60]
    return time.perf_counter() - t0, time.process_time() - c0, ok


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", default="50,100,200,300,500,1000")
    ap.add_argument("--place-sizes", default="50,100,200,300,500,1000")
    ap.add_argument("--m", type=int, default=2, help="inputs = outputs of the random problems")
    ap.add_argument("--scipy-max", type=int, default=200, help="largest n for scipy's YT")
    ap.add_argument("--plot", default="scaling.png", help="where to write the plot")
    ap.add_argument("--write-cases", metavar="FILE",
                    help="write the problems as the example's JSON input to FILE and stop (no timing)")
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s.strip()]
    place_sizes = [int(s) for s in args.place_sizes.split(",") if s.strip()]
    rng = np.random.default_rng(16)
    problems = {n: problem(n, args.m, rng) for n in sorted(set(sizes) | set(place_sizes))}
    cases = []
    for n, (a, b, c, poles) in problems.items():
        kinds = (["observability", "controllability"] if n in sizes else []) + (
            ["place_robust", "place_schur"] if n in place_sizes else [])
        for kind in kinds:
            cases.append({"n": n, "kind": kind, "a": a.tolist(), "b": b.tolist(), "c": c.tolist(),
                          "poles": [[p, 0.0] for p in poles]})
    if args.write_cases:
        with open(args.write_cases, "w") as f:
            json.dump(cases, f)
        print(f"{len(cases)} cases written to {args.write_cases}")
        return
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(cases, f)
        path = f.name
    load_before = os.getloadavg()
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "luenberger", "--example", "scaling_timing"],
                   cwd=ROOT, check=True)
    exe = os.path.join(ROOT, "target", "release", "examples", "scaling_timing")
    ours = json.loads(subprocess.run([exe, path], capture_output=True, text=True, check=True).stdout)
    os.unlink(path)
    curves = {}
    for r in ours:
        curves.setdefault(r["kind"], []).append((r["n"], r.get("seconds"), r.get("cpu_seconds"),
                                                 r.get("error") or r.get("status")))
    # References, same problems, same run.
    try:
        import control
        have_control = True
    except ImportError:
        have_control = False
    import scipy.signal
    for n in place_sizes:
        a, b, _, poles = problems[n]
        if have_control:
            w, c, ok = timed(lambda: control.place_varga(a, b, poles))
            curves.setdefault("SB01BD (place_varga)", []).append((n, w, c, "ok" if ok is True else ok))
        # scipy's YT needs each pole at most rank(B) times: distinct real poles are fine.
        if n > args.scipy_max:
            continue
        w, c, ok = timed(lambda: scipy.signal.place_poles(a, b, poles, method="YT"))
        curves.setdefault("scipy place_poles (YT)", []).append((n, w, c, "ok" if ok is True else ok))
    print(f"numpy {np.__version__}, scipy {scipy.__version__}, OPENBLAS_NUM_THREADS=1, m = p = {args.m}")
    print(f"load average before: {load_before}, after: {os.getloadavg()}")
    for kind, rows in curves.items():
        ns = [r[0] for r in rows]
        print(f"\n{kind}: log-log slope {slope(ns, [r[1] for r in rows]):.2f} (wall), "
              f"{slope(ns, [r[2] for r in rows]):.2f} (CPU)")
        for n, w, c, note in rows:
            print(f"  n = {n:5d}  wall {w:9.3f} s  CPU {c:9.3f} s  {note}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("\nmatplotlib is not installed: no plot (pip install -r tools/requirements.txt)")
        return
    fig, ax = plt.subplots(figsize=(7, 5))
    for kind, rows in curves.items():
        ax.loglog([r[0] for r in rows], [r[1] for r in rows], "o-", label=kind)
    ax.set_xlabel("states n")
    ax.set_ylabel("wall time [s]")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    ax.set_title(f"random A/sqrt(n), m = p = {args.m}")
    fig.savefig(args.plot, dpi=120, bbox_inches="tight")
    print(f"\nplot written to {args.plot}")


if __name__ == "__main__":
    main()
