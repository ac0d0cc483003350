"""linearize_urdf against the committed Pinocchio fixtures of the robot crate (no Pinocchio needed)."""

import json
import pathlib

import numpy as np
import pytest

import luenberger

DATA = pathlib.Path(__file__).resolve().parents[2] / "luenberger-robot" / "tests" / "data"


@pytest.mark.parametrize("robot", ["double_pendulum", "ur5", "panda"])
def test_linearization_matches_pinocchio_aba_derivatives(robot):
    fixture = json.loads((DATA / f"pinocchio_{robot}.json").read_text())
    joints = fixture["joint_names"]
    n = len(joints)
    for case in fixture["cases"][:5]:
        lin = luenberger.linearize_urdf(DATA / "robots" / f"{robot}.urdf", case["q"], case["v"], case["tau"],
                                        joints=joints)
        assert lin.coordinates == joints
        A, B = lin.A, lin.B
        np.testing.assert_array_equal(A[:n, n:], np.eye(n))
        for got, want in ((A[n:, :n], case["ddq_dq_damped"]), (A[n:, n:], case["ddq_dv_damped"]),
                          (B[n:, :], case["minv"])):
            want = np.array(want)
            assert np.max(np.abs(got - want)) <= 1e-9 * max(1.0, np.max(np.abs(want)))
        assert not lin.equilibrium or np.allclose(case["v"], 0)


def test_default_tau0_is_gravity_compensation():
    lin = luenberger.linearize_urdf(DATA / "robots" / "double_pendulum.urdf", [0.3, -0.2])
    assert lin.equilibrium and lin.tau0_source == "gravity_compensation"
    assert np.all(lin.drift == 0)
    np.testing.assert_array_equal(lin.C, np.hstack([np.eye(2), np.zeros((2, 2))]))


def test_bad_robot_input_raises():
    with pytest.raises(luenberger.LuenbergerError, match="q0 has length"):
        luenberger.linearize_urdf(DATA / "robots" / "ur5.urdf", [0.0, 0.0])
    with pytest.raises(luenberger.LuenbergerError, match="unknown joint"):
        luenberger.linearize_urdf(DATA / "robots" / "ur5.urdf", [0.0] * 6, joints=["elbow"])
    with pytest.raises(luenberger.LuenbergerError, match="cannot read"):
        luenberger.linearize_urdf(DATA / "robots" / "missing.urdf", [0.0])
    with pytest.raises(luenberger.LuenbergerError, match="mimic"):
        luenberger.linearize_urdf(DATA / "robots" / "ur5.urdf", [0.0] * 6, mimic="copy")
