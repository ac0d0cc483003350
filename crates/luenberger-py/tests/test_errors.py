"""Every documented error case raises LuenbergerError, a ValueError, with the Rust message."""

import numpy as np
import pytest

import luenberger
from luenberger import LuenbergerError

A4 = [[0, 7, 0, 0], [0, 0, 0, 7 / 3.0], [0, 0, 0, 0], [0, 0, 0, 0]]
B4 = [[0, 0], [0, 0], [1, 0], [0, 1]]


def test_error_type_is_a_value_error():
    assert issubclass(LuenbergerError, ValueError)


@pytest.mark.parametrize(
    "call, fragment",
    [
        (lambda: luenberger.place(A4, B4, [-1, -2, -3]), "3 poles given for a system with 4 states"),
        (lambda: luenberger.place(A4, B4, None), "poles are missing"),
        (lambda: luenberger.place(A4, B4, [-1, -2, -3, -4], maxiter=-1), "maxiter must be a positive integer"),
        (lambda: luenberger.place(A4, B4, [-1, -2, -3, -4], maxiter=2.5), "maxiter must be a positive integer"),
        (lambda: luenberger.place(A4, B4, [-1, -2, -3, -4, -5]), "5 poles"),
        (lambda: luenberger.place(A4, B4, [-2 + 1j, -2 - 1j, -2 + 3j, -2]), "no conjugate"),
        (lambda: luenberger.place(A4, B4, [-1, -2, np.nan, -4]), "not finite"),
        (lambda: luenberger.place(A4, B4, [-1, -2, -3, -4], method="bogus"), "bogus"),
        (lambda: luenberger.place(A4, B4, [-2, -2, -2, -2], method="robust"), "requested 4 times"),
        (lambda: luenberger.place(np.ones((4, 4)), np.ones((4, 2)), [1, 2, 3, 4]), "uncontrollable"),
        (lambda: luenberger.place([[1, 2]], [1], [-1]), "square"),
        (lambda: luenberger.place(A4, [[1, 0], [0, 1]], [-1, -2, -3, -4]), "matrix B has shape 2x2"),
        (lambda: luenberger.place(np.ones((2, 2, 2)), B4, [-1, -2]), "3-D"),
        (lambda: luenberger.place([[np.inf, 0], [0, 1]], [1, 1], [-1, -2]), "non-finite"),
        (lambda: luenberger.place(A4, B4, [[-1, -2], [-3, -4]]), "1-D"),
        (lambda: luenberger.observer_gain(A4, np.eye(4)[:1], [-1, -2, -3, -4], form="sideways"), "sideways"),
        (lambda: luenberger.observer_gain(A4, np.eye(4)[:1], [-1, -2, -3, -4], form="current"), "discrete"),
        (lambda: luenberger.c2d(A4, B4, dt=0.0), "sample time"),
        (lambda: luenberger.c2d(A4, B4, dt=-1.0), "sample time"),
        (lambda: luenberger.c2d(A4, B4, dt=float("nan")), "sample time"),
        (lambda: luenberger.c2d(A4, B4, dt=0.1, method="magic"), "magic"),
        (lambda: luenberger.c2d(A4, B4, dt=0.1, method="zoh", prewarp=3.0), "prewarp"),
        (lambda: luenberger.c2d(A4, B4), "c2d needs the sample time: pass dt=<seconds>"),
        (lambda: luenberger.c2d([], [], dt=0.1), "empty"),
        (lambda: luenberger.obsv([[1, 2]], [1]), "square"),
        (lambda: luenberger.obsv([[1, 2], [2, 3]], [[1], [2]]), "matrix C"),
        (lambda: luenberger.ctrb([[1, 2], [2, 3]], [[1, 2, 3]]), "matrix B"),
        (lambda: luenberger.ctrb([[1, 2], [3, 4]], [["a"], ["b"]]), "numbers"),
        (lambda: luenberger.ctrb([[1, 2], [3]], [1, 1]), "rectangular"),
        (lambda: luenberger.observability([[1, 2], [3, 4]], [1, 0], dt=0), "sample time"),
        # issue 15 item 11: these escaped as OverflowError, plain ValueError or TypeError
        (lambda: luenberger.place(A4, B4, [-1, -2, -3, -4], maxiter=10**30), "maxiter"),
        (lambda: luenberger.place(A4, B4, [-1, -2, -3, -4], rtol="x"), "rtol must be a real number"),
        (lambda: luenberger.c2d(A4, B4, dt="abc"), "dt (the sample time in seconds) must be a real number"),
        (lambda: luenberger.c2d(A4, B4, dt=1j), "must be a real number"),
        (lambda: luenberger.observer_gain(A4, np.eye(4)[:1], [0.1, 0.2, 0.3, 0.4], dt=1j), "must be a real number"),
        (lambda: luenberger.linearize_urdf(None, [0.0]), "path must be a str or os.PathLike"),
        (lambda: luenberger.linearize_urdf("x.urdf", [0.0], gravity=[0, 0]), "gravity must have 3 entries"),
        (lambda: luenberger.linearize_urdf("x.urdf", [0.0], lock=[("a",)]), "pairs"),
        (lambda: luenberger.linearize_urdf("x.urdf", [0.0], lock={"a": "x"}), "lock position"),
        (lambda: luenberger.linearize_urdf("x.urdf", [0.0], lock="a"), "lock must be a dict"),
        (lambda: luenberger.linearize_urdf("x.urdf", [0.0], lock=[(1, 0.0)]), "joint name must be a string"),
        (lambda: luenberger.linearize_urdf("x.urdf", [0.0], joints="elbow"), "write ['elbow']"),
        (lambda: luenberger.linearize_urdf("x.urdf", [0.0], measured=[1]), "must hold strings"),
        (lambda: luenberger.linearize_urdf("x.urdf", [0.0], mimic=None), "mimic must be a string"),
        (lambda: luenberger.place(A4, B4, [-1, -2, -3, -4], maxiter=True), "maxiter must be a positive integer"),
        (lambda: luenberger.place(A4, B4, [10**400, -2, -3, -4]), "poles must be numbers"),
        (lambda: luenberger.ctrb([[10**400]], [1]), "numbers"),
        (lambda: luenberger.observability([[1, 2], [3, 4]], [1, 0], margin="big"), "margin must be a real number"),
        (lambda: luenberger.faster_poles([-1], None), "factor"),
        # the old spellings say what to write now
        (lambda: luenberger.c2d(A4, B4, ts=0.1), "takes dt=<sample time in seconds> instead of ts="),
        (lambda: luenberger.place(A4, B4, [-1, -2, -3, -4], dtime=True), "instead of dtime="),
        (lambda: luenberger.c2d(A4, B4, 0.1, bogus=1), "unexpected keyword argument 'bogus'"),
        (lambda: luenberger.Observer(np.eye(2), [[1], [1]], [[1, 0]], [[1], [2], [3]]), "matrix L"),
        (lambda: luenberger.Observer(np.eye(20), np.ones((20, 1)), np.ones((1, 20)), np.ones((20, 1)),
                                     kernel="fixed"),
         "no fixed-size runtime observer"),
    ],
)
def test_rejected(call, fragment):
    with pytest.raises(LuenbergerError) as info:
        call()
    assert fragment in str(info.value)


def test_observer_step_rejects_wrong_lengths_and_nan():
    obs = luenberger.Observer(np.eye(2), [[1], [1]], [[1, 0]], [[0.5], [0.1]])
    with pytest.raises(LuenbergerError, match="y has length 2, expected 1"):
        obs.update([1.0, 2.0], [0.0])
    with pytest.raises(LuenbergerError, match="non-finite"):
        obs.update([np.nan], [0.0])
    with pytest.raises(LuenbergerError, match="xhat0"):
        obs.reset([1.0])


def test_inputs_are_not_modified():
    A = np.array([[0.0, 1.0], [0.0, 0.0]])
    B = np.array([0.0, 1.0])
    A0, B0 = A.copy(), B.copy()
    luenberger.place(A, B, [-1, -2])
    luenberger.c2d(A, B, dt=0.1)
    np.testing.assert_array_equal(A, A0)
    np.testing.assert_array_equal(B, B0)


def test_non_finite_results_are_errors_or_documented_inf():
    """Issue #15 item 7: a result that overflows is a LuenbergerError, never an inf returned as
    success; a report number that is legitimately infinite arrives as float('inf'), not None."""
    # The Kalman matrix of entries near 1e200 overflows.
    with pytest.raises(LuenbergerError):
        luenberger.ctrb([[0.0, 1e200], [0.0, 0.0]], [[0.0], [1e200]])
    # A speed factor that maps a pole to -inf.
    with pytest.raises(LuenbergerError):
        luenberger.faster_poles([-10.0], 1e308)
    # A pair whose PBH margin tolerance is finite but whose eigenvalues are huge: every number in
    # the report is a float (finite or inf), none is None.
    r = luenberger.observability(np.diag([1e200, 2e200, 3e200]), np.ones((1, 3)))
    for m in r.modes:
        for key in ("sigma_min", "tolerance"):
            value = m[key] if isinstance(m, dict) else getattr(m, key)
            assert isinstance(value, float), (key, value)
