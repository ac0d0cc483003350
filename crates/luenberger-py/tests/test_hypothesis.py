"""Property: whatever a public function is given, it returns or raises LuenbergerError, never
another exception (TypeError, OverflowError, a plain ValueError, a Rust panic...).

Each argument is drawn either from a valid value (so the other arguments get tested past the
first check) or from a pool of hostile values: None, bools, huge and non-finite numbers, complex,
strings, bytes, ragged and nested lists, arrays of the wrong shape or dtype, dicts, objects.
"""

import pathlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import luenberger
from luenberger import LuenbergerError

URDF = pathlib.Path(__file__).resolve().parents[2] / "luenberger-robot" / "tests" / "data" / "robots" / \
    "double_pendulum.urdf"

_numbers = st.one_of(
    st.integers(min_value=-(10**40), max_value=10**40),
    st.floats(allow_nan=True, allow_infinity=True),
    st.complex_numbers(allow_nan=True, allow_infinity=True),
)
_scalars = st.one_of(_numbers, st.none(), st.booleans(), st.text(max_size=5), st.binary(max_size=4))


@st.composite
def _arrays(draw):
    shape = draw(st.lists(st.integers(0, 4), min_size=0, max_size=3))
    dtype = draw(st.sampled_from([np.float64, np.int64, np.complex128, np.float32, np.bool_, object]))
    size = int(np.prod(shape)) if shape else 1
    values = draw(st.lists(st.floats(allow_nan=True, allow_infinity=True, width=32), min_size=size, max_size=size))
    arr = np.array(values, dtype=np.float64).reshape(shape)
    with np.errstate(invalid="ignore"):  # NaN/inf cast to an integer dtype: any value will do
        return arr.astype(dtype)


hostile = st.one_of(
    _scalars,
    _arrays(),
    st.lists(_scalars, max_size=4),
    st.lists(st.lists(_numbers, max_size=3), max_size=3),
    st.dictionaries(st.text(max_size=3), _scalars, max_size=2),
    st.tuples(_scalars, _scalars),
    st.just(object()),
    st.just(np.nan),
    st.just(10**30),
    st.just("abc"),
    st.just(1j),
)

A2 = [[0.0, 1.0], [-2.0, -3.0]]
B2 = [[0.0], [1.0]]
C2 = [[1.0, 0.0]]

# name -> (function, [(parameter, valid value, passed by keyword)])
SIGNATURES = {
    "c2d": (luenberger.c2d, [("A", A2, False), ("B", B2, False), ("C", C2, False), ("D", None, False),
                             ("dt", 0.1, True), ("method", "zoh", True), ("prewarp", None, True)]),
    "ctrb": (luenberger.ctrb, [("A", A2, False), ("B", B2, False)]),
    "obsv": (luenberger.obsv, [("A", A2, False), ("C", C2, False)]),
    "observability": (luenberger.observability, [("A", A2, False), ("C", C2, False), ("dt", None, True),
                                                 ("rank_tol", None, True), ("pbh_tol", None, True),
                                                 ("staircase_tol", None, True), ("margin", 0.0, True)]),
    "controllability": (luenberger.controllability, [("A", A2, False), ("B", B2, False), ("dt", None, True),
                                                     ("rank_tol", None, True), ("margin", 0.0, True)]),
    "place": (luenberger.place, [("A", A2, False), ("B", B2, False), ("poles", [-1.0, -2.0], False),
                                 ("method", "auto", True), ("maxiter", None, True), ("rtol", None, True),
                                 ("alpha", None, True), ("dt", None, True)]),
    "observer_gain": (luenberger.observer_gain, [("A", A2, False), ("C", C2, False), ("poles", [-1.0, -2.0], False),
                                                 ("form", "predictor", True), ("dt", None, True),
                                                 ("method", "auto", True), ("maxiter", None, True),
                                                 ("rtol", None, True)]),
    "reduced_observer_gain": (luenberger.reduced_observer_gain,
                              [("A", A2, False), ("B", B2, False), ("C", C2, False), ("poles", [-4.0], False),
                               ("dt", None, True), ("method", "auto", True), ("maxiter", None, True),
                               ("rtol", None, True)]),
    "faster_poles": (luenberger.faster_poles, [("poles", [-1.0, -2.0], False), ("factor", 3.0, False),
                                               ("dt", None, True)]),
    "StateSpace": (luenberger.StateSpace, [("A", A2, False), ("B", B2, False), ("C", C2, False), ("D", None, False),
                                           ("dt", None, True)]),
    "linearize_urdf": (luenberger.linearize_urdf,
                       [("path", URDF, False), ("q0", [0.3, -0.2], False), ("qd0", None, True),
                        ("tau0", None, True), ("joints", None, True), ("lock", None, True),
                        ("measured", None, True), ("mimic", "follow", True), ("gravity", None, True),
                        ("damping", "viscous", True)]),
}


@pytest.mark.parametrize("name", sorted(SIGNATURES))
@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_only_luenberger_error_escapes(name, data):
    function, params = SIGNATURES[name]
    args, kwargs = [], {}
    for param, valid, by_keyword in params:
        value = data.draw(st.one_of(st.just(valid), hostile), label=param)
        if by_keyword:
            kwargs[param] = value
        else:
            args.append(value)
    try:
        function(*args, **kwargs)
    except LuenbergerError:
        pass
