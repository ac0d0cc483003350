"""Parity with scipy and python-control: eigenvalues (never MIMO gains), matrices, discretization."""

import numpy as np
import pytest

import luenberger
from conftest import assert_poles_close, random_controllable

signal = pytest.importorskip("scipy.signal")
control = pytest.importorskip("control")


@pytest.mark.parametrize("n,m", [(2, 1), (4, 2), (6, 3), (8, 1), (10, 4), (14, 7)])
def test_place_matches_scipy_and_control_on_eigenvalues(rng, n, m):
    for _ in range(5):
        A, B, poles = random_controllable(rng, n, m)
        ours = luenberger.place(A, B, poles)
        # First-order eigenvalue perturbation: |dλ| <= κ(X) ‖E‖, with ‖E‖ ~ eps ‖A − BK‖ from
        # forming and diagonalizing the closed loop. Random single-input systems reach κ ~ 1e8.
        scale = np.linalg.norm(A - B @ ours.gain, 2)
        tol = max(1e-8, 100 * ours.eigenvector_condition * np.finfo(float).eps * scale)
        assert_poles_close(np.linalg.eigvals(A - B @ ours.gain), poles, rtol=tol, atol=tol)
        assert_poles_close(ours.achieved_poles, poles, rtol=tol, atol=tol)
        assert ours.max_relative_pole_error <= tol
        theirs = signal.place_poles(A, B, poles)
        # scipy's own accuracy is looser on some of these cases (YT stops early); sanity only.
        assert_poles_close(np.linalg.eigvals(A - B @ theirs.gain_matrix), poles, rtol=max(tol, 1e-6), atol=max(tol, 1e-6))
        if m == 1 or len(set(np.round(poles, 12))) == n:
            K = control.place(A, B, poles)
            assert_poles_close(np.linalg.eigvals(A - B @ K), poles, rtol=max(tol, 1e-6), atol=max(tol, 1e-6))
        # Robustness: our eigenvector condition number is no worse than scipy's YT beyond noise.
        X = np.linalg.eig(A - B @ theirs.gain_matrix)[1]
        assert ours.eigenvector_condition <= 1.5 * np.linalg.cond(X) + 1e-9


def test_observer_gain_is_the_dual_placement(rng):
    A, B, poles = random_controllable(rng, 6, 2)
    C = B.T
    ours = luenberger.observer_gain(A, C, poles)
    assert ours.gain.shape == (6, 2)
    assert_poles_close(np.linalg.eigvals(A - ours.gain @ C), poles)
    dual = signal.place_poles(A.T, C.T, poles).gain_matrix.T
    assert_poles_close(np.linalg.eigvals(A - dual @ C), poles)


def test_current_form_places_poles_of_I_minus_MC_times_Ad(rng):
    Ad = np.array([[1.0, 0.001, 0, 0], [0, 0.999, 0, 0], [0, 0, 1, 0.001], [0, 0, 0, 0.999]])
    C = np.array([[1.0, 0, 0, 0], [0, 0, 1, 0]])
    poles = [0.3, 0.35, 0.4, 0.45]
    r = luenberger.observer_gain(Ad, C, poles, form="current", dt=1e-3)
    assert_poles_close(np.linalg.eigvals((np.eye(4) - r.gain @ C) @ Ad), poles)


def test_ctrb_obsv_match_control():
    A = [[1.2, -2.3], [3.4, -4.5]]
    B = [[5.8, 6.9], [8.0, 9.1]]
    np.testing.assert_allclose(luenberger.ctrb(A, B), control.ctrb(A, B), rtol=1e-14)
    np.testing.assert_allclose(luenberger.obsv(A, B), control.obsv(A, B), rtol=1e-14)
    np.testing.assert_allclose(luenberger.ctrb(A, B), luenberger.obsv(np.transpose(A), np.transpose(B)).T)
    # python-control's hand cases (statefbk_test.py)
    assert luenberger.ctrb([[1, 2], [3, 4]], [5, 7]).tolist() == [[5, 19], [7, 43]]
    assert luenberger.obsv([[1, 2], [3, 4]], [[5, 6], [7, 8]]).tolist() == [[5, 6], [7, 8], [23, 34], [31, 46]]


@pytest.mark.parametrize("method", ["zoh", "foh", "bilinear", "euler", "backward_diff"])
def test_c2d_matches_cont2discrete(rng, method):
    for n in (2, 4, 7):
        A = rng.standard_normal((n, n))
        B = rng.standard_normal((n, 2))
        C = rng.standard_normal((3, n))
        D = rng.standard_normal((3, 2))
        ours = luenberger.c2d(A, B, C, D, dt=0.05, method=method)
        theirs = signal.cont2discrete((A, B, C, D), 0.05, method=method)[:4]
        for o, t in zip(ours, theirs):
            np.testing.assert_allclose(o, t, rtol=1e-11, atol=1e-13)


def test_any_memory_layout_gives_the_same_result(rng):
    # Fortran-ordered, transposed and strided views reach the core without a copy in Python.
    A = rng.standard_normal((8, 8))
    B = rng.standard_normal((6, 4))
    ref = luenberger.c2d(A[::2, ::2].copy(), B.T[:, ::2].copy(), dt=0.1)
    got = luenberger.c2d(np.asfortranarray(A)[::2, ::2], B.T[:, ::2], dt=0.1)
    for r, g in zip(ref, got):
        np.testing.assert_array_equal(r, g)


def test_c2d_reference_values_of_scipys_suite():
    # scipy/signal/tests/test_cont2discrete.py, zoh
    A, B = np.eye(2), [[0.5], [0.5]]
    C, D = [[0.75, 1.0], [1.0, 1.0], [1.0, 0.25]], [[0.0], [0.0], [-0.33]]
    Ad, Bd, Cd, Dd = luenberger.c2d(A, B, C, D, dt=0.5)
    np.testing.assert_allclose(Ad, 1.648721270700128 * np.eye(2), rtol=1e-14)
    np.testing.assert_allclose(Bd, [[0.324360635350064], [0.324360635350064]], rtol=1e-14)
    np.testing.assert_array_equal(Cd, C)
    np.testing.assert_array_equal(Dd, D)


def test_observability_report_finds_the_hidden_mode():
    # SLICOT AB01ND data, dual use: (A^T, B^T) is unobservable but detectable (hidden mode -2).
    A = np.array([[-1.0, 0, 0], [-2, -2, -2], [-1, 0, -3]])
    B = np.array([[1.0, 0], [0, 2], [0, 1]])
    r = luenberger.observability(A.T, B.T)
    assert not r.observable and r.detectable and r.status == "detectable"
    assert len(r.hidden_modes) == 1 and abs(r.hidden_modes[0] + 2) < 1e-10
    lost = [m for m in r.modes if m.verdict == "lost"]
    assert len(lost) == 1 and abs(lost[0].eigenvalue + 2) < 1e-10
    assert luenberger.controllability(A, B).staircase_order == 2
