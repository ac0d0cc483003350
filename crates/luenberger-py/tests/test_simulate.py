"""luenberger.simulate (issue #12): the deployed runtime in closed loop from Python, against the
lesson's numpy loop, with a continuous ZOH plant, encoders, and rejected inputs."""

import doctest

import numpy as np
import pytest
from scipy.linalg import expm

import luenberger
from luenberger import LuenbergerError

# The lesson's 2-DOF joint model, state [q1, qd1, q2, qd2] (lesson section 6).
A = np.array([[0, 1, 0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1], [0, 0, 0, -1.0]])
B = np.array([[0, 0], [5.0, 0], [0, 0], [0, 5.0]])
C = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0]])
TS = 0.001
POLES = [0.3, 0.35, 0.4, 0.45]
X0 = [0.1, 0.0, -0.2, 0.0]
# Agreement of the runtime's trajectory with the numpy loop on the same gain: both evaluate the
# same affine recursion in f64, in different operation orders.
NUMPY_RTOL = 1e-12


def lesson_sys():
    return luenberger.c2d(A, B, C, dt=TS)


def numpy_loop(ad, bd, c, gain, x0, steps, u=None):
    """The lesson's loop in the simulation's indexing: at k record x[k] and xhat[k|k-1], measure
    y[k] = C x[k], then advance both."""
    u = np.zeros(bd.shape[1]) if u is None else np.asarray(u, float)
    x, xhat = np.array(x0, float), np.zeros(ad.shape[0])
    xs, xh = [], []
    for _ in range(steps):
        xs.append(x.copy())
        xh.append(xhat.copy())
        y = c @ x
        xhat = ad @ xhat + bd @ u + gain @ (y - c @ xhat)
        x = ad @ x + bd @ u
    return np.array(xs), np.array(xh)


def test_lesson_experiment_final_error_below_1e_12_and_matches_numpy():
    sys = lesson_sys()
    r = luenberger.simulate(sys, POLES, X0, 1000, xhat0=np.zeros(4))
    assert r.status == "completed" and r.steps_run == 1000
    for name, shape in [("states", (1000, 4)), ("estimates", (1000, 4)), ("measurements", (1000, 2)),
                        ("inputs", (1000, 2))]:
        assert getattr(r, name).shape == shape, name
    assert r.times.shape == (1000,) and r.times[1] == pytest.approx(TS)
    assert r.metrics["final_error"] < 1e-12
    assert r.error_norms[0] == pytest.approx(np.linalg.norm(X0))
    # The gain places the requested poles (invariant, not the non-unique MIMO gain).
    eig = np.linalg.eigvals(sys.A - r.gain @ sys.C)
    assert np.allclose(np.sort(eig.real), POLES, atol=1e-10) and np.allclose(eig.imag, 0, atol=1e-10)
    xs, xh = numpy_loop(sys.A, sys.B, sys.C, r.gain, X0, 1000)
    scale = np.abs(xs).max()
    assert np.abs(r.states - xs).max() <= NUMPY_RTOL * scale
    assert np.abs(r.estimates - xh).max() <= NUMPY_RTOL * scale
    assert np.allclose(r.error_norms, np.linalg.norm(xs - xh, axis=1), rtol=0, atol=NUMPY_RTOL * scale)
    assert r.metrics["settling_steps"] is not None and r.metrics["settling_steps"] < 100


def test_current_form_on_a_continuous_plant_with_zoh():
    # The plant is the continuous model integrated exactly over each period with the input
    # held: it equals the ZOH discretization, so the error still obeys (I - M C) Ad.
    sys = lesson_sys()
    plant = luenberger.StateSpace(A, B, C)
    u = [0.2, -0.1]
    r = luenberger.simulate(sys, POLES, X0, 300, form="current", plant=plant, u=u)
    assert r.metrics["final_error"] < 1e-12
    # The true trajectory is the exact ZOH solution, from the block exponential.
    m = np.zeros((6, 6))
    m[:4, :4], m[:4, 4:] = A, B
    e = expm(m * TS)
    x = np.array(X0)
    for k in range(300):
        assert np.allclose(r.states[k], x, rtol=0, atol=1e-12)
        x = e[:4, :4] @ x + e[:4, 4:] @ np.array(u)
    assert np.allclose(r.inputs, np.tile(u, (300, 1)))


def test_encoder_quantizes_adds_seeded_noise_and_delays():
    sys = lesson_sys()
    counts = 2 ** 16
    q = 2 * np.pi / counts
    r = luenberger.simulate(sys, POLES, X0, 200, counts_per_revolution=counts)
    assert np.allclose(r.measurements / q, np.round(r.measurements / q), atol=1e-9)
    assert np.abs(r.measurements - r.states[:, [0, 2]]).max() <= q / 2 + 1e-15
    a = luenberger.simulate(sys, POLES, X0, 200, noise_std=1e-3, seed=7)
    b = luenberger.simulate(sys, POLES, X0, 200, noise_std=1e-3, seed=7)
    c = luenberger.simulate(sys, POLES, X0, 200, noise_std=1e-3, seed=8)
    assert np.array_equal(a.measurements, b.measurements)
    assert not np.array_equal(a.measurements, c.measurements)
    noise = a.measurements - a.states[:, [0, 2]]
    assert 0.5e-3 < noise.std() < 2e-3
    d = luenberger.simulate(sys, POLES, X0, 50, delay=3)
    assert np.array_equal(d.measurements[3:], d.states[:-3, [0, 2]])


@pytest.mark.parametrize("kwargs, match", [
    (dict(steps=0), "steps"),
    (dict(noise_std=-1.0), "noise"),
    (dict(noise_std=float("nan")), "noise"),
    (dict(counts_per_revolution=-5.0), "count"),
    (dict(counts_per_revolution=float("nan")), "count"),
    (dict(delay=10), "delay"),
    (dict(delay=-1), "delay"),
    (dict(x0=[0.1, 0.0]), "x0"),
    (dict(x0=[np.nan, 0, 0, 0]), "x0"),
    (dict(form="sideways"), "form"),
    (dict(poles=[0.3, 0.3, 0.3]), "poles"),
])
def test_bad_input_is_a_luenberger_error(kwargs, match):
    args = dict(sys=lesson_sys(), poles=POLES, x0=X0, steps=10)
    args.update(kwargs)
    with pytest.raises(LuenbergerError, match=match):
        luenberger.simulate(**args)


def test_continuous_design_model_and_discrete_plant_are_refused():
    with pytest.raises(LuenbergerError, match="continuous"):
        luenberger.simulate(luenberger.StateSpace(A, B, C), POLES, X0, 10)
    with pytest.raises(LuenbergerError, match="plant"):
        luenberger.simulate(lesson_sys(), POLES, X0, 10, plant=lesson_sys())


def test_the_docstring_example_runs():
    finder = doctest.DocTestFinder()
    tests = [t for t in finder.find(luenberger.simulate, "simulate", globs={}) if t.examples]
    assert tests, "simulate has a doctest"
    runner = doctest.DocTestRunner()
    for t in tests:
        runner.run(t)
    assert runner.failures == 0 and runner.tries >= 4
