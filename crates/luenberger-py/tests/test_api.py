"""The shape of the Python API: dt everywhere, StateSpace carrying dt, typed results that match
their stubs, python-control's `A - B @ K`, `__all__` and `__version__`."""

import ast
import inspect
import pathlib
import warnings
from importlib import metadata

import numpy as np
import pytest

import luenberger
from luenberger import LuenbergerError
from conftest import assert_poles_close

STUB = pathlib.Path(__file__).resolve().parents[1] / "python" / "luenberger" / "__init__.pyi"

# The lesson's 2-DOF model, state [q1, q2, qd1, qd2], positions measured.
AC = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -1.0, 0], [0, 0, 0, -1.0]])
BC = np.array([[0, 0], [0, 0], [5.0, 0], [0, 5.0]])
CM = np.array([[1.0, 0, 0, 0], [0, 1.0, 0, 0]])
DISCRETE_POLES = [0.3, 0.35, 0.4, 0.45]


def test_c2d_returns_a_state_space_that_unpacks_and_carries_dt():
    sys = luenberger.c2d(AC, BC, CM, dt=1e-3)
    assert isinstance(sys, luenberger.StateSpace)
    assert sys.dt == 1e-3 and sys.isdtime()
    Ad, Bd, Cd, Dd = sys
    np.testing.assert_array_equal(Ad, sys.A)
    np.testing.assert_array_equal(Bd, sys.B)
    np.testing.assert_array_equal(Cd, CM)
    assert Dd.shape == (2, 2) and len(sys) == 4 and sys[0] is sys.A
    # scipy's positional form on a model object
    again = luenberger.c2d(luenberger.StateSpace(AC, BC, CM), 1e-3)
    np.testing.assert_array_equal(again.A, sys.A)
    with pytest.raises(LuenbergerError, match="already discrete"):
        luenberger.c2d(sys, dt=1e-3)


def test_a_design_on_the_discretized_model_needs_no_dt():
    sys = luenberger.c2d(AC, BC, CM, dt=1e-3)
    via_model = luenberger.observer_gain(sys, DISCRETE_POLES)
    raw = luenberger.observer_gain(sys.A, sys.C, DISCRETE_POLES, dt=1e-3)
    assert via_model.dt == 1e-3 and via_model.form == "predictor"
    np.testing.assert_array_equal(via_model.gain, raw.gain)
    assert via_model.status == "converged" and via_model.warnings == []
    assert_poles_close(np.linalg.eigvals(sys.A - via_model.gain @ sys.C), DISCRETE_POLES)
    # the same for state feedback, the reduced observer and the analyses
    k = luenberger.place(sys, [0.9, 0.91, 0.92, 0.93])
    assert k.dt == 1e-3 and k.status == "converged"
    red = luenberger.reduced_observer_gain(sys, [0.4, 0.45])
    assert red.dt == 1e-3
    assert luenberger.observability(sys).dt == 1e-3
    assert luenberger.controllability(sys).controllable
    # a dt that contradicts the model's is refused, the same one is accepted
    with pytest.raises(LuenbergerError, match="carries dt"):
        luenberger.observer_gain(sys, DISCRETE_POLES, dt=1e-2)
    assert luenberger.observer_gain(sys, DISCRETE_POLES, dt=1e-3).dt == 1e-3


def test_forgetting_dt_on_raw_discrete_matrices_is_an_error_not_a_wrong_warning():
    Ad, _, C, _ = luenberger.c2d(AC, BC, CM, dt=1e-3)
    for call in (lambda: luenberger.observer_gain(Ad, C, DISCRETE_POLES),
                 lambda: luenberger.place(Ad, np.eye(4)[:, :2], DISCRETE_POLES),
                 lambda: luenberger.reduced_observer_gain(Ad, np.eye(4)[:, :2], C, [0.4, 0.45])):
        with pytest.raises(LuenbergerError, match="Pass dt=<sample time in seconds>") as info:
            call()
        assert "dt=None" in str(info.value)
    # dt=None says "continuous on purpose": the design runs and warns about the unstable poles
    r = luenberger.observer_gain(Ad, C, DISCRETE_POLES, dt=None)
    assert r.dt is None and r.status == "unstable_poles"
    assert any("not stable" in w for w in r.warnings)
    # with dt the same poles are stable: no warning
    assert luenberger.observer_gain(Ad, C, DISCRETE_POLES, dt=1e-3).warnings == []
    # continuous poles without dt are not affected
    assert luenberger.observer_gain(AC, CM, [-10, -11, -12, -13]).status == "converged"


def test_python_control_users_write_A_minus_B_at_K():
    A = np.array([[0.0, 1.0], [-2.0, -3.0]])
    B = np.array([[0.0], [1.0]])
    K = luenberger.place(A, B, [-4, -5])
    assert_poles_close(np.linalg.eigvals(A - B @ K), [-4, -5], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(np.asarray(K), K.gain)
    np.testing.assert_array_equal(K @ np.ones(2), K.gain @ np.ones(2))
    assert np.asarray(K, dtype=np.float32).dtype == np.float32
    with pytest.raises(AttributeError, match=r"\.gain"):
        K.T  # noqa: B018
    with pytest.raises(TypeError, match=r"\.gain"):
        K[0]  # noqa: B018


def test_all_holds_the_api_only_and_version_comes_from_metadata():
    assert luenberger.__version__ == metadata.version("luenberger")
    for name in luenberger.__all__:
        obj = getattr(luenberger, name)
        assert inspect.isclass(obj) or inspect.isfunction(obj), name
        assert obj.__module__ in ("luenberger", "luenberger._core"), (name, obj.__module__)
        assert not name.startswith("_")
    assert not {"np", "os", "json", "Optional", "Tuple", "metadata"} & set(luenberger.__all__)
    public = {n for n, v in vars(luenberger).items()
              if not n.startswith("_") and (inspect.isfunction(v) or inspect.isclass(v))
              and getattr(v, "__module__", "") in ("luenberger", "luenberger._core")}
    assert public == set(luenberger.__all__)


def _stub_classes():
    tree = ast.parse(STUB.read_text())
    out = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            names = set()
            for item in node.body:
                if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    names.add(item.target.id)
                elif isinstance(item, ast.FunctionDef):
                    names.add(item.name)
            out[node.name] = names
    return out


RESULT_CLASSES = ["PlacementResult", "ReducedObserverResult", "ObservabilityReport", "ControllabilityReport",
                  "RankReport", "ModeReport", "Linearization", "JointFriction", "LockedJoint"]


@pytest.mark.parametrize("name", RESULT_CLASSES)
def test_every_result_field_is_stubbed_and_every_stubbed_field_exists(name):
    cls = getattr(luenberger, name)
    fields = {n for n, v in vars(cls).items() if not n.startswith("_") and inspect.isdatadescriptor(v)}
    stubbed = _stub_classes()[name]
    assert fields, name
    assert fields <= stubbed, fields - stubbed
    assert {n for n in stubbed if not n.startswith("_") and n not in fields} <= {"isdtime"}, stubbed - fields


def test_reports_are_typed_and_complex_fields_are_complex():
    A = np.array([[-1.0, 0, 0], [-2, -2, -2], [-1, 0, -3]])
    B = np.array([[1.0, 0], [0, 2], [0, 1]])
    obs = luenberger.observability(A.T, B.T)
    assert isinstance(obs, luenberger.ObservabilityReport)
    assert obs.hidden_modes.dtype == np.complex128 and obs.offending_modes.dtype == np.complex128
    assert isinstance(obs.modes[0], luenberger.ModeReport) and isinstance(obs.modes[0].eigenvalue, complex)
    assert obs.matrix_rank.singular_values.dtype == np.float64
    assert all(isinstance(w, str) for w in obs.warnings)
    with pytest.raises(AttributeError):
        obs.holds  # noqa: B018  (renamed: observable)
    ctrl = luenberger.controllability(A, B)
    assert isinstance(ctrl, luenberger.ControllabilityReport)
    assert (ctrl.controllable, ctrl.stabilizable, ctrl.status) == (False, True, "stabilizable")
    with pytest.raises(AttributeError):
        ctrl.observable  # noqa: B018
    unstable = luenberger.controllability([[1.0, 0], [0, -1]], [[0.0], [1]])
    assert unstable.status == "unstabilizable" and len(unstable.offending_modes) == 1
    assert abs(unstable.offending_modes[0] - 1) < 1e-12
    r = luenberger.place([[0.0, 1], [0, 0]], [0, 1], [-1 + 1j, -1 - 1j])
    assert r.achieved_poles.dtype == np.complex128 and r.requested_poles.dtype == np.complex128
    assert isinstance(r.iterations, int) and isinstance(r.method, str) and r.method in ("robust", "schur", "ackermann")
    with pytest.raises(AttributeError):
        r.gain = np.zeros((1, 2))  # results are read-only


def test_status_reports_the_iteration_limit():
    rng = np.random.default_rng(20261217)
    A, B = rng.standard_normal((8, 8)), rng.standard_normal((8, 3))
    r = luenberger.place(A, B, -np.arange(1.0, 9.0), method="robust", maxiter=1, rtol=1e-300)
    assert r.status == "iteration_limit" and any("not converged" in w for w in r.warnings)


def test_analysis_confidence_follows_the_typed_status():
    clear = luenberger.observability([[0.0, 1], [0, 0]], [[1.0, 0]])
    assert clear.observable and clear.confidence == "clear" and clear.warnings == []
    # Kalman matrix overflow on a huge diagonal: the staircase (scale-free) says observable, PBH
    # compares C with a 1e200-sized A and disagrees; the report says so and why.
    huge = luenberger.observability(np.diag([1e200, 2e200, 3e200]), np.ones((1, 3)))
    assert huge.observable and huge.confidence == "ambiguous"
    assert any("PBH" in w and "units of the output" in w for w in huge.warnings)


def test_status_and_warnings_of_an_unstable_continuous_feedback():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        r = luenberger.place([[0.0, 1], [0, 0]], [0, 1], [1.0, -1.0])
    assert r.status == "unstable_poles" and r.dt is None


def test_linearization_is_typed_and_feeds_c2d():
    data = pathlib.Path(__file__).resolve().parents[2] / "luenberger-robot" / "tests" / "data" / "robots"
    lin = luenberger.linearize_urdf(data / "double_pendulum.urdf", [0.3, -0.2])
    assert isinstance(lin, luenberger.Linearization)
    assert lin.A.shape == (4, 4) and lin.x0.shape == (4,) and lin.qdd0.shape == (2,)
    assert lin.damping == "viscous" and isinstance(lin.drift_norm_inf, float)
    assert all(isinstance(f, luenberger.JointFriction) for f in lin.friction)
    sys = luenberger.c2d(lin, dt=1e-3)
    np.testing.assert_array_equal(sys.A, luenberger.c2d(lin.A, lin.B, lin.C, lin.D, dt=1e-3).A)
    assert luenberger.observability(lin).observable


def test_byte_swapped_and_non_contiguous_arrays_are_accepted():
    A = np.array([[0.0, 1.0], [0.0, 0.0]], dtype=">f8")
    B = np.array([[0.0], [1.0]], dtype=">f8")
    r = luenberger.place(A, B, np.array([-1, -2], dtype=">c16"))
    np.testing.assert_allclose(r.gain, [[2.0, 3.0]], rtol=1e-12)
    big = np.asfortranarray(np.arange(16.0).reshape(4, 4))[::2, ::2]
    np.testing.assert_array_equal(luenberger.ctrb(big, [1.0, 0.0]), luenberger.ctrb(big.copy(), [1.0, 0.0]))


def test_model_builders_match_the_hand_written_matrices_and_refuse_bad_input():
    sys = luenberger.joint_model([1.0, 1.5], [2.0, 1.25])
    A = np.array([[0, 0, 1, 0], [0, 0, 0, 1], [0, 0, -1, 0], [0, 0, 0, -1.5]])
    B = np.array([[0, 0], [0, 0], [2, 0], [0, 1.25]])
    assert np.array_equal(sys.A, A) and np.array_equal(sys.B, B) and sys.dt is None
    inter = luenberger.joint_model([1.0, 1.5], [2.0, 1.25], state_order="interleaved")
    assert inter.A[0, 1] == 1.0 and inter.A[1, 1] == -1.0 and inter.C[1, 2] == 1.0
    M0 = np.array([[2.0, 0.5], [0.5, 1.0]])
    D0, K0 = np.diag([0.3, 0.2]), np.diag([4.0, 1.0])
    so = luenberger.second_order_model(M0, D0, K0, measured=[1])
    Minv = np.linalg.inv(M0)
    assert np.allclose(so.A[2:, :2], -Minv @ K0, rtol=1e-14) and np.allclose(so.B[2:], Minv, rtol=1e-14)
    assert so.C.tolist() == [[0.0, 1.0, 0.0, 0.0]]
    for bad in (
        lambda: luenberger.joint_model([1.0], [1.0, 2.0]),
        lambda: luenberger.joint_model([], []),
        lambda: luenberger.joint_model([np.nan], [1.0]),
        lambda: luenberger.joint_model([1.0], [1.0], state_order="zigzag"),
        lambda: luenberger.second_order_model([[1.0, 0.5], [0.0, 1.0]], np.eye(2)),
        lambda: luenberger.second_order_model([[1.0, 0.0], [0.0, -1.0]], np.eye(2)),
        lambda: luenberger.second_order_model(np.eye(2), np.eye(2), measured=[2]),
        lambda: luenberger.second_order_model(np.eye(2), np.eye(2), measured="0"),
        lambda: luenberger.second_order_model(np.eye(2), np.eye(3)),
    ):
        with pytest.raises(luenberger.LuenbergerError):
            bad()


@pytest.mark.parametrize("poles", [[-1.0, -2.0, -3.0, -4.0], [-1 + 1j, -1 - 1j, 0.5, -3.0]])
def test_place_array_fast_path_matches_the_general_path(poles):
    # place(A, B, p) with float64/complex128 arrays skips the Python checks, and in continuous
    # time the core calls luenberger::place without building a model: same gain, poles, status
    # and warnings (unstable requested poles included) as the general path (lists, dt=None).
    rng = np.random.default_rng(3)
    A, B = rng.standard_normal((4, 4)), rng.standard_normal((4, 2))
    p = np.array(poles, dtype=complex)
    fast = luenberger.place(A, B, p)
    slow = luenberger.place(A.tolist(), B.tolist(), list(poles), dt=None)
    np.testing.assert_array_equal(fast.gain, slow.gain)
    np.testing.assert_array_equal(fast.achieved_poles, slow.achieved_poles)
    assert (fast.status, fast.warnings, fast.dt, fast.method) == (slow.status, slow.warnings, slow.dt, slow.method)
    assert ("unstable" in fast.status) == any(z.real >= 0 for z in p)
    with pytest.raises(LuenbergerError):
        luenberger.place(A[:3], B, p)  # shapes are still checked (by the core)
    with pytest.raises(LuenbergerError):
        luenberger.place(A, B, p[:3])
