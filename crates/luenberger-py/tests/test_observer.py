"""The runtime observer from Python: exact on Drake's integer case, the lesson's experiment."""

import numpy as np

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
