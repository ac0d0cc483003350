"""Times luenberger's Python API against scipy and python-control in the same process.

    OPENBLAS_NUM_THREADS=1 python tools/bench_python.py            # everything
    OPENBLAS_NUM_THREADS=1 python tools/bench_python.py --overhead # only the binding overhead

The binding overhead section times `luenberger.place` at n = 4 and `linearize_urdf` on long
chains against the same Rust work timed inside the extension (`_core._bench_place_rust`,
`_core._bench_linearize_rust`: a loop in Rust over already converted inputs), in the same process,
and prints the difference per call. Prints, per problem size, the wall time of each call (the minimum over 7 timeit rounds of the mean
per call: what reproduces on a shared, loaded machine), the
ratio to ours, and the placement quality (largest relative pole error and kappa_2(X) of the
closed-loop eigenvectors) so speed is never bought with accuracy. Needs numpy, scipy, control
and an installed luenberger (pip install ./crates/luenberger-py).
"""

import os
import pathlib
import sys
import tempfile
import timeit

if os.environ.get("OPENBLAS_NUM_THREADS") != "1":
    print("note: set OPENBLAS_NUM_THREADS=1 (two BLAS threads slow scipy's YT ~14x on a 2-core machine)",
          file=sys.stderr)

import control  # noqa: E402
import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy import signal  # noqa: E402

import luenberger  # noqa: E402
from chain_urdf import chain_urdf  # noqa: E402


def case(n, m, seed):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m))
    poles = -rng.uniform(0.5, 5.0, n).astype(complex)
    poles[0], poles[1] = complex(-1.0, 0.7), complex(-1.0, -0.7)
    return A, B, poles


def best_time(fn, budget=0.5):
    number = max(1, int(budget / max(timeit.timeit(fn, number=1), 1e-7) / 7))
    return float(min(timeit.repeat(fn, number=number, repeat=7)) / number)


def quality(A, B, K, poles):
    w, X = np.linalg.eig(A - B @ K)
    err = max(min(abs(w - p)) / max(1.0, abs(p)) for p in poles)
    return err, np.linalg.cond(X)


def interleaved(python_call, rust_call, calls, rounds):
    """Per-call minimum over `rounds` short rounds of `calls` calls each, Python and Rust rounds
    alternating. Both are timed with the CPU time of this thread (time.thread_time: other
    processes on a loaded machine do not count; the Rust loop runs on this thread too, and its own
    wall-clock figure is ignored), and the minimum of short rounds is taken."""
    import time
    best_py = best_rust = float("inf")
    for _ in range(rounds):
        start = time.thread_time()
        for _ in range(calls):
            python_call()
        best_py = min(best_py, (time.thread_time() - start) / calls)
        start = time.thread_time()
        rust_call(calls)
        best_rust = min(best_rust, (time.thread_time() - start) / calls)
    return best_py, best_rust


def overhead():
    """Per-call cost of the binding over the Rust work it wraps, measured in the same process."""
    from luenberger import _core

    print("\nbinding overhead: Python call minus the same Rust work timed inside the extension "
          "(thread CPU time, minimum per call over short interleaved rounds)")
    A, B, p = case(4, 2, 11)
    t_py, t_rust = interleaved(lambda: luenberger.place(A, B, p), lambda k: _core._bench_place_rust(A, B, p, k),
                               calls=50, rounds=300)
    print(f"place n=4 m=2 (ndarray inputs): python {t_py*1e6:.2f} us, rust luenberger::place {t_rust*1e6:.2f} us, "
          f"overhead {(t_py - t_rust)*1e6:.2f} us")
    Al, Bl, pl = A.tolist(), B.tolist(), p.tolist()
    t_py, t_rust = interleaved(lambda: luenberger.place(Al, Bl, pl), lambda k: _core._bench_place_rust(A, B, p, k),
                               calls=50, rounds=100)
    print(f"place n=4 m=2 (nested lists):   python {t_py*1e6:.2f} us, rust luenberger::place {t_rust*1e6:.2f} us, "
          f"overhead {(t_py - t_rust)*1e6:.2f} us")
    with tempfile.TemporaryDirectory() as tmp:
        for links, calls, rounds in ((100, 5, 10), (1000, 1, 3)):
            path = pathlib.Path(tmp) / f"chain{links}.urdf"
            path.write_text(chain_urdf(links))
            q0 = [0.1] * links
            t_py, t_rust = interleaved(lambda: luenberger.linearize_urdf(path, q0),
                                       lambda k: _core._bench_linearize_rust(path, q0, k), calls=calls, rounds=rounds)
            print(f"linearize_urdf chain of {links} links (n = {2 * links}): python {t_py*1e3:.3f} ms, "
                  f"rust load+linearize {t_rust*1e3:.3f} ms, overhead {(t_py - t_rust)*1e3:.3f} ms "
                  f"({(t_py - t_rust) / t_rust * 100:.1f} %)")


def main():
    if "--overhead" in sys.argv:
        print(f"numpy {np.__version__}, luenberger {luenberger.__version__}, "
              f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
        overhead()
        return
    print(f"numpy {np.__version__}, scipy {scipy.__version__}, control {control.__version__}, "
          f"luenberger {luenberger.__version__}, OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}")
    print("\nplace (state feedback, n states, m inputs); times are minima over rounds of the mean per call")
    print(f"{'n':>3} {'m':>3} | {'ours':>10} {'scipy YT':>10} {'ratio':>7} {'KNV0':>10} {'ratio':>7} "
          f"{'ctrl.place':>10} {'ratio':>7} | {'err ours':>9} {'err YT':>9} {'k ours':>8} {'k YT':>8}")
    for n, m in [(4, 2), (6, 3), (8, 4), (14, 7)]:
        A, B, p = case(n, m, 7 + n)
        t_ours = best_time(lambda: luenberger.place(A, B, p))
        t_yt = best_time(lambda: signal.place_poles(A, B, p, method="YT"))
        t_knv = best_time(lambda: signal.place_poles(A, B, p.real if np.all(p.imag == 0) else p, method="KNV0")) \
            if np.all(p.imag == 0) else float("nan")
        t_ctrl = best_time(lambda: control.place(A, B, p))
        e_ours, k_ours = quality(A, B, luenberger.place(A, B, p).gain, p)
        e_yt, k_yt = quality(A, B, signal.place_poles(A, B, p).gain_matrix, p)
        print(f"{n:>3} {m:>3} | {t_ours*1e6:>8.1f}us {t_yt*1e6:>8.1f}us {t_yt/t_ours:>6.0f}x "
              f"{t_knv*1e6:>8.1f}us {t_knv/t_ours:>6.0f}x {t_ctrl*1e6:>8.1f}us {t_ctrl/t_ours:>6.0f}x | "
              f"{e_ours:>9.1e} {e_yt:>9.1e} {k_ours:>8.2f} {k_yt:>8.2f}")
    print("(KNV0 refuses complex poles: 'nan' there.)")

    print("\nc2d ZOH (n states, n/2 inputs, n outputs)")
    print(f"{'n':>3} | {'ours':>10} {'cont2discrete':>13} {'ratio':>7} | {'max |diff|':>10}")
    for n in (4, 14, 50, 200):
        rng = np.random.default_rng(n)
        A = rng.standard_normal((n, n)) / np.sqrt(n)
        B = rng.standard_normal((n, max(1, n // 2)))
        C = np.eye(n)
        D = np.zeros((n, B.shape[1]))
        t_ours = best_time(lambda: luenberger.c2d(A, B, C, D, dt=0.01))
        t_sp = best_time(lambda: signal.cont2discrete((A, B, C, D), 0.01, method="zoh"))
        ours = luenberger.c2d(A, B, C, D, dt=0.01)
        theirs = signal.cont2discrete((A, B, C, D), 0.01, method="zoh")
        diff = max(np.max(np.abs(o - t)) for o, t in zip(ours[:2], theirs[:2]))
        print(f"{n:>3} | {t_ours*1e6:>8.1f}us {t_sp*1e6:>11.1f}us {t_sp/t_ours:>6.1f}x | {diff:>10.1e}")
    overhead()


if __name__ == "__main__":
    main()
