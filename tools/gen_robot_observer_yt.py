#!/usr/bin/env python3
"""scipy's YT on the robot observer-gain problems, as a fixture for luenberger-robot's
`observer_design` test.

The problems (Panda with fingers locked, UR5, double pendulum; 8 configurations each; real,
complex-pair and slow real poles; ZOH, joint-position outputs) are those of
crates/luenberger-robot/tests/common/observer_cases.rs, written as dual placement problems
(Ad^T, C^T, poles) by the `robot_observer_cases` example, which this script runs first (cargo
must be on PATH); `extended_cases` are that file's other designs (continuous observers,
continuous and discrete state feedback, current-form observers; `--extended`). For each it runs scipy.signal.place_poles(method='YT') with scipy's defaults
(rtol=1e-3, maxiter=30) and records cond2 of its eigenvector matrix X with unit columns (the same
measure as tools/scipy_yt_sweep.py's kappa_x), the pole error after an optimal matching, YT's
iteration count and the time.

Usage:  OPENBLAS_NUM_THREADS=1 /work/venv/bin/python tools/gen_robot_observer_yt.py
Writes: crates/luenberger-robot/tests/data/robot_observer_scipy_yt.json
"""
import datetime
import json
import os
import subprocess
import sys
import tempfile
import time
import warnings

import numpy as np
import scipy
import scipy.signal

sys.path.insert(0, os.path.dirname(__file__))
import placement_cases as pc  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def problems(*flags):
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, "robots.json")
        subprocess.run(["cargo", "run", "--release", "-q", "-p", "luenberger-robot", "--example",
                        "robot_observer_cases", "--", path, *flags], cwd=ROOT, check=True)
        with open(path) as f:
            return json.load(f)


def run_yt(probs):
    return [yt_case(prob) for prob in probs]


def yt_case(prob):
    a = np.array(prob["a"])
    b = np.array(prob["b"])
    poles = np.array([complex(re, im) for re, im in prob["poles"]])
    if np.all(poles.imag == 0):
        poles = poles.real
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        t0 = time.perf_counter()
        res = scipy.signal.place_poles(a, b, poles, method="YT")
        elapsed = time.perf_counter() - t0
    w = np.linalg.eigvals(a - b @ res.gain_matrix)
    row = {
        "label": prob["label"],
        "n": int(a.shape[0]),
        "kappa_x": pc.kappa_unit_columns(res.X),
        "max_relative_pole_error": pc.max_relative_pole_error(w, poles),
        "nb_iter": int(res.nb_iter) if np.isfinite(res.nb_iter) else -1,
        "converged_warning": any("Convergence" in str(c.message) for c in caught),
        "seconds": elapsed,
    }
    print(prob["label"], f"{row['kappa_x']:.4e}", row["nb_iter"], f"{elapsed * 1e3:.1f} ms", flush=True)
    return row


out = run_yt(problems())
extended = run_yt(problems("--extended"))

doc = {
    "provenance": {
        "script": "tools/gen_robot_observer_yt.py",
        "problems": "crates/luenberger-robot/tests/common/observer_cases.rs via the "
                    "robot_observer_cases example (dual problems (Ad^T, C^T, poles))",
        "scipy": scipy.__version__,
        "numpy": np.__version__,
        "python": sys.version.split()[0],
        "date": datetime.date.today().isoformat(),
        "method": "scipy.signal.place_poles(method='YT') with defaults rtol=1e-3, maxiter=30",
        "kappa_x": "cond2 of YT's X with unit columns",
        "timing": "OPENBLAS_NUM_THREADS=" + os.environ.get("OPENBLAS_NUM_THREADS", "unset"),
    },
    "cases": out,
    "extended_cases": extended,
}
target = os.path.join(ROOT, "crates", "luenberger-robot", "tests", "data", "robot_observer_scipy_yt.json")
with open(target, "w") as f:
    json.dump(doc, f, indent=1)
print("wrote", target)
