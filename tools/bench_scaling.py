#!/usr/bin/env python3
"""Scaling of the analyses and placements with the number of states (issue #16).

Times luenberger's `observability`, `controllability` and `place` (Robust and Schur) at
n = 50 ... 1000 on seeded random problems (A = randn(n, n) / sqrt(n), B and C with m = p = 2 columns
and rows, real poles -1 - k/n), and in the same run SLICOT SB01BD (python-control `place_varga`)
and scipy's `place_poles` (YT) where they apply; for the analyses, SLICOT's staircase AB01ND
(slycot; a verdict without per-mode margins) and numpy's `eigvals(A)` (a floor for any per-mode
analysis). The Rust side is the release-built example
crates/luenberger/examples/scaling_timing.rs, one call per problem, wall and CPU time. scipy and
SLICOT run with OPENBLAS_NUM_THREADS=1 (set below, before numpy is imported); the Rust PBH test
evaluates the modes on rayon's threads, and from 96 joints the linearization runs its column
blocks on them (CPU time is reported too).

It also times the robot linearization of serial chains of 10 ... 1000 links (n = 2 x links
states): luenberger-robot's `linearize` on a loaded model and the whole call from URDF text
(the release-built example crates/luenberger-robot/examples/time_linearize_chain.rs, best of 3),
and in the same run Pinocchio's computeABADerivatives plus the assembly of the same A and B in
numpy (best of 3). `--pinocchio-max` (default 300) caps the chains Pinocchio runs on: its
`createData` on a 300-link chain took 1.7 GB here (its per-joint buffers are as wide as the
model), and on the 1000-link chain the process was killed for lack of memory (24 GB machine).

Prints each curve's times and its log-log slope (least squares over the sizes measured), and
writes a plot of time against n (scaling.png) when matplotlib is installed.

Run from the repository root:
    python3 tools/bench_scaling.py [--sizes 50,100,200,300,500,1000] [--place-sizes 50,...,1000]
        [--m 2] [--scipy-max 100] [--links 10,30,100,300,1000] [--pinocchio-max 300]
        [--plot scaling.png]
        [--write-cases FILE]

`--write-cases FILE` writes the seeded problems in the example's input format and stops, so that
`target/release/examples/scaling_timing FILE` can be rerun on them alone. An empty `--sizes ""`
skips the analyses (or `--place-sizes ""` the placements).

`--scipy-max` caps the sizes at which scipy's YT runs. Its cost grows faster than n³, and its
update loop is Python code: on these problems it took 20 s of CPU at n = 50 and 174 s at
n = 100 (17 Dec 2026, load 6-7), and at 300 states it had not finished after about 15 minutes,
so the default cap is 100. Each Rust call and each reference runs once. The load average is printed before and after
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

from chain_urdf import chain_urdf

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def problem(n, m, rng):
    a = rng.standard_normal((n, n)) / np.sqrt(n)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((m, n))
    poles = np.array([-1.0 - k / n for k in range(n)])
    return a, b, c, poles


def pinocchio_linearize(links, repeats=3):
    """Best wall and CPU time per call of Pinocchio's linearization of the chain at q_i = 0.3 sin i,
    v = 0, tau = g(q): computeABADerivatives and the assembly of the continuous A (2n x 2n, with
    the joint damping) and B (2n x n) in numpy, which is what luenberger's `linearize` returns.
    None when Pinocchio is not installed."""
    try:
        import pinocchio as pin
    except ImportError:
        return None
    model = pin.buildModelFromXML(chain_urdf(links))
    data = model.createData()
    n = model.nv
    q = 0.3 * np.sin(np.arange(n, dtype=float))
    v = np.zeros(n)
    tau = pin.rnea(model, data, q, v, v)
    damping = np.full(n, 0.1)

    def call():
        ddq_dq, ddq_dv, minv = pin.computeABADerivatives(model, data, q, v, tau)
        a = np.zeros((2 * n, 2 * n))
        a[:n, n:] = np.eye(n)
        a[n:, :n] = ddq_dq
        a[n:, n:] = ddq_dv - minv * damping  # the viscous term -M^-1 D, as ours
        b = np.zeros((2 * n, n))
        b[n:, :] = minv
        return a, b

    best_w = best_c = float("inf")
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        call()
        best_w, best_c = min(best_w, time.perf_counter() - t0), min(best_c, time.process_time() - c0)
    return best_w, best_c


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
    ap.add_argument("--scipy-max", type=int, default=100, help="largest n for scipy's YT")
    ap.add_argument("--plot", default="scaling.png", help="where to write the plot")
    ap.add_argument("--links", default="10,30,100,300,1000",
                    help="chain lengths for the linearization curve (empty: none)")
    ap.add_argument("--pinocchio-max", type=int, default=300, help="longest chain Pinocchio is run on")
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
    links = [int(s) for s in args.links.split(",") if s.strip()]
    if links:
        # Linearization of chains (n = 2 x links states): ours from the release-built example
        # (best of 3 runs, a loaded model; and the whole call with the URDF parsed from text),
        # Pinocchio's computeABADerivatives plus the A, B assembly in the same run.
        subprocess.run(["cargo", "build", "--release", "-q", "-p", "luenberger-robot", "--example",
                        "time_linearize_chain"], cwd=ROOT, check=True)
        exe = os.path.join(ROOT, "target", "release", "examples", "time_linearize_chain")
        out = subprocess.run([exe, "--json", *map(str, links)], capture_output=True, text=True, check=True).stdout
        for line in out.splitlines():
            if line.startswith("{"):
                r = json.loads(line)
                curves.setdefault("linearize (loaded model)", []).append(
                    (r["states"], r["linearize_s"], r["linearize_cpu_s"], f"{r['links']} links"))
                curves.setdefault("linearize, URDF text to A, B", []).append(
                    (r["states"], r["whole_s"], r["whole_cpu_s"], f"{r['links']} links"))
        for k in links:
            if k > args.pinocchio_max:
                continue
            ref = pinocchio_linearize(k)
            if ref is not None:
                curves.setdefault("Pinocchio computeABADerivatives + A, B", []).append(
                    (2 * k, ref[0], ref[1], f"{k} links"))
    # References, same problems, same run.
    try:
        import control
        have_control = True
    except ImportError:
        have_control = False
    import scipy.signal
    try:
        import slycot
    except ImportError:
        slycot = None
    for n in sizes:
        # Analysis references: SLICOT's controllability staircase (AB01ND: a verdict and the
        # controllable order, no per-mode margins) and the eigenvalues alone (numpy eigvals, LAPACK
        # DGEEV without vectors), a floor for any analysis that reports per-mode margins.
        a, b, _, _ = problems[n]
        if slycot is not None:
            w, c, ok = timed(lambda: slycot.ab01nd(n, b.shape[1], a.copy(), b.copy()))
            curves.setdefault("SLICOT AB01ND staircase", []).append((n, w, c, "ok" if ok is True else ok))
        w, c, ok = timed(lambda: np.linalg.eigvals(a))
        curves.setdefault("numpy eigvals(A)", []).append((n, w, c, "ok" if ok is True else ok))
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
            if w is None:
                print(f"  n = {n:5d}  {note}")
            else:
                print(f"  n = {n:5d}  wall {w:9.3f} s  CPU {c:9.3f} s  {note}")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("\nmatplotlib is not installed: no plot (pip install -r tools/requirements.txt)")
        return
    robot = [k for k in curves if k.startswith(("linearize", "Pinocchio"))]
    panels = [([k for k in curves if k not in robot], f"analysis and placement: random A/sqrt(n), m = p = {args.m}")]
    if robot:
        panels.append((robot, "linearization of serial chains (n = 2 x links)"))
    fig, axes = plt.subplots(1, len(panels), figsize=(7 * len(panels), 5), squeeze=False)
    for ax, (kinds, title) in zip(axes[0], panels):
        for kind in kinds:
            rows = [r for r in curves[kind] if r[1] and r[1] > 0]
            ax.loglog([r[0] for r in rows], [r[1] for r in rows], "o-", label=kind)
        ax.set_xlabel("states n")
        ax.set_ylabel("wall time [s]")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title(title)
    fig.savefig(args.plot, dpi=120, bbox_inches="tight")
    print(f"\nplot written to {args.plot}")


if __name__ == "__main__":
    main()
