#!/usr/bin/env python3
"""Reference data for luenberger-robot from Pinocchio (PyPI package `pin`).

Writes crates/luenberger-robot/tests/data/pinocchio_<robot>.json for the Panda arm (finger joints
locked at 0 with buildReducedModel), the UR5 and the double pendulum, at seeded random
configurations: M(q), RNEA, g(q), nonlinear effects, ABA, RNEA derivatives and ABA derivatives
(ddq/dq, ddq/dv, Minv).

Pinocchio's rnea/aba are rigid-body only: they ignore the URDF <dynamics> damping. The fields
without suffix are those rigid-body terms. The `*_damped` fields add viscous damping D = diag(d)
the way luenberger-robot models it, M q'' + C q' + g + D q' = tau, computed from Pinocchio's own
functions: aba(q, v, tau - D v), and d(q'')/dv = ddq_dv(q, v, tau - D v) - Minv D.

Run:  /work/venv/bin/python tools/gen_pinocchio_fixtures.py
"""

import datetime
import json
import pathlib
import platform

import numpy as np
import pinocchio as pin

ROOT = pathlib.Path(__file__).resolve().parent.parent
DATA = ROOT / "crates" / "luenberger-robot" / "tests" / "data"
ROBOTS = DATA / "robots"
CASES = 24
SEED = 20261213


def sym_upper(m):
    """Pinocchio fills the upper triangle of M and Minv; mirror it."""
    m = np.array(m)
    return np.triu(m) + np.triu(m, 1).T


def rows(m):
    return [list(map(float, r)) for r in np.atleast_2d(m)]


def vec(v):
    return list(map(float, np.asarray(v).ravel()))


def sample_q(model, rng):
    q = np.zeros(model.nq)
    for i in range(model.nq):
        lo, hi = model.lowerPositionLimit[i], model.upperPositionLimit[i]
        if np.isfinite(lo) and np.isfinite(hi) and hi - lo > 1e-6:
            # Stay inside the limits, away from the edges.
            lo, hi = lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo)
            q[i] = rng.uniform(lo, hi)
        else:
            q[i] = rng.uniform(-np.pi, np.pi)
    return q


def generate(name, urdf, lock=()):
    full = pin.buildModelFromUrdf(str(ROBOTS / urdf))
    if lock:
        ids = [full.getJointId(j) for j in lock]
        model = pin.buildReducedModel(full, ids, pin.neutral(full))
    else:
        model = full
    data = model.createData()
    assert model.nq == model.nv, "continuous joints (nq != nv) are not in these fixtures"
    names = [model.names[i] for i in range(1, model.njoints)]
    damping = np.array(model.damping)
    dmat = np.diag(damping)
    rng = np.random.default_rng(SEED + sum(map(ord, name)))
    cases = []
    for _ in range(CASES):
        q = sample_q(model, rng)
        v = rng.uniform(-2.0, 2.0, model.nv)
        a = rng.uniform(-3.0, 3.0, model.nv)
        tau = rng.uniform(-5.0, 5.0, model.nv)
        mass = sym_upper(pin.crba(model, data, q))
        rnea = pin.rnea(model, data, q, v, a).copy()
        g = pin.computeGeneralizedGravity(model, data, q).copy()
        nle = pin.nonLinearEffects(model, data, q, v).copy()
        aba = pin.aba(model, data, q, v, tau).copy()
        dtau_dq, dtau_dv, _ = [np.array(x) for x in pin.computeRNEADerivatives(model, data, q, v, a)]
        ddq_dq, ddq_dv, minv = [np.array(x) for x in pin.computeABADerivatives(model, data, q, v, tau)]
        minv = sym_upper(minv)
        tau_eff = tau - dmat @ v
        aba_d = pin.aba(model, data, q, v, tau_eff).copy()
        ddq_dq_d, ddq_dv_d, minv_d = [np.array(x) for x in pin.computeABADerivatives(model, data, q, v, tau_eff)]
        ddq_dv_d = ddq_dv_d - sym_upper(minv_d) @ dmat
        cases.append(
            {
                "q": vec(q),
                "v": vec(v),
                "a": vec(a),
                "tau": vec(tau),
                "mass": rows(mass),
                "rnea": vec(rnea),
                "gravity": vec(g),
                "nle": vec(nle),
                "aba": vec(aba),
                "dtau_dq": rows(dtau_dq),
                "dtau_dv": rows(dtau_dv),
                "ddq_dq": rows(ddq_dq),
                "ddq_dv": rows(ddq_dv),
                "minv": rows(minv),
                "aba_damped": vec(aba_d),
                "ddq_dq_damped": rows(ddq_dq_d),
                "ddq_dv_damped": rows(ddq_dv_d),
            }
        )
    out = {
        "provenance": {
            "script": "tools/gen_pinocchio_fixtures.py",
            "pinocchio": pin.__version__,
            "numpy": np.__version__,
            "python": platform.python_version(),
            "date": datetime.date.today().isoformat(),
            "seed": SEED,
            "urdf": f"crates/luenberger-robot/tests/data/robots/{urdf}",
            "locked_joints_at_zero": list(lock),
            "gravity": vec(model.gravity.linear),
            "note": "rigid-body terms as Pinocchio computes them; *_damped adds D = diag(damping) "
            "(URDF <dynamics damping>) as tau - D v",
        },
        "robot": name,
        "joint_names": names,
        "damping": vec(damping),
        "cases": cases,
    }
    path = DATA / f"pinocchio_{name}.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path.relative_to(ROOT)}: {len(cases)} cases, nv = {model.nv}")


def main():
    generate("panda", "panda.urdf", lock=("panda_finger_joint1", "panda_finger_joint2"))
    generate("ur5", "ur5.urdf")
    generate("double_pendulum", "double_pendulum.urdf")


if __name__ == "__main__":
    main()
