"""Runs scipy.signal.place_poles (method='YT', scipy's defaults rtol=1e-3, maxiter=30) once on the
random sweep of tools/placement_cases.py and commits its numbers as a fixture for the Rust tests.

Usage (single-threaded BLAS so the timings mean something):
    OPENBLAS_NUM_THREADS=1 /work/venv/bin/python tools/scipy_yt_sweep.py small
    OPENBLAS_NUM_THREADS=1 /work/venv/bin/python tools/scipy_yt_sweep.py large   # minutes per case

Writes crates/luenberger/tests/data/random_sweep_scipy_yt_{small,large}.json.
kappa_x is cond2 of scipy's returned eigenvector matrix X (columns scaled to unit norm),
kappa_eig is cond2 of numpy's eigenvectors of A - B K (unit columns); pole error is the largest
|achieved - requested| / max(1, |requested|) after an optimal matching.
"""
import datetime
import json
import os
import sys
import time
import warnings

import numpy as np
import scipy
import scipy.signal

sys.path.insert(0, os.path.dirname(__file__))
import placement_cases as pc  # noqa: E402

which = sys.argv[1] if len(sys.argv) > 1 else "small"
small, large = pc.sweep_cases()
cases = small if which == "small" else large
out = []
for seed, n, m in cases:
    a, b, poles = pc.make_case(seed, n, m)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        t0 = time.perf_counter()
        res = scipy.signal.place_poles(a, b, poles, method="YT")
        elapsed = time.perf_counter() - t0
    k = res.gain_matrix
    w, v = np.linalg.eig(a - b @ k)
    out.append(
        {
            "seed": seed,
            "n": n,
            "m": m,
            "a_sum": float(a.sum()),
            "b_sum": float(b.sum()),
            "kappa_x": pc.kappa_unit_columns(res.X),
            "kappa_eig": pc.kappa_unit_columns(v),
            "max_relative_pole_error": pc.max_relative_pole_error(w, poles),
            "nb_iter": int(res.nb_iter) if np.isfinite(res.nb_iter) else -1,
            "converged_warning": any("Convergence" in str(c.message) for c in caught),
            "seconds": elapsed,
        }
    )
    print(seed, n, m, f"{out[-1]['kappa_x']:.3e}", f"{elapsed:.3f}s", flush=True)

doc = {
    "provenance": {
        "script": "tools/scipy_yt_sweep.py " + which,
        "generator": "tools/placement_cases.py (splitmix64; mirrored in tests/common/cases.rs)",
        "scipy": scipy.__version__,
        "numpy": np.__version__,
        "date": datetime.date.today().isoformat(),
        "method": "scipy.signal.place_poles(method='YT') with defaults rtol=1e-3, maxiter=30",
        "timing": "OPENBLAS_NUM_THREADS=" + os.environ.get("OPENBLAS_NUM_THREADS", "unset"),
    },
    "cases": out,
}
path = os.path.join(
    os.path.dirname(__file__), "..", "crates", "luenberger", "tests", "data",
    f"random_sweep_scipy_yt_{which}.json",
)
with open(path, "w") as f:
    json.dump(doc, f, indent=1)
print("wrote", path)
