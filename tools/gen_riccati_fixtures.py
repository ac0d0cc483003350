#!/usr/bin/env python3
"""Generates crates/luenberger/tests/data/riccati_cases.json: Riccati, LQR and Kalman anchors.

For every case the script stores the problem and the answers of the independent anchors:
* scipy.linalg.solve_discrete_are / solve_continuous_are (QZ on the extended pencil),
* python-control dare / care with method="slycot" (SLICOT SB02OD/SG02AD),
* python-control dlqr / lqr (gain K, solution S, closed-loop poles E),
* python-control dlqe / lqe (gain L, covariance P, poles E) on the estimator data (A, G, C, QN, RN).

Cases:
* random_*: seeded random stabilizable and detectable systems, n = 2 ... 50, with and without the
  cross term S (the joint weight [[Q, S], [S^T, R]] is positive definite by construction);
* sb02od_example: the SLICOT SB02OD documentation example (reference-cases T6.7, double
  integrator, Q = I, R = 1; X = [[sqrt 3, 1], [1, sqrt 3]]);
* ill_*: constructed ill-conditioned problems of the kinds the SB02OD/SG02AD test data and the
  CAREX/DAREX collections exercise: singular A, nearly singular R (cheap control), a nearly
  unstabilizable unstable mode, badly scaled states, a closed-loop pole near the boundary.
  (They are built here, not copied from the SLICOT benchmark files.)

Run from the repository root: python3 tools/gen_riccati_fixtures.py
"""
import datetime
import json
import os
import sys

import numpy as np
import scipy
import scipy.linalg as sla
import control
import slycot

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
OUT = os.path.join(ROOT, "crates", "luenberger", "tests", "data", "riccati_cases.json")


def rows(m):
    return np.atleast_2d(np.asarray(m, dtype=float)).tolist()


def cplx(v):
    return [[float(np.real(z)), float(np.imag(z))] for z in np.asarray(v).ravel()]


def random_case(rng, n, m, p, cross, discrete):
    a = rng.standard_normal((n, n)) / np.sqrt(n)
    if discrete:
        # Spectral radius 1.1: some unstable modes, nothing wild.
        a *= 1.1 / max(abs(np.linalg.eigvals(a)))
    else:
        # Rightmost eigenvalue at Re = 0.2: a few unstable modes, nothing wild.
        a -= (max(np.linalg.eigvals(a).real) - 0.2) * np.eye(n)
    # Single-input control of many unstable modes is ill-conditioned by nature (Krylov); keep the
    # random cases well posed with about one input per ten states.
    m = max(m, n // 10)
    p = max(p, n // 10)  # the same for the outputs of the dual (Kalman) problem
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((p, n))
    z = rng.standard_normal((n + m, n + m + 2))
    joint = z @ z.T / (n + m) + 0.1 * np.eye(n + m)
    q = joint[:n, :n]
    r = joint[n:, n:]
    s = joint[:n, n:] if cross else None
    if not cross:
        q = c.T @ c + 0.01 * np.eye(n)
    g = rng.standard_normal((n, max(1, n // 2)))
    qn = np.eye(g.shape[1]) * 0.5
    rn = np.eye(p) * 0.1 + 0.05 * np.ones((p, p))
    return dict(a=a, b=b, c=c, q=q, r=r, s=s, g=g, qn=qn, rn=rn)


def ill_cases():
    out = []
    # Singular A (a delay and an integrator), discrete and continuous.
    a = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    b = np.array([[0.0], [0.0], [1.0]])
    c = np.array([[1.0, 0.0, 0.0]])
    base = dict(a=a, b=b, c=c, q=np.diag([1.0, 0.0, 0.0]), r=np.array([[1.0]]), s=None,
                g=np.eye(3), qn=np.eye(3), rn=np.array([[1.0]]))
    out.append(("ill_singular_a", base))
    # Cheap control: R = 1e-8.
    a = np.array([[1.0, 0.5], [0.0, 0.9]])
    case = dict(a=a, b=np.array([[0.0], [1.0]]), c=np.array([[1.0, 0.0]]), q=np.eye(2),
                r=np.array([[1e-8]]), s=None, g=np.eye(2), qn=np.eye(2), rn=np.array([[1e-8]]))
    out.append(("ill_cheap_control", case))
    # Nearly unstabilizable unstable mode: B reaches the unstable mode with 1e-6.
    a = np.array([[1.2, 0.0, 0.0], [0.0, 0.5, 1.0], [0.0, 0.0, 0.3]])
    b = np.array([[1e-6], [0.0], [1.0]])
    case = dict(a=a, b=b, c=b.T.copy(), q=np.eye(3), r=np.array([[1.0]]), s=None,
                g=np.eye(3), qn=np.eye(3), rn=np.array([[1.0]]))
    out.append(("ill_nearly_unstabilizable", case))
    # Badly scaled states (1e-4 ... 1e4).
    rng = np.random.default_rng(7)
    d = np.diag(10.0 ** np.linspace(-4, 4, 5))
    a0 = rng.standard_normal((5, 5)) / np.sqrt(5)
    a = d @ a0 @ np.linalg.inv(d)
    b = d @ rng.standard_normal((5, 2))
    c = rng.standard_normal((2, 5)) @ np.linalg.inv(d)
    case = dict(a=a, b=b, c=c, q=np.eye(5), r=np.eye(2), s=None, g=d, qn=np.eye(5), rn=np.eye(2))
    out.append(("ill_badly_scaled", case))
    # Tiny state weight on a marginal mode: closed-loop pole close to the boundary.
    a = np.array([[1.0, 0.1], [0.0, 1.0]])
    case = dict(a=a, b=np.array([[0.005], [0.1]]), c=np.array([[1.0, 0.0]]), q=1e-10 * np.eye(2),
                r=np.array([[1.0]]), s=None, g=np.array([[0.0], [1e-5]]), qn=np.array([[1.0]]),
                rn=np.array([[1.0]]))
    out.append(("ill_near_boundary", case))
    return out


def attempt(f):
    """The anchor's answer, or the error it raised (stored as a string)."""
    try:
        return f(), None
    except Exception as e:  # an anchor failing on an ill-conditioned case is data, not a crash
        return None, f"{type(e).__name__}: {str(e).strip().splitlines()[0] if str(e).strip() else ''}"


def solve(case, discrete):
    a, b, q, r, s = case["a"], case["b"], case["q"], case["r"], case["s"]
    g, c, qn, rn = case["g"], case["c"], case["qn"], case["rn"]
    out = {}
    errors = {}
    sp = sla.solve_discrete_are if discrete else sla.solve_continuous_are
    ctl = control.dare if discrete else control.care
    lq = control.dlqr if discrete else control.lqr
    le = control.dlqe if discrete else control.lqe
    v, err = attempt(lambda: sp(a, b, q, r, s=s))
    out["x_scipy"], errors["scipy"] = (rows(v) if v is not None else None), err
    v, err = attempt(lambda: ctl(a, b, q, r, s, method="slycot"))
    if v is not None:
        out["x_slycot"], out["e_slycot"], out["k_slycot"] = rows(v[0]), cplx(v[1]), rows(v[2])
    errors["slycot"] = err
    v, err = attempt(lambda: lq(a, b, q, r, s) if s is not None else lq(a, b, q, r))
    if v is not None:
        out["k_lqr"], out["x_lqr"], out["e_lqr"] = rows(v[0]), rows(v[1]), cplx(v[2])
    errors["lqr"] = err
    v, err = attempt(lambda: le(a, g, c, qn, rn))
    if v is not None:
        out["l_lqe"], out["p_lqe"], out["e_lqe"] = rows(v[0]), rows(v[1]), cplx(v[2])
    errors["lqe"] = err
    out["anchor_errors"] = {k: e for k, e in errors.items() if e is not None}
    return out


def record(name, source, case, discrete):
    out = {
        "name": name,
        "source": source,
        "domain": "discrete" if discrete else "continuous",
        "a": rows(case["a"]), "b": rows(case["b"]), "q": rows(case["q"]), "r": rows(case["r"]),
        "c": rows(case["c"]), "g": rows(case["g"]), "qn": rows(case["qn"]), "rn": rows(case["rn"]),
    }
    if case["s"] is not None:
        out["s"] = rows(case["s"])
    out.update(solve(case, discrete))
    return out


def main():
    rng = np.random.default_rng(20261217)
    cases = []
    sizes = [2, 3, 4, 5, 6, 8, 10, 14, 20, 30, 50]
    for discrete in (True, False):
        for n in sizes:
            for cross in (False, True):
                m = int(rng.integers(1, 4))
                p = int(rng.integers(1, 4))
                case = random_case(rng, n, m, p, cross, discrete)
                tag = "d" if discrete else "c"
                name = f"random_{tag}_n{n}_m{max(m, n // 10)}_p{max(p, n // 10)}" + ("_cross" if cross else "")
                cases.append(record(name, "seeded random (numpy default_rng 20261217)", case, discrete))
    sb = dict(a=np.array([[0.0, 1.0], [0.0, 0.0]]), b=np.array([[0.0], [1.0]]),
              c=np.array([[1.0, 0.0]]), q=np.eye(2), r=np.array([[1.0]]), s=None,
              g=np.eye(2), qn=np.eye(2), rn=np.array([[1.0]]))
    cases.append(record("sb02od_example", "SLICOT SB02OD documentation example (reference-cases T6.7)", sb, False))
    for name, case in ill_cases():
        for discrete in (True, False):
            if name == "ill_near_boundary" and not discrete:
                continue
            cases.append(record(name + ("_d" if discrete else "_c"), "constructed ill-conditioned case", case, discrete))
    doc = {
        "provenance": {
            "script": "tools/gen_riccati_fixtures.py",
            "command": "python3 tools/gen_riccati_fixtures.py",
            "date": datetime.date.today().isoformat(),
            "python": sys.version.split()[0],
            "numpy": np.__version__,
            "scipy": scipy.__version__,
            "control": control.__version__,
            "slycot": slycot.__version__,
        },
        "cases": cases,
    }
    # One case per line: compact, and a regenerated file diffs case by case.
    with open(OUT, "w") as f:
        f.write('{"provenance": ' + json.dumps(doc["provenance"], indent=1) + ',\n"cases": [\n')
        f.write(",\n".join(json.dumps(c, separators=(",", ":")) for c in cases))
        f.write("\n]}\n")
    print(f"wrote {len(cases)} cases to {OUT}")


if __name__ == "__main__":
    main()
