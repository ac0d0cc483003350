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
* slicot_carex_* / slicot_darex_*: the SLICOT benchmark collections for the Riccati solvers
  (SB02OD's test problems): CAREX (routine BB01AD; Benner, Laub, Mehrmann, SPC 95_22) and DAREX
  (routine BB02AD; Abels, Benner, SLICOT Working Note 1999-16). The examples with a closed-form
  solution are used, several at the parameter values where they become ill-conditioned (the
  collections' "increasingly ill-conditioned / badly scaled as eps -> ..." examples). Their
  matrices are rebuilt here from the definitions in the collections, and the closed-form solution
  is stored as x_exact (the anchor where scipy or slycot are the less accurate). For these cases
  the Kalman anchors are on the dual estimator problem (A^T, G = I, C = B^T, QN = Q, RN = R),
  stored as a_est, whose covariance is the same X.

Run from the repository root: python3 tools/gen_riccati_fixtures.py
"""
import datetime
import json
import os
import sys

# One BLAS thread: the anchors' last bits do not depend on the machine's core count.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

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


def _v():
    """The orthogonal symmetric V = I - (2/3) ones(3, 3) of CAREX 2.6 and DAREX 2.4."""
    return np.eye(3) - 2.0 / 3.0 * np.ones((3, 3))


def slicot_cases():
    """(name, source, case, discrete, x_exact) of the CAREX/DAREX examples with a closed-form X."""
    out = []
    one = np.eye(1)

    def case(a, b, q, r, s=None):
        return dict(a=np.asarray(a, float), b=np.asarray(b, float), q=np.asarray(q, float),
                    r=np.asarray(r, float), s=s)

    # CAREX 1.1 (Laub 1979, Ex. 1): double integrator, Q = diag(1, 2).
    out.append(("slicot_carex_1_1", "CAREX 1.1 (Laub 1979, Ex. 1)",
                case([[0, 1], [0, 0]], [[0], [1]], np.diag([1.0, 2.0]), one), False,
                np.array([[2.0, 1.0], [1.0, 2.0]])))
    # CAREX 1.2 (Laub 1979, Ex. 2): uncontrollable-unobservable data.
    q = np.array([[9.0, 6.0], [6.0, 4.0]])
    out.append(("slicot_carex_1_2", "CAREX 1.2 (Laub 1979, Ex. 2)",
                case([[4, 3], [-4.5, -3.5]], [[1], [-1]], q, one), False, (1 + np.sqrt(2)) * q))
    # CAREX 2.1 (Arnold/Laub 1984, Ex. 1): (A, B) unstabilizable as eps -> 0.
    for eps in (1e-2, 1e-6):
        t = np.hypot(1.0, eps)
        x12 = 1.0 / (2.0 + t)
        x = np.array([[(1 + t) / eps**2, x12], [x12, (1 - eps * x12) * (1 + eps * x12) / 4]])
        out.append((f"slicot_carex_2_1_eps{eps:g}", f"CAREX 2.1 (Arnold/Laub 1984, Ex. 1), eps = {eps:g}",
                    case(np.diag([1.0, -2.0]), [[eps], [0]], np.ones((2, 2)), one), False, x))
    # CAREX 2.3 (Kenney/Laub/Wette 1989, Ex. 2): ill-conditioned as eps -> oo.
    for eps in (1.0, 1e6):
        t = np.sqrt(1 + 2 * eps)
        out.append((f"slicot_carex_2_3_eps{eps:g}", f"CAREX 2.3 (Kenney/Laub/Wette 1989, Ex. 2), eps = {eps:g}",
                    case([[0, eps], [0, 0]], [[0], [1]], np.eye(2), one), False,
                    np.array([[t / eps, 1.0], [1.0, t]])))
    # CAREX 2.4 (Bai/Qian 1994): ill-conditioned Hamiltonian as eps -> 0.
    for eps in (1.0, 1e-7):
        t = eps + 1
        x11 = (2 * t + np.sqrt(2) * (np.sqrt(t * t + 1) + eps)) / 2
        x12 = x11 / (x11 - t)
        out.append((f"slicot_carex_2_4_eps{eps:g}", f"CAREX 2.4 (Bai/Qian 1994), eps = {eps:g}",
                    case([[t, 1], [1, t]], np.eye(2), eps**2 * np.eye(2), np.eye(2)), False,
                    np.array([[x11, x12], [x12, x11]])))
    # CAREX 2.5 (Laub 1992, H-infinity problem, Hamiltonian eigenvalues +-eps +-i); Q indefinite.
    for eps in (0.5, 1e-3):
        q = np.array([[4 * eps - 11, 2 * eps - 5], [2 * eps - 5, 2 * eps - 2]])
        out.append((f"slicot_carex_2_5_eps{eps:g}", f"CAREX 2.5 (Laub 1992), eps = {eps:g}",
                    case([[3 - eps, 1], [4, 2 - eps]], [[1], [1]], q, one), False,
                    np.array([[2.0, 1.0], [1.0, 1.0]])))
    # CAREX 2.6 (Petkov et al. 1987): increasingly badly scaled Hamiltonian as eps -> oo.
    v = _v()
    for eps in (1.0, 1e6):
        t = eps * eps
        x = v @ np.diag([t + np.sqrt(t * t + 1), 2 * t + np.sqrt(4 * t * t + eps),
                         3 * t + eps * np.sqrt(9 * t + 1)]) @ v
        out.append((f"slicot_carex_2_6_eps{eps:g}", f"CAREX 2.6 (Petkov et al. 1987), eps = {eps:g}",
                    case(v @ np.diag([eps, 2 * eps, 3 * eps]) @ v, np.eye(3), v @ np.diag([1 / eps, 1.0, eps]) @ v,
                         eps * np.eye(3)), False, x))
    # DAREX 1.3 (Jonckheere 1981).
    out.append(("slicot_darex_1_3", "DAREX 1.3 (Jonckheere 1981)",
                case([[0, 1], [0, 0]], [[0], [1]], [[1, 2], [2, 4]], one), True,
                np.array([[1.0, 2.0], [2.0, 2 + np.sqrt(5)]])))
    # DAREX 2.1 (Laub 1979, Ex. 2): uncontrollable-unobservable data, eigenvalue 1 of A.
    q = np.array([[9.0, 6.0], [6.0, 4.0]])
    for r in (1.0, 1e6):
        out.append((f"slicot_darex_2_1_r{r:g}", f"DAREX 2.1 (Laub 1979, Ex. 2), R = {r:g}",
                    case([[4, 3], [-4.5, -3.5]], [[1], [-1]], q, [[r]]), True, (1 + np.sqrt(1 + 4 * r)) / 2 * q))
    # DAREX 2.3: increasingly badly scaled as eps -> oo.
    for eps in (1e3, 1e6):
        out.append((f"slicot_darex_2_3_eps{eps:g}", f"DAREX 2.3, eps = {eps:g}",
                    case([[0, eps], [0, 0]], [[0], [1]], np.eye(2), one), True, np.diag([1.0, 1 + eps * eps])))
    # DAREX 2.4 (Petkov et al. 1989): increasingly bad scaling as eps -> oo.
    for eps in (1.0, 1e6):
        x = v @ np.diag([eps, eps * (1 + np.sqrt(5)) / 2, eps * (9 + np.sqrt(85)) / 2]) @ v
        out.append((f"slicot_darex_2_4_eps{eps:g}", f"DAREX 2.4 (Petkov et al. 1989), eps = {eps:g}",
                    case(v @ np.diag([0.0, 1.0, 3.0]) @ v, np.eye(3), eps * np.eye(3), eps * np.eye(3)), True, x))
    # DAREX 2.5 (Pappas et al. 1980, paper machine): ill-conditioned as tau -> oo (D = K = 1, r = 0.25).
    for tau in (1e2, 1e8):
        t = 1.0 / tau
        beta, alpha, r = t, 1 - t, 0.25
        a = np.zeros((4, 4))
        a[0, 0] = alpha
        a[1, 0] = a[2, 1] = a[3, 2] = 1.0
        b = np.zeros((4, 1))
        b[0, 0] = beta
        cq = np.zeros((1, 4))
        cq[0, 3] = 1.0
        b2 = beta * beta
        tmp = r * (alpha + 1) * (alpha - 1) + b2
        x = np.eye(4)
        x[0, 0] = (tmp + np.sqrt(tmp * tmp + 4 * b2 * r)) / 2 / b2
        out.append((f"slicot_darex_2_5_tau{tau:g}", f"DAREX 2.5 (Pappas et al. 1980), tau = {tau:g}",
                    case(a, b, cq.T @ cq, [[r]]), True, x))
    # DAREX 4.1 (Pappas et al. 1980, Ex. 3), scalable: shift matrix, X = diag(1, ..., n).
    for n in (10, 50):
        b = np.zeros((n, 1))
        b[-1, 0] = 1.0
        out.append((f"slicot_darex_4_1_n{n}", f"DAREX 4.1 (Pappas et al. 1980, Ex. 3), n = {n}",
                    case(np.diag(np.ones(n - 1), 1), b, np.eye(n), one), True, np.diag(np.arange(1.0, n + 1))))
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
    a_est = case.get("a_est", a)
    v, err = attempt(lambda: le(a_est, g, c, qn, rn))
    if v is not None:
        out["l_lqe"], out["p_lqe"], out["e_lqe"] = rows(v[0]), rows(v[1]), cplx(v[2])
    errors["lqe"] = err
    out["anchor_errors"] = {k: e for k, e in errors.items() if e is not None}
    return out


def record(name, source, case, discrete, x_exact=None):
    out = {
        "name": name,
        "source": source,
        "domain": "discrete" if discrete else "continuous",
        "a": rows(case["a"]), "b": rows(case["b"]), "q": rows(case["q"]), "r": rows(case["r"]),
        "c": rows(case["c"]), "g": rows(case["g"]), "qn": rows(case["qn"]), "rn": rows(case["rn"]),
    }
    if case.get("a_est") is not None:
        out["a_est"] = rows(case["a_est"])
    if case["s"] is not None:
        out["s"] = rows(case["s"])
    if x_exact is not None:
        out["x_exact"] = rows(x_exact)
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
    for name, source, case, discrete, x_exact in slicot_cases():
        # The dual estimator problem: lqe/dlqe(A^T, I, B^T, Q, R) has covariance X.
        case.update(a_est=case["a"].T.copy(), g=np.eye(case["a"].shape[0]), c=case["b"].T.copy(),
                    qn=case["q"], rn=case["r"])
        cases.append(record(name, "SLICOT benchmark collection: " + source, case, discrete, x_exact))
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
