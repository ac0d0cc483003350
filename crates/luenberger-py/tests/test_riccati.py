"""dare, care, lqr, dlqr, lqe, dlqe and kalman (issue #14) against python-control with the slycot
backend (SLICOT SB02OD) and scipy on seeded random stabilizable/detectable systems, the pinned
cases of the issue, the deployment of both Kalman forms on the runtime observer, and the typed
errors. Solutions X are unique (the stabilizing one), so they are compared entrywise; so are the
LQR and Kalman gains, which X determines. Eigenvalues are matched as complex numbers."""

import numpy as np
import pytest

import luenberger
from conftest import assert_poles_close
from luenberger import LuenbergerError

control = pytest.importorskip("control")
pytest.importorskip("slycot")
sla = pytest.importorskip("scipy.linalg")

# Agreement asked by issue #14 on the solution; gains go through one more solve.
RTOL_X = 1e-9
RTOL_GAIN = 1e-8


def rel_err(x, ref):
    x, ref = np.asarray(x), np.asarray(ref)
    assert x.shape == ref.shape, (x.shape, ref.shape)
    return float(np.abs(x - ref).max() / max(np.abs(ref).max(), 1e-300))


def random_system(rng, n, discrete, cross):
    """A random stabilizable and detectable problem with some unstable open-loop modes."""
    m, p = 1 + n % 3, 1 + (n + 1) % 3
    a = rng.standard_normal((n, n)) / np.sqrt(n)
    if discrete:
        a *= 1.1 / max(abs(np.linalg.eigvals(a)))
    else:
        a -= (max(np.linalg.eigvals(a).real) - 0.2) * np.eye(n)
    b = rng.standard_normal((n, m))
    c = rng.standard_normal((p, n))
    z = rng.standard_normal((n + m, n + m + 2))
    joint = z @ z.T / (n + m) + 0.1 * np.eye(n + m)  # [[Q, N], [N^T, R]] positive definite
    if cross:
        q, r, s = joint[:n, :n], joint[n:, n:], joint[:n, n:]
    else:
        q, r, s = c.T @ c + 0.01 * np.eye(n), joint[n:, n:], None
    return a, b, c, q, r, s


CASES = [(n, d, x) for n in (2, 3, 5, 8, 12, 20) for d in (True, False) for x in (False, True)]


@pytest.mark.parametrize("n,discrete,cross", CASES)
def test_riccati_and_lqr_match_slycot_and_scipy(n, discrete, cross):
    rng = np.random.default_rng(1400 + 10 * n + 2 * discrete + cross)
    a, b, _, q, r, s = random_system(rng, n, discrete, cross)
    x, e, g = (luenberger.dare if discrete else luenberger.care)(a, b, q, r, s)
    xr, er, gr = (control.dare if discrete else control.care)(a, b, q, r, s, method="slycot")
    xs = (sla.solve_discrete_are if discrete else sla.solve_continuous_are)(a, b, q, r, s=s)
    assert rel_err(x, xr) <= RTOL_X
    assert rel_err(x, xs) <= RTOL_X
    assert rel_err(g, gr) <= RTOL_GAIN
    # python-control's continuous eigenvalues are single precision: the reference spectrum is
    # eig(A - B G_anchor) in double precision.
    assert_poles_close(e, np.linalg.eigvals(a - b @ gr), rtol=1e-8, atol=1e-10)
    assert np.allclose(x, x.T, rtol=0, atol=1e-12 * np.abs(x).max())
    # The LQR wrappers: python-control's (K, S, E) order, the same solution.
    lq = luenberger.dlqr if discrete else luenberger.lqr
    k, s_, e2 = lq(a, b, q, r, s) if cross else lq(a, b, q, r)
    kr, sr, e2r = (control.dlqr if discrete else control.lqr)(*((a, b, q, r, s) if cross else (a, b, q, r)))
    assert rel_err(k, kr) <= RTOL_GAIN and rel_err(s_, sr) <= RTOL_X
    assert_poles_close(e2, np.linalg.eigvals(a - b @ kr), rtol=1e-8, atol=1e-10)
    assert_poles_close(np.linalg.eigvals(a - b @ k), e2, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("n,discrete,cross", CASES)
def test_kalman_gains_match_python_control(n, discrete, cross):
    rng = np.random.default_rng(1500 + 10 * n + 2 * discrete + cross)
    a, _, c, _, _, _ = random_system(rng, n, discrete, cross)
    # Quarter-integer G: G QN G^T is exactly symmetric (python-control tests symmetry to eps absolute).
    g = rng.integers(-4, 5, size=(n, max(1, n // 2))) / 4.0
    qn = 0.5 * np.eye(g.shape[1])
    rn = 0.1 * np.eye(c.shape[0]) + 0.05 * np.ones((c.shape[0],) * 2)
    nn = 0.01 * rng.standard_normal((g.shape[1], c.shape[0])) if cross else None
    args = (a, g, c, qn, rn) + ((nn,) if cross else ())
    l, p, e = (luenberger.dlqe if discrete else luenberger.lqe)(*args)
    if cross:
        # python-control 0.10 does not implement NN: scipy's solver on the dual problem is the
        # anchor, with the gain formulas of the docstrings.
        are = sla.solve_discrete_are if discrete else sla.solve_continuous_are
        pr = are(a.T, c.T, g @ qn @ g.T, rn, s=g @ nn)
        if discrete:
            lr = (a @ pr @ c.T + g @ nn) @ np.linalg.inv(c @ pr @ c.T + rn)
        else:
            lr = (pr @ c.T + g @ nn) @ np.linalg.inv(rn)
    else:
        lr, pr, _ = (control.dlqe if discrete else control.lqe)(*args)
    assert rel_err(p, pr) <= RTOL_X and rel_err(l, lr) <= RTOL_GAIN
    assert_poles_close(e, np.linalg.eigvals(a - lr @ c), rtol=1e-8, atol=1e-10)
    assert_poles_close(np.linalg.eigvals(a - l @ c), e, rtol=1e-8, atol=1e-10)


@pytest.mark.parametrize("n", [2, 4, 9])
def test_kalman_holds_both_discrete_forms(n):
    rng = np.random.default_rng(1600 + n)
    a, _, c, _, _, _ = random_system(rng, n, True, False)
    g = rng.integers(-4, 5, size=(n, 2)) / 4.0  # exact products (see above)
    g[0, 0] = 1.0  # never an all-zero G
    qn, rn = 0.5 * np.eye(2), 0.2 * np.eye(c.shape[0])
    k = luenberger.kalman(a, g, c, qn, rn, dt=0.01)
    assert k.discrete and k.dt == 0.01 and k.status == "converged" and k.warnings == []
    lr, pr, er = control.dlqe(a, g, c, qn, rn)
    assert rel_err(k.predictor_gain, lr) <= RTOL_GAIN and rel_err(k.a_priori, pr) <= RTOL_X
    p = k.a_priori
    s = c @ p @ c.T + rn
    m = p @ c.T @ np.linalg.inv(s)  # filter gain from the a-priori covariance, independently
    assert rel_err(k.filter_gain, m) <= RTOL_GAIN
    assert rel_err(k.predictor_gain, a @ m) <= RTOL_GAIN  # L = A M without cross covariance
    assert rel_err(k.a_posteriori, (np.eye(n) - m @ c) @ p) <= RTOL_GAIN
    # The a-priori covariance propagates the a-posteriori one: P = A Z A^T + G W G^T.
    assert rel_err(a @ k.a_posteriori @ a.T + g @ qn @ g.T, p) <= RTOL_X
    assert_poles_close(np.linalg.eigvals((np.eye(n) - k.filter_gain @ c) @ a), k.poles, rtol=1e-8, atol=1e-10)
    assert k.residual < 1e-12 and k.condition >= 1.0


def test_pinned_double_integrator_lqe():
    # Drake kalman_filter_test / SLICOT SB02OD: L = [sqrt 3, 1] to 1e-12.
    L, P, E = luenberger.lqe([[0, 1], [0, 0]], np.eye(2), [[1, 0]], np.eye(2), [[1]])
    assert np.abs(L[:, 0] - [np.sqrt(3), 1.0]).max() <= 1e-12
    assert np.abs(P - [[np.sqrt(3), 1], [1, np.sqrt(3)]]).max() <= 1e-12
    assert_poles_close(E, np.roots([1, np.sqrt(3), 1]), rtol=1e-12, atol=1e-12)
    k = luenberger.kalman([[0, 1], [0, 0]], np.eye(2), [[1, 0]], np.eye(2), [[1]])
    assert not k.discrete and k.dt is None and k.filter_gain is None and k.a_posteriori is None
    assert np.abs(k.predictor_gain[:, 0] - [np.sqrt(3), 1.0]).max() <= 1e-12


def test_pinned_scalar_discrete_forms():
    # A = 0, G = 0.1, C = 1, QN = 10, RN = 2: predictor gain 0, filter gain 1/21, P = 0.1.
    L, P, E = luenberger.dlqe([[0]], [[0.1]], [[1]], [[10]], [[2]])
    Lr, Pr, _ = control.dlqe(np.zeros((1, 1)), [[0.1]], [[1.0]], [[10.0]], [[2.0]])
    assert L[0, 0] == 0.0 and abs(P[0, 0] - 0.1) <= 1e-15
    assert abs(L[0, 0] - Lr[0, 0]) <= 1e-15 and abs(P[0, 0] - Pr[0, 0]) <= 1e-15
    k = luenberger.kalman([[0]], [[0.1]], [[1]], [[10]], [[2]], dt=0.01)
    assert k.predictor_gain[0, 0] == 0.0
    assert abs(k.filter_gain[0, 0] - 1 / 21) <= 1e-15
    assert abs(k.a_posteriori[0, 0] - 0.1 * 2 / 2.1) <= 1e-15


def test_statespace_arguments_as_python_control():
    sys = luenberger.c2d([[0, 1], [0, 0]], [0, 1], [1, 0], dt=0.1)
    k1, s1, _ = luenberger.dlqr(sys, np.eye(2), [[1]])
    k2, s2, _ = luenberger.dlqr(sys.A, sys.B, np.eye(2), [[1]])
    assert np.array_equal(k1, k2) and np.array_equal(s1, s2)
    l1, p1, _ = luenberger.dlqe(sys, [[1.0]], [[0.5]])  # G = sys.B
    l2, p2, _ = luenberger.dlqe(sys.A, sys.B, sys.C, [[1.0]], [[0.5]])
    assert np.array_equal(l1, l2) and np.array_equal(p1, p2)
    k = luenberger.kalman(sys, [[1.0]], [[0.5]])
    assert k.dt == 0.1 and np.array_equal(k.predictor_gain, l1)
    with pytest.raises(LuenbergerError, match="use dlqr"):
        luenberger.lqr(sys, np.eye(2), [[1]])
    with pytest.raises(LuenbergerError, match="use lqe"):
        luenberger.dlqe(luenberger.StateSpace([[0, 1], [0, 0]], [0, 1], [1, 0]), [[1.0]], [[0.5]])
    with pytest.raises(LuenbergerError, match="dt=0.1 and dt=0.2"):
        luenberger.kalman(sys, [[1.0]], [[0.5]], dt=0.2)


def _check_error_recursion(k, a, c, steps=25):
    """Runs the runtime observer in each form with the gain of that form and checks that the
    estimation error obeys the form's error dynamics from one sample to the next."""
    n = a.shape[0]
    b = np.zeros((n, 1))
    rng = np.random.default_rng(7)
    for form, gain, f in (("predictor", k.predictor_gain, a - k.predictor_gain @ c),
                          ("current", k.filter_gain, (np.eye(n) - k.filter_gain @ c) @ a)):
        obs = luenberger.Observer(a, b, c, gain, form=form)
        obs.reset(np.zeros(n))
        x = rng.standard_normal(n)
        errors = []
        for _ in range(steps):
            if form == "predictor":  # update(y[k]) gives xhat[k+1|k]
                obs.update(c @ x, [0.0])
                x = a @ x
            else:  # update(y[k]) gives xhat[k|k]
                x = a @ x
                obs.update(c @ x, [0.0])
            errors.append(x - obs.estimate())
        for e0, e1 in zip(errors[1:], errors[2:]):
            assert np.allclose(e1, f @ e0, rtol=0, atol=1e-12 * np.abs(errors[0]).max()), form


def test_both_kalman_forms_deploy_on_the_runtime_observer():
    a = np.array([[1.0, 0.01], [0.0, 1.0]])
    c = np.array([[1.0, 0.0]])
    k = luenberger.kalman(a, np.eye(2), c, np.diag([1e-6, 1e-4]), [[1e-4]], dt=0.01)
    _check_error_recursion(k, a, c)


def test_errors_are_typed_and_name_the_mode():
    with pytest.raises(LuenbergerError, match=r"not stabilizable.*|.*1\.5.*not stabilizable"):
        luenberger.dare([[1.5, 0], [0, 0.5]], [[0], [1]], np.eye(2), [[1]])
    with pytest.raises(LuenbergerError, match="1.5"):
        luenberger.dlqr([[1.5, 0], [0, 0.5]], [[0], [1]], np.eye(2), [[1]])
    with pytest.raises(LuenbergerError, match="not detectable"):
        luenberger.dlqe([[1.5, 0], [0, 0.5]], np.eye(2), [[0, 1]], np.eye(2), [[1]])
    with pytest.raises(LuenbergerError, match="not detectable"):
        luenberger.lqe([[0.5, 0], [0, -1]], np.eye(2), [[0, 1]], np.eye(2), [[1]])
    with pytest.raises(LuenbergerError, match="positive definite"):
        luenberger.lqr([[0, 1], [0, 0]], [0, 1], np.eye(2), [[0]])
    with pytest.raises(LuenbergerError, match="positive definite"):
        luenberger.dlqe([[0.5]], [[1]], [[1]], [[1]], [[-1]])
    with pytest.raises(LuenbergerError, match="symmetric"):
        luenberger.care([[0, 1], [0, 0]], [0, 1], [[1, 2], [0, 1]], [[1]])
    with pytest.raises(LuenbergerError, match="finite|NaN|nan"):
        luenberger.care([[np.nan]], [[1]], [[1]], [[1]])
    with pytest.raises(LuenbergerError, match="QN"):
        luenberger.dlqe(np.eye(2), np.eye(2), [[1, 0]], np.eye(3), [[1]])
    with pytest.raises(LuenbergerError, match="R"):
        luenberger.dare(np.eye(2), [[1], [0]], np.eye(2), np.eye(2))
    with pytest.raises(LuenbergerError, match="5 or 6 arguments"):
        luenberger.lqe(np.eye(2), np.eye(2), [[1, 0]], np.eye(2))
    with pytest.raises(LuenbergerError, match="Q and R"):
        luenberger.lqr(np.eye(2), [[1], [0]])
    with pytest.raises(LuenbergerError, match="dt"):
        luenberger.kalman([[0.5]], [[1]], [[1]], [[1]], [[1]], dt=-1.0)
