#!/usr/bin/env python3
"""Regenerates the golden data for luenberger's expm and discretize tests.

Writes crates/luenberger/tests/data/expm_cases.json and discretize_cases.json.

* expm: every case has a 50-digit reference exp(A) from mpmath (two independent mpmath methods,
  Taylor and Pade, must agree to 1e-30 relative or the script stops), plus scipy.linalg.expm's
  answer and its relative error, so the Rust test can require "at least as accurate as scipy".
* discretize: the published values of scipy's cont2discrete test suite (T2), MATLAB c2d via
  python-control's matlab_test (T3.5), ControlSystems.jl test_discrete (T4.6) and SLICOT MB05ND
  (T6.6), typed from /work/shared/reference-cases.md with their sources; plus values computed here by
  scipy.signal.cont2discrete / python-control sample_system (prewarped Tustin) on further systems.

Run: /work/venv/bin/python tools/gen_discretize_fixtures.py   (needs numpy, scipy, control, mpmath)
"""
import datetime
import json
import os
import sys

import mpmath as mp
import numpy as np
import scipy
import scipy.linalg as sla
import scipy.signal as ss
import control

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
OUT = os.path.join(ROOT, "crates", "luenberger", "tests", "data")
mp.mp.dps = 50


def rows(m):
    return [[float(x) for x in r] for r in np.atleast_2d(np.asarray(m, dtype=float))]


def provenance(script_note):
    return {
        "script": "tools/gen_discretize_fixtures.py",
        "date": datetime.date.today().isoformat(),
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "control": control.__version__,
        "mpmath": mp.__version__,
        "note": script_note,
    }


def mp_expm(a):
    am = mp.matrix(a.tolist())
    t = mp.expm(am, method="taylor")
    p = mp.expm(am, method="pade")
    nt = mp.mnorm(t, 1)
    diff = mp.mnorm(t - p, 1) / nt
    if diff > mp.mpf("1e-30"):
        raise SystemExit(f"mpmath methods disagree ({diff}) on\n{a}")
    return np.array([[float(t[i, j]) for j in range(a.shape[1])] for i in range(a.shape[0])])


def rel1(x, ref):
    return float(np.linalg.norm(x - ref, 1) / np.linalg.norm(ref, 1))


def expm_cases():
    rng = np.random.default_rng(20261213)
    cases = []

    def add(name, a, source):
        a = np.asarray(a, dtype=float)
        ref = mp_expm(a)
        sp = sla.expm(a)
        cases.append({
            "name": name,
            "source": source,
            "a": rows(a),
            "expm_reference": rows(ref),
            "expm_scipy": rows(sp),
            "scipy_rel_error_1norm": rel1(sp, ref),
            "expm_cond_frobenius": float(sla.expm_cond(a)),
        })

    mb = np.array([[5, 4, 3, 2, 1], [1, 6, 0, 4, 3], [2, 0, 7, 6, 5], [1, 3, 1, 8, 7], [2, 5, 7, 1, 9]], float)
    add("mb05nd_a_times_0.1", 0.1 * mb, "SLICOT MB05ND example (reference-cases T6.6), delta = 0.1")
    add("moler_van_loan_2x2", [[-49, 24], [-64, 31]], "Moler & Van Loan, Nineteen dubious ways (1978/2003), ex. 1")
    add("ward_1", [[4, 2, 0], [1, 4, 1], [1, 1, 4]], "Ward (1977) test 1")
    add("nonnormal_1e8", [[1, 1e8], [0, 1]], "Higham (2009) over-scaling example: exp = e [[1,1e8],[0,1]]")
    add("nonnormal_close_eigs", [[1 + 1e-8, 1e4], [0, 1]], "triangular, nearly repeated eigenvalues")
    add("rotation_100", [[0, 100], [-100, 0]], "pure rotation, exp = [[cos, sin], [-sin, cos]](100)")
    add("jordan6_scaled", np.diag(np.full(5, 3.0), 1) - 2 * np.eye(6), "defective: -2 I + 3 N (6x6 Jordan)")
    add("small_norm_4x4", 1e-3 * rng.standard_normal((4, 4)), "random, Pade degree 3 branch")
    add("mid_norm_4x4", 0.2 * rng.standard_normal((4, 4)), "random, Pade degree 5/7 branch")
    add("unit_norm_6x6", rng.standard_normal((6, 6)) / 6, "random, degree 9/13 branch")
    add("large_norm_stable_5x5", -50 * np.eye(5) + 4 * rng.standard_normal((5, 5)), "large norm, eigenvalues near -50")
    add("large_norm_unstable_6x6", 5 * rng.standard_normal((6, 6)), "large norm, entries of exp ~1e8")
    add("random_14x14", rng.standard_normal((14, 14)) / np.sqrt(14), "random Gaussian / sqrt(n), n = 14")
    n = 30
    t = np.triu(rng.standard_normal((n, n)), 1) * 3 + np.diag(-rng.uniform(0.5, 3, n))
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    add("nonnormal_30x30", q @ t @ q.T, "orthogonally similar to a strongly non-normal triangular matrix")
    add("random_50x50", 2 * rng.standard_normal((50, 50)) / np.sqrt(50), "random Gaussian * 2/sqrt(n), n = 50")
    lesson = np.zeros((6, 6))
    lesson[:4, :4] = [[0, 1, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1], [0, 0, 0, -1]]
    lesson[[1, 3], [4, 5]] = 5
    add("lesson_2dof_zoh_block", 1e-3 * lesson, "observer-design lesson section 6: block matrix [[A,B],[0,0]] Ts, Ts = 1 ms")
    return cases


def published_discretize():
    """Values printed by the sources (see /work/shared/reference-cases.md)."""
    c = []
    t2 = dict(a=[[1, 0], [0, 1]], b=[[0.5], [0.5]], c=[[0.75, 1.0], [1.0, 1.0], [1.0, 0.25]], d=[[0], [0], [-0.33]])
    src = "scipy/signal/tests/test_cont2discrete.py (reference-cases T2)"
    e = 1.648721270700128
    c.append(dict(name="t2_zoh", source=src, method="zoh", ts=0.5, **t2,
                  ad=[[e, 0], [0, e]], bd=[[0.324360635350064], [0.324360635350064]], cd=t2["c"], dd=t2["d"]))
    c.append(dict(name="t2_foh", source=src + ", 'verified with Matlab'", method="foh", ts=0.5, **t2,
                  ad=[[e, 0], [0, e]], bd=[[0.420839287058789], [0.420839287058789]], cd=t2["c"],
                  dd=[[0.260262223725224], [0.297442541400256], [-0.144098411624840]]))
    c.append(dict(name="t2_euler", source=src, method="euler", ts=0.5, **t2,
                  ad=[[1.5, 0], [0, 1.5]], bd=[[0.25], [0.25]], cd=t2["c"], dd=t2["d"]))
    c.append(dict(name="t2_backward_diff", source=src, method="backward_euler", ts=0.5, **t2,
                  ad=[[2, 0], [0, 2]], bd=[[0.5], [0.5]], cd=[[1.5, 2.0], [2.0, 2.0], [2.0, 0.5]],
                  dd=[[0.875], [1.0], [0.295]]))
    c.append(dict(name="t2_bilinear_dt_0.5", source=src, method="tustin", ts=0.5, **t2,
                  ad=[[5 / 3, 0], [0, 5 / 3]], bd=[[1 / 3], [1 / 3]],
                  cd=[[1, 4 / 3], [4 / 3, 4 / 3], [4 / 3, 1 / 3]],
                  dd=[[0.291666666666667], [1 / 3], [-0.121666666666667]]))
    c.append(dict(name="t2_bilinear_dt_1/3", source=src, method="tustin", ts=1 / 3, **t2,
                  ad=[[1.4, 0], [0, 1.4]], bd=[[0.2], [0.2]], cd=[[0.9, 1.2], [1.2, 1.2], [1.2, 0.3]],
                  dd=[[0.175], [0.2], [-0.205]]))
    c.append(dict(name="t3_5_matlab_c2d_zoh", source="python-control control/tests/matlab_test.py:726-744, MATLAB c2d (reference-cases T3.5)",
                  method="zoh", ts=0.1, a=[[-3, 4, 2], [-1, -3, 0], [2, 5, 3]], b=[[1, 4], [-3, -3], [-2, 1]],
                  c=[[1, 0, 0]], d=[[0, 0]],
                  ad=[[0.742840837331905, 0.342242024293711, 0.203124211149560],
                      [-0.074130792143890, 0.724553295044645, -0.009143771143630],
                      [0.180264783290485, 0.544385612448419, 1.370501013067845]],
                  bd=[[0.012362066084719, 0.301932197918268],
                      [-0.260952977031384, -0.274201791021713],
                      [-0.304617775734327, 0.075182622718853]], cd=[[1, 0, 0]], dd=[[0, 0]]))
    jl = "ControlSystems.jl lib/ControlSystemsBase/test/test_discrete.jl (reference-cases T4.6)"
    c.append(dict(name="t4_6_c111_zoh", source=jl, method="zoh", ts=0.01, a=[[-5]], b=[[2]], c=[[3]], d=[[0]],
                  ad=[[0.951229424500714]], bd=[[0.019508230199714396]], cd=[[3]], dd=[[0]]))
    c.append(dict(name="t4_6_c111_foh", source=jl, method="foh", ts=0.01, a=[[-5]], b=[[2]], c=[[3]], d=[[0]],
                  ad=[[0.951229424500714]], bd=[[0.01902855227625244]], cd=[[3]], dd=[[0.029506188017136226]]))
    a212 = [[-5, -3], [2, -9]]
    c.append(dict(name="t4_6_c212_zoh", source=jl, method="zoh", ts=0.01, a=a212, b=[[1], [2]], c=[[1, 0], [0, 1]], d=[[0], [0]],
                  ad=[[0.9509478368863918, -0.027970882212682433], [0.018647254808454958, 0.9136533272694819]],
                  bd=[[0.009466805409666932], [0.019219966830212765]], cd=[[1, 0], [0, 1]], dd=[[0], [0]]))
    c.append(dict(name="t4_6_c212_foh", source=jl, method="foh", ts=0.01, a=a212, b=[[1], [2]], c=[[1, 0], [0, 1]], d=[[0], [0]],
                  ad=[[0.9509478368863918, -0.027970882212682433], [0.018647254808454958, 0.9136533272694819]],
                  bd=[[0.008957940478201584], [0.018468989584974498]], cd=[[1, 0], [0, 1]],
                  dd=[[0.004820885889482196], [0.009738343195298675]]))
    c.append(dict(name="t4_6_c221_zoh", source=jl, method="zoh", ts=0.01, a=a212, b=[[1, 0], [0, 2]], c=[[1, 0]], d=[[0, 0]],
                  ad=[[0.9509478368863918, -0.027970882212682433], [0.018647254808454958, 0.9136533272694819]],
                  bd=[[0.009753161420545834, -0.0002863560108789034], [9.54520036263011e-5, 0.019124514826586465]],
                  cd=[[1, 0]], dd=[[0, 0]]))
    for x in c:
        x["tolerance"] = 1e-12
        x["tolerance_kind"] = "relative to max |entry| of each matrix"
    mb = [[5, 4, 3, 2, 1], [1, 6, 0, 4, 3], [2, 0, 7, 6, 5], [1, 3, 1, 8, 7], [2, 5, 7, 1, 9]]
    integral = np.array([[0.1347, 0.0352, 0.0284, 0.0272, 0.0231], [0.0114, 0.1477, 0.0104, 0.0369, 0.0368],
                         [0.0218, 0.0178, 0.1624, 0.0580, 0.0619], [0.0152, 0.0385, 0.0267, 0.1660, 0.0732],
                         [0.0240, 0.0503, 0.0679, 0.0317, 0.1863]])
    c.append(dict(name="t6_6_slicot_mb05nd", source="SLICOT MB05ND example, doc/MB05ND.html Program Results (reference-cases T6.6): B = I gives Bd = integral",
                  method="zoh", ts=0.1, a=mb, b=np.eye(5).tolist(), c=np.eye(5).tolist(), d=np.zeros((5, 5)).tolist(),
                  ad=[[1.8391, 0.9476, 0.7920, 0.8216, 0.7811], [0.3359, 2.2262, 0.4013, 1.0078, 1.0957],
                      [0.6335, 0.6776, 2.6933, 1.6155, 1.8502], [0.4804, 1.1561, 0.9110, 2.7461, 2.0854],
                      [0.7105, 1.4244, 1.8835, 1.0966, 3.4134]],
                  bd=integral.tolist(), cd=np.eye(5).tolist(), dd=np.zeros((5, 5)).tolist(),
                  tolerance=5.000001e-5, tolerance_kind="absolute (4 printed decimals)"))
    for x in c:
        x["origin"] = "published"
    return c


SCIPY_NAME = {"zoh": "zoh", "foh": "foh", "tustin": "bilinear", "euler": "euler", "backward_euler": "backward_diff"}


def computed_discretize():
    rng = np.random.default_rng(7)
    c = []
    systems = []
    lesson_a = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -1, 0], [0, 0, 0, -1]], float)
    lesson_b = np.array([[0, 0], [0, 0], [5, 0], [0, 5]], float)
    lesson_c = np.array([[1, 0, 0, 0], [0, 1, 0, 0]], float)
    systems.append(("lesson_2dof_stacked", "observer-design lesson section 6 model in [q; qdot] order, Ts = 1 ms",
                    lesson_a, lesson_b, lesson_c, np.zeros((2, 2)), 1e-3))
    a = rng.standard_normal((6, 6))
    systems.append(("random_6x3x2", "random Gaussian system with feed-through", a, rng.standard_normal((6, 3)),
                    rng.standard_normal((2, 6)), rng.standard_normal((2, 3)), 0.05))
    a = rng.standard_normal((4, 4)) * 3
    systems.append(("random_4x1x1_fast", "random, ||A Ts|| ~ 5", a, rng.standard_normal((4, 1)),
                    rng.standard_normal((1, 4)), np.zeros((1, 1)), 0.4))
    for name, src, a, b, cc, d, ts in systems:
        for method in ["zoh", "foh", "tustin", "euler", "backward_euler"]:
            ad, bd, cd, dd, _ = ss.cont2discrete((a, b, cc, d), ts, method=SCIPY_NAME[method])
            c.append(dict(name=f"{name}_{method}", source=src + f"; scipy.signal.cont2discrete(method='{SCIPY_NAME[method]}')",
                          method=method, ts=ts, a=rows(a), b=rows(b), c=rows(cc), d=rows(d),
                          ad=rows(ad), bd=rows(bd), cd=rows(cd), dd=rows(dd)))
        w = 0.7 * np.pi / ts
        sysd = control.sample_system(control.ss(a, b, cc, d), ts, method="tustin", prewarp_frequency=w)
        c.append(dict(name=f"{name}_tustin_prewarp", source=src + f"; python-control sample_system(method='tustin', prewarp_frequency={w})",
                      method="tustin", prewarp=w, ts=ts, a=rows(a), b=rows(b), c=rows(cc), d=rows(d),
                      ad=rows(sysd.A), bd=rows(sysd.B), cd=rows(sysd.C), dd=rows(sysd.D)))
    for x in c:
        x["origin"] = "computed"
        x["tolerance"] = 1e-12
        x["tolerance_kind"] = "relative to max |entry| of each matrix"

    # Drift: the affine term f of dx/dt = A x + B u + f is an extra input held at 1.
    a, b, cc, d, ts = systems[1][2:]
    f = rng.standard_normal(6)
    drift = []
    for method in ["zoh", "foh", "tustin", "euler", "backward_euler"]:
        ad, bd, cd, dd, _ = ss.cont2discrete((a, np.column_stack([b, f]), cc, np.column_stack([d, np.zeros(2)])),
                                             ts, method=SCIPY_NAME[method])
        drift.append(dict(name=f"drift_random_6x3x2_{method}", method=method, ts=ts, a=rows(a), b=rows(b), c=rows(cc),
                          d=rows(d), drift=f.tolist(), drift_d=bd[:, -1].tolist(), y_offset=dd[:, -1].tolist(),
                          source="scipy.signal.cont2discrete on [B, f] with D extended by a zero column",
                          tolerance=1e-12))
    return c, drift


def main():
    os.makedirs(OUT, exist_ok=True)
    e = {"provenance": provenance("exp(A): mpmath 50-digit reference (Taylor and Pade cross-checked) and scipy.linalg.expm"),
         "cases": expm_cases()}
    with open(os.path.join(OUT, "expm_cases.json"), "w") as fh:
        json.dump(e, fh, indent=1)
    comp, drift = computed_discretize()
    dz = {"provenance": provenance("published values typed from /work/shared/reference-cases.md (origin = published) "
                                   "and values computed by scipy/python-control (origin = computed)"),
          "cases": published_discretize() + comp,
          "drift_cases": drift}
    with open(os.path.join(OUT, "discretize_cases.json"), "w") as fh:
        json.dump(dz, fh, indent=1)
    for c in e["cases"]:
        print(f"{c['name']:28s} scipy rel err {c['scipy_rel_error_1norm']:.2e}")
    print(len(dz["cases"]), "discretize cases,", len(drift), "drift cases")


if __name__ == "__main__":
    main()
