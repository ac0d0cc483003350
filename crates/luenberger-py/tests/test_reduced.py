"""Reduced-order observer and the faster-poles rule, from Python."""

import numpy as np
import pytest

import luenberger
from luenberger import LuenbergerError
from conftest import assert_poles_close


def lesson_2dof(ts=1e-3):
    # The lesson's 2-DOF damped double integrators, state [q1, q2, qd1, qd2], positions measured.
    d, b = np.array([0.5, 0.8]), np.array([2.0, 3.0])
    A = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 2)), -np.diag(d)]])
    B = np.vstack([np.zeros((2, 2)), np.diag(b)])
    C = np.hstack([np.eye(2), np.zeros((2, 2))])
    Ad, Bd, _, _ = luenberger.c2d(A, B, C, dt=ts)
    return Ad, Bd, C


def test_reduced_observer_places_the_error_poles_and_gives_a_consistent_form():
    Ad, Bd, C = lesson_2dof()
    r = luenberger.reduced_observer_gain(Ad, Bd, C, [0.4, 0.45], dt=1e-3)
    A11, A12, A21, A22 = Ad[:2, :2], Ad[:2, 2:], Ad[2:, :2], Ad[2:, 2:]
    B1, B2 = Bd[:2], Bd[2:]
    G = r.gain
    assert G.shape == (2, 2)
    np.testing.assert_allclose(r.F, A22 - G @ A12, atol=1e-12)
    np.testing.assert_allclose(r.H, r.F @ G + A21 - G @ A11, atol=1e-9)
    np.testing.assert_allclose(r.J, B2 - G @ B1, atol=1e-12)
    assert_poles_close(np.linalg.eigvals(r.F), [0.4, 0.45], rtol=1e-10, atol=1e-10)
    assert r.max_relative_pole_error < 1e-10
    # The estimate converges: run the observer next to the plant, zero input.
    x = np.array([0.1, -0.2, 0.3, -0.1])
    z = np.zeros(2)  # the observer starts knowing nothing of the velocities
    for _ in range(200):
        y = C @ x
        z = r.F @ z + r.H @ y + r.J @ np.zeros(2)
        x = Ad @ x
    np.testing.assert_allclose(z + G @ (C @ x), x[2:], atol=1e-12)


CHAIN3 = [[1, 0.1, 0], [0, 1, 0.1], [0, 0, 1]]


@pytest.mark.parametrize(
    "call, fragment",
    [
        (lambda: luenberger.reduced_observer_gain(np.eye(3), np.ones(3), [[0, 1, 0]], [0.1, 0.2], dt=0.1), "C"),
        (lambda: luenberger.reduced_observer_gain(CHAIN3, np.ones(3), [[1, 0, 0]], [0.1], dt=0.1), "pole"),
        (lambda: luenberger.reduced_observer_gain(CHAIN3, np.ones(3), [[1, 0, 0]], [0.1, np.nan], dt=0.1), "finite"),
        (lambda: luenberger.reduced_observer_gain(np.eye(3), np.ones(3), [[1, 0, 0]], [0.1, 0.2], dt=0.1), "not observable"),
    ],
)
def test_reduced_observer_rejects_bad_input(call, fragment):
    with pytest.raises(LuenbergerError, match=fragment):
        call()


def test_faster_poles_maps_each_domain():
    np.testing.assert_allclose(luenberger.faster_poles([-1 + 2j, -1 - 2j], 3), [-3 + 6j, -3 - 6j])
    z = np.exp(np.array([-2 + 1j, -2 - 1j]) * 0.01)
    np.testing.assert_allclose(luenberger.faster_poles(z, 4, dt=0.01), np.exp(np.array([-8 + 4j, -8 - 4j]) * 0.01))
    with pytest.raises(LuenbergerError, match="integer"):
        luenberger.faster_poles([-0.5], 2.5, dt=0.01)
    with pytest.raises(LuenbergerError, match="factor"):
        luenberger.faster_poles([-1], float("nan"))
    with pytest.raises(LuenbergerError, match="factor"):
        luenberger.faster_poles([-1], "fast")
