"""The runtime observer from Python: exact on Drake's integer case, the lesson's experiment."""

import pathlib

import numpy as np
import pytest

import luenberger


def test_drake_integer_case_is_exact():
    A = [[1.0, 2, 3], [4, 5, 6], [7, 8, 9]]
    obs = luenberger.Observer(A, [10.0, 11, 12], [[16.0, 17, 18], [19, 20, 21]], [[24.0, 25], [26, 27], [28, 29]],
                              D=[[22.0], [23]])
    obs.reset([1, 2, 3])
    obs.update([5, 6], [4])
    assert obs.estimate().tolist() == [-9634.0, -10402.0, -11170.0]


def lesson_model():
    d, b, ts = 1.0, 5.0, 1e-3
    # state order [q1, q2, qd1, qd2]
    Ac = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -d, 0], [0, 0, 0, -d]], dtype=float)
    Bc = np.array([[0, 0], [0, 0], [b, 0], [0, b]], dtype=float)
    C = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])
    Ad, Bd, _, _ = luenberger.c2d(Ac, Bc, C, dt=ts)
    return Ad, Bd, C


def test_lesson_experiment_converges():
    Ad, Bd, C = lesson_model()
    L = luenberger.observer_gain(Ad, C, [0.3, 0.35, 0.4, 0.45], dt=1e-3).gain
    obs = luenberger.Observer(Ad, Bd, C, L)
    x = np.array([0.1, -0.2, 0.0, 0.0])
    u = np.zeros(2)
    for _ in range(1000):
        y = C @ x
        obs.update(y, u)
        x = Ad @ x + Bd @ u
    assert np.max(np.abs(x - obs.estimate())) < 1e-12


def test_run_equals_repeated_update_and_numpy_formula():
    Ad, Bd, C = lesson_model()
    L = luenberger.observer_gain(Ad, C, [0.3, 0.35, 0.4, 0.45], dt=1e-3).gain
    rng = np.random.default_rng(1)
    ys, us = rng.standard_normal((50, 2)), rng.standard_normal((50, 2))
    a = luenberger.Observer(Ad, Bd, C, L)
    b = luenberger.Observer(Ad, Bd, C, L)
    out = a.run(ys, us)
    xhat = np.zeros(4)
    for k in range(50):
        b.update(ys[k], us[k])
        assert b.estimate().tolist() == out[k].tolist()
        xhat = Ad @ xhat + Bd @ us[k] + L @ (ys[k] - C @ xhat)
        np.testing.assert_allclose(out[k], xhat, rtol=1e-12, atol=1e-12)


def test_operating_point_is_added_and_subtracted():
    Ad, Bd, C = lesson_model()
    L = luenberger.observer_gain(Ad, C, [0.3, 0.35, 0.4, 0.45], dt=1e-3).gain
    x0 = np.array([0.5, -0.3, 0, 0])
    obs = luenberger.Observer(Ad, Bd, C, L, x0=x0, y0=C @ x0)
    obs.reset(x0)
    obs.update(C @ x0, [0, 0])
    np.testing.assert_allclose(obs.estimate(), x0, atol=1e-15)


def numpy_loop(Ad, Bd, C, L, form, xhat0, ys, us):
    """The predictor and current formulas of the docs, written out in numpy (deviation = raw here)."""
    out, xhat = [], np.array(xhat0, dtype=float)
    for k in range(len(ys)):
        if form == "predictor":
            xhat = Ad @ xhat + Bd @ us[k] + L @ (ys[k] - C @ xhat)
        else:
            xbar = xhat if k == 0 else Ad @ xhat + Bd @ us[k - 1]
            xhat = xbar + L @ (ys[k] - C @ xbar)
        out.append(xhat.copy())
    return np.array(out)


def stable_random_model(rng, n, m, p):
    A = rng.standard_normal((n, n))
    Ad = 0.95 * A / np.max(np.abs(np.linalg.eigvals(A)))
    return Ad, rng.standard_normal((n, m)), rng.standard_normal((p, n))


def panda_model():
    urdf = pathlib.Path(__file__).resolve().parents[2] / "luenberger-robot" / "tests" / "data" / "robots" / "panda.urdf"
    joints = [f"panda_joint{i}" for i in range(1, 8)]
    lin = luenberger.linearize_urdf(urdf, [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785], joints=joints,
                                    lock={"panda_finger_joint1": 0.0})
    assert lin.A.shape == (14, 14)
    return luenberger.c2d(lin.A, lin.B, lin.C, dt=1e-3)


@pytest.mark.parametrize("form", ["predictor", "current"])
def test_any_size_matches_the_numpy_formulas(form):
    """6 states, 2 inputs, 3 outputs (no compiled kernel: the run-time-sized runtime) and the
    14-state Panda (compiled kernel), 1000 steps each, against the numpy loop to 1e-12."""
    rng = np.random.default_rng(6)
    Ad, Bd, C = stable_random_model(rng, 6, 2, 3)
    poles = [0.3, 0.35, 0.4, 0.45, 0.5, 0.55]
    panda = panda_model()
    cases = [(Ad, Bd, C, poles, 1e-2), (panda.A, panda.B, panda.C, list(np.linspace(0.80, 0.93, 14)), 1e-3)]
    for Ad, Bd, C, poles, dt in cases:
        n, m, p = Ad.shape[0], Bd.shape[1], C.shape[0]
        L = luenberger.observer_gain(Ad, C, poles, form=form, dt=dt).gain
        ys, us = rng.standard_normal((1000, p)), rng.standard_normal((1000, m))
        xhat0 = rng.standard_normal(n)
        obs = luenberger.Observer(Ad, Bd, C, L, form=form)
        obs.reset(xhat0)
        got = obs.run(ys, us)
        want = numpy_loop(Ad, Bd, C, L, form, xhat0, ys, us)
        scale = np.maximum(1.0, np.max(np.abs(want), axis=1, keepdims=True))
        assert np.max(np.abs(got - want) / scale) <= 1e-12, (n, form)


def test_fixed_and_run_time_sized_kernels_agree():
    panda = panda_model()
    L = luenberger.observer_gain(panda.A, panda.C, list(np.linspace(0.80, 0.93, 14)), dt=1e-3).gain
    rng = np.random.default_rng(14)
    ys, us = rng.standard_normal((300, 7)), rng.standard_normal((300, 7))
    for form in ("predictor", "current"):
        fixed = luenberger.Observer(panda.A, panda.B, panda.C, L, form=form, kernel="fixed").run(ys, us)
        dyn = luenberger.Observer(panda.A, panda.B, panda.C, L, form=form, kernel="dynamic").run(ys, us)
        assert np.max(np.abs(fixed - dyn)) <= 1e-15 * np.max(np.abs(fixed))


def test_kernel_choice_is_checked():
    rng = np.random.default_rng(3)
    Ad, Bd, C = stable_random_model(rng, 6, 2, 3)
    L = luenberger.observer_gain(Ad, C, [0.3, 0.35, 0.4, 0.45, 0.5, 0.55], dt=1e-2).gain
    with pytest.raises(luenberger.LuenbergerError, match="no fixed-size runtime observer"):
        luenberger.Observer(Ad, Bd, C, L, kernel="fixed")
    with pytest.raises(luenberger.LuenbergerError, match="unknown kernel"):
        luenberger.Observer(Ad, Bd, C, L, kernel="fast")
    with pytest.raises(luenberger.LuenbergerError, match="kernel must be"):
        luenberger.Observer(Ad, Bd, C, L, kernel=3)
