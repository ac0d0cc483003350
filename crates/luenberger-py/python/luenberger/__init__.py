"""luenberger: observer and state-feedback design for robot control, numpy in and out.

Conventions (the same as the Rust crates and the CLI):

* state feedback ``u = -K x``, closed loop ``A - B K``;
* observer error dynamics ``A - L C``; discrete predictor form
  ``xhat[k+1] = Ad xhat[k] + Bd u[k] + L (y[k] - C xhat[k] - D u[k])``;
  current (filter) form ``xbar = Ad xhat[k-1] + Bd u[k-1]``,
  ``xhat[k] = xbar + M (y[k] - C xbar - D u[k])`` with error dynamics ``(I - M C) Ad``;
* joint-space state order ``[q; qdot]``;
* one keyword for the sample time everywhere: ``dt=`` in seconds; ``None`` (or absent) means
  continuous time, as in ``scipy.signal.cont2discrete(system, dt)``.

Arrays may be numpy arrays or nested lists; a 1-D ``B`` is a column and a 1-D ``C`` a row, as in
python-control. Results are float64 numpy arrays and typed result classes
(:class:`PlacementResult`, :class:`ObservabilityReport`, ...) built directly by the Rust core,
with a ``status`` string and ``warnings`` strings. Every error raised for bad arguments is a
:class:`LuenbergerError`, which subclasses ``ValueError`` and carries the Rust message.

A discretized model keeps its sample time: :func:`c2d` returns a :class:`StateSpace` that carries
``dt`` (and unpacks as ``Ad, Bd, Cd, Dd``), and every design and analysis function takes it in
place of the matrices, so ``dt`` is not repeated::

    sys = luenberger.c2d(A, B, C, dt=1e-3)
    L = luenberger.observer_gain(sys, [0.3, 0.35, 0.4, 0.45]).gain

Forgetting ``dt`` on raw discrete matrices is caught: without ``dt`` a design is continuous, and
poles that all lie inside the unit circle while some have ``Re >= 0`` (stable only as discrete
poles) raise :class:`LuenbergerError` naming ``dt=`` instead of producing a continuous design
with an "unstable poles" warning. Pass ``dt=None`` explicitly to place such poles in continuous
time on purpose.
"""

from __future__ import annotations

import os
from importlib import metadata as _metadata
from typing import Optional

import numpy as np

from . import _core
from ._core import (
    ControllabilityReport,
    JointFriction,
    KalmanResult,
    Linearization,
    LockedJoint,
    LuenbergerError,
    ModeReport,
    ObservabilityReport,
    PlacementResult,
    RankReport,
    ReducedObserverResult,
)
from ._normalize import count as _count
from ._normalize import indices as _indices
from ._normalize import nonnegative_int as _nonnegative_int
from ._normalize import matrix, names as _names, optional_matrix, poles as _poles, real as _real
from ._normalize import string as _string
from ._normalize import vector

__all__ = [
    "LuenbergerError",
    "StateSpace",
    "joint_model",
    "second_order_model",
    "PlacementResult",
    "ReducedObserverResult",
    "ObservabilityReport",
    "ControllabilityReport",
    "RankReport",
    "ModeReport",
    "Linearization",
    "JointFriction",
    "LockedJoint",
    "place",
    "observer_gain",
    "Observer",
    "linearize_urdf",
    "c2d",
    "ctrb",
    "obsv",
    "observability",
    "controllability",
    "reduced_observer_gain",
    "faster_poles",
    "dare",
    "care",
    "lqr",
    "dlqr",
    "lqe",
    "dlqe",
    "kalman",
    "KalmanResult",
    "simulate",
    "SimulationResult",
]

try:
    __version__ = _metadata.version("luenberger")
except _metadata.PackageNotFoundError:  # imported from a source tree that was never installed
    __version__ = "0+unknown"


class _Unset:
    """The default of ``dt`` on design functions: "not passed" (continuous time, with the forgotten-``dt`` guard)."""

    __slots__ = ()

    def __repr__(self) -> str:
        return "<dt not given>"


_UNSET = _Unset()

# Keywords of earlier versions, refused with the spelling to use now.
_RENAMED = {"ts": "dt=<sample time in seconds>", "dtime": "dt=<sample time in seconds> (dtime=True is gone)"}


def _no_extra(function: str, extra: dict) -> None:
    for key in extra:
        if key in _RENAMED:
            raise LuenbergerError(f"{function}() takes {_RENAMED[key]} instead of {key}=")
        raise LuenbergerError(f"{function}() got an unexpected keyword argument {key!r}")


def _dt(dt) -> Optional[float]:
    if dt is None or dt is _UNSET:
        return None
    if isinstance(dt, StateSpace):
        raise LuenbergerError("dt must be a sample time in seconds (or None), got a StateSpace")
    return _real(dt, "dt (the sample time in seconds)")


class StateSpace:
    """A linear model ``dx/dt = A x + B u`` (``dt=None``) or ``x[k+1] = A x[k] + B u[k]``
    (``dt`` the sample time in seconds), with ``y = C x + D u``.

    It unpacks as the 4-tuple ``(A, B, C, D)``, which is what :func:`c2d` returned before it
    returned a ``StateSpace``, and every design and analysis function accepts it in place of the
    matrices, taking ``dt`` from it.

    Parameters
    ----------
    A, B : array_like
        A 1-D ``B`` is a column.
    C, D : array_like, optional
        ``C`` defaults to the identity (full state), ``D`` to zeros.
    dt : float, optional
        Sample time in seconds; ``None`` means continuous time.

    Examples
    --------
    >>> import luenberger
    >>> sys = luenberger.StateSpace([[0, 1], [0, 0]], [0, 1], [1, 0])
    >>> sys.dt is None, sys.A.shape, sys.B.shape, sys.D.tolist()
    (True, (2, 2), (2, 1), [[0.0]])
    >>> A, B, C, D = luenberger.c2d(sys, dt=0.5)
    >>> B.ravel().tolist()
    [0.125, 0.5]
    """

    __slots__ = ("_A", "_B", "_C", "_D", "_dt")

    def __init__(self, A, B, C=None, D=None, dt=None):
        a = matrix(A, "A")
        b = matrix(B, "B", vector_as="column")
        c = np.eye(a.shape[0]) if C is None else matrix(C, "C")
        d = np.zeros((c.shape[0], b.shape[1])) if D is None else matrix(D, "D")
        dt = _dt(dt)
        _core.validate_state_space(a, b, c, d, dt)
        self._A, self._B, self._C, self._D, self._dt = a, b, c, d, dt

    @property
    def A(self) -> np.ndarray:
        """State matrix (n x n)."""
        return self._A

    @property
    def B(self) -> np.ndarray:
        """Input matrix (n x m)."""
        return self._B

    @property
    def C(self) -> np.ndarray:
        """Output matrix (p x n)."""
        return self._C

    @property
    def D(self) -> np.ndarray:
        """Feedthrough matrix (p x m)."""
        return self._D

    @property
    def dt(self) -> Optional[float]:
        """Sample time in seconds; ``None`` for a continuous model."""
        return self._dt

    def isdtime(self) -> bool:
        """True for a discrete model (python-control's name)."""
        return self._dt is not None

    def __iter__(self):
        return iter((self._A, self._B, self._C, self._D))

    def __len__(self) -> int:
        return 4

    def __getitem__(self, index):
        return (self._A, self._B, self._C, self._D)[index]

    def __repr__(self) -> str:
        n, m = self._B.shape
        p = self._C.shape[0]
        domain = "continuous" if self._dt is None else f"dt={self._dt!r}"
        return f"StateSpace(states={n}, inputs={m}, outputs={p}, {domain})"


def _vector(x, name: str) -> list:
    v = matrix(x, name, vector_as="column")
    if v.shape[1] != 1:
        raise LuenbergerError(f"{name} must be a 1-D list of numbers, got shape {v.shape}")
    return v[:, 0].tolist()


def joint_model(d, b, *, state_order: str = "stacked") -> StateSpace:
    """The independent-joint model ``q_i'' = -d_i q_i' + b_i tau_i``, every position measured.

    The state is ``[q; q']`` (``state_order="stacked"``) or ``[q1, q1', q2, q2', ...]``
    (``"interleaved"``). The lesson's 2-DOF arm is ``d = [1, 1.5]``, ``b = [2, 1.25]``.

    Examples
    --------
    >>> import luenberger
    >>> sys = luenberger.joint_model([1.0, 1.5], [2.0, 1.25])
    >>> sys.A.tolist()
    [[0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 1.0], [0.0, 0.0, -1.0, 0.0], [0.0, 0.0, 0.0, -1.5]]
    >>> sys.C.tolist()
    [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]]
    """
    order = _string(state_order, "state_order", '"stacked" or "interleaved"')
    a, b_, c = _core.joint_model(_vector(d, "d"), _vector(b, "b"), order)
    return StateSpace(a, b_, c)


def second_order_model(M0, D0, K0=None, *, measured=None) -> StateSpace:
    """The second-order model ``M0 q'' + D0 q' + K0 q = tau`` with state ``[q; q']``.

    ``A = [[0, I], [-M0^-1 K0, -M0^-1 D0]]``, ``B = [[0], [M0^-1]]``; ``C`` selects the positions
    of the ``measured`` joints (indices; all by default). ``M0`` must be symmetric positive
    definite (an inertia matrix); ``K0`` defaults to zero.

    Examples
    --------
    >>> import luenberger
    >>> sys = luenberger.second_order_model([[2.0]], [[1.0]], [[8.0]])
    >>> sys.A.tolist(), sys.B.ravel().tolist()
    ([[0.0, 1.0], [-4.0, -0.5]], [0.0, 0.5])
    """
    measured = _indices(measured, "measured")
    a, b, c = _core.second_order_model(matrix(M0, "M0"), matrix(D0, "D0"), optional_matrix(K0, "K0"), measured)
    return StateSpace(a, b, c)


def _model_dt(sys, dt, function: str):
    """``dt`` for a design on ``sys``: the model's, unless ``dt`` was passed and disagrees."""
    if dt is _UNSET or (dt is not None and _dt(dt) == sys.dt) or (dt is None and sys.dt is None):
        return sys.dt
    raise LuenbergerError(f"{function}(): the model carries dt={sys.dt!r} and dt={dt!r} was passed as well; "
                          "drop the dt argument")


def _system(x):
    """``x`` as a StateSpace when it is a model object (StateSpace or Linearization), else None."""
    if type(x) is np.ndarray:  # the common case, kept cheap
        return None
    if isinstance(x, StateSpace):
        return x
    if isinstance(x, Linearization):
        return StateSpace(x.A, x.B, x.C, x.D)
    return None


def c2d(A, B=None, C=None, D=None, dt=None, method: str = "zoh", prewarp: Optional[float] = None,
        **removed) -> StateSpace:
    """Discretize ``dx/dt = A x + B u, y = C x + D u`` with sample time ``dt``.

    Parameters
    ----------
    A, B, C, D : array_like, or a continuous StateSpace / Linearization in place of ``A``
        Continuous model. ``C`` defaults to the identity (full state), ``D`` to zeros. With a
        model object, ``c2d(sys, dt)`` and ``c2d(sys, dt=dt)`` both work, as scipy's
        ``cont2discrete(system, dt)``.
    dt : float
        Sample time in seconds (positive, finite). Required.
    method : {"zoh", "foh", "tustin" (or "bilinear"), "euler", "backward_euler"}
        ZOH is exact for inputs held over each period (a digital controller driving a plant);
        it is computed with the block matrix exponential of ``[[A, B], [0, 0]] dt``.
    prewarp : float, optional
        Tustin only: frequency in rad/s at which the frequency response is matched exactly.

    Returns
    -------
    StateSpace
        The discrete model; it carries ``dt`` and unpacks as ``Ad, Bd, Cd, Dd`` (as
        ``scipy.signal.cont2discrete`` returns them without its trailing ``dt``; ``Cd``, ``Dd``
        change only for FOH, Tustin and backward Euler).

    Examples
    --------
    >>> import luenberger
    >>> Ad, Bd, Cd, Dd = luenberger.c2d([[0, 1], [0, 0]], [0, 1], [1, 0], dt=1.0)
    >>> Ad.tolist(), Bd.ravel().tolist()
    ([[1.0, 1.0], [0.0, 1.0]], [0.5, 1.0])
    >>> luenberger.c2d([[0, 1], [0, 0]], [0, 1], [1, 0], dt=1.0).dt
    1.0
    """
    _no_extra("c2d", removed)
    sys = _system(A)
    if sys is not None:
        if sys.dt is not None:
            raise LuenbergerError(f"c2d needs a continuous model; this one is already discrete (dt={sys.dt!r})")
        if B is not None:
            if dt is not None or C is not None or D is not None:
                raise LuenbergerError("c2d(sys, dt): with a model object, pass only dt (and method, prewarp)")
            dt = B
        a, b, c, d = sys.A, sys.B, sys.C, sys.D
    else:
        a = matrix(A, "A")
        b = matrix(B, "B", vector_as="column")
        c = np.eye(a.shape[0]) if C is None else matrix(C, "C")
        d = optional_matrix(D, "D")
    if dt is None:
        raise LuenbergerError("c2d needs the sample time: pass dt=<seconds>")
    dt = _dt(dt)
    method = _string(method, "method", "zoh, foh, tustin, euler, backward_euler")
    out = _core.c2d(a, b, c, d, dt, method, _real(prewarp, "prewarp"))
    ss = StateSpace.__new__(StateSpace)
    ss._A, ss._B, ss._C, ss._D = out
    ss._dt = dt
    return ss


def ctrb(A, B) -> np.ndarray:
    """Controllability matrix ``[B, AB, ..., A^(n-1) B]`` (n x n*m), as ``control.ctrb``.

    >>> import luenberger
    >>> luenberger.ctrb([[1, 2], [3, 4]], [5, 7]).tolist()
    [[5.0, 19.0], [7.0, 43.0]]
    """
    return _core.ctrb(matrix(A, "A"), matrix(B, "B", vector_as="column"))


def obsv(A, C) -> np.ndarray:
    """Observability matrix ``[C; CA; ...; C A^(n-1)]`` (n*p x n), as ``control.obsv``.

    >>> import luenberger
    >>> luenberger.obsv([[1, 2], [3, 4]], [5, 7]).tolist()
    [[5.0, 7.0], [26.0, 38.0]]
    """
    return _core.obsv(matrix(A, "A"), matrix(C, "C"))


def _analysis_args(rank_tol, pbh_tol, staircase_tol, margin):
    if margin is None:
        raise LuenbergerError("margin must be a real number (0 for the plain stability boundary), got None")
    return (_real(rank_tol, "rank_tol"), _real(pbh_tol, "pbh_tol"), _real(staircase_tol, "staircase_tol"),
            _real(margin, "margin"))


def observability(A, C=None, dt=None, *, rank_tol=None, pbh_tol=None, staircase_tol=None, margin: float = 0.0
                  ) -> ObservabilityReport:
    """Observability and detectability of ``(A, C)``, with their margins.

    ``A`` may be a :class:`StateSpace` (then ``C`` and ``dt`` come from it). Continuous time
    unless ``dt`` (the sample time) is given, which decides what a stable hidden mode is
    (``Re < -margin`` or ``|z| < 1 - margin``).

    Returns an :class:`ObservabilityReport`: ``observable``, ``detectable``, ``status``
    (``"observable"``, ``"detectable"`` or ``"undetectable"``), ``matrix_rank`` (rank of
    ``obsv(A, C)`` with its tolerance and singular values), ``modes`` (PBH test per eigenvalue:
    ``eigenvalue``, ``sigma_min``, ``verdict``), ``hidden_modes``, ``offending_modes``,
    ``min_mode_sigma`` and ``warnings``. Tolerances default as documented in the Rust crate; the
    values used are in the report.

    >>> import luenberger
    >>> r = luenberger.observability([[0, 1], [0, -1]], [1, 0])
    >>> r.observable, r.detectable, r.status, r.matrix_rank.rank
    (True, True, 'observable', 2)
    """
    sys = _system(A)
    if sys is not None:
        if C is not None:
            raise LuenbergerError("observability(sys): C comes from the model; do not pass it as well")
        a, c, dt = sys.A, sys.C, _model_dt(sys, _UNSET if dt is None else dt, "observability")
    else:
        a, c, dt = matrix(A, "A"), matrix(C, "C"), _dt(dt)
    return _core.observability_report(a, c, dt, *_analysis_args(rank_tol, pbh_tol, staircase_tol, margin))


def controllability(A, B=None, dt=None, *, rank_tol=None, pbh_tol=None, staircase_tol=None, margin: float = 0.0
                    ) -> ControllabilityReport:
    """Controllability and stabilizability of ``(A, B)``: the dual of :func:`observability`.

    Returns a :class:`ControllabilityReport` with ``controllable``, ``stabilizable`` and
    ``status`` (``"controllable"``, ``"stabilizable"`` or ``"unstabilizable"``).

    >>> import luenberger
    >>> r = luenberger.controllability([[0, 1], [0, 0]], [0, 1])
    >>> r.controllable, r.status
    (True, 'controllable')
    """
    sys = _system(A)
    if sys is not None:
        if B is not None:
            raise LuenbergerError("controllability(sys): B comes from the model; do not pass it as well")
        a, b, dt = sys.A, sys.B, _model_dt(sys, _UNSET if dt is None else dt, "controllability")
    else:
        a, b, dt = matrix(A, "A"), matrix(B, "B", vector_as="column"), _dt(dt)
    return _core.controllability_report(a, b, dt, *_analysis_args(rank_tol, pbh_tol, staircase_tol, margin))


def _method(method) -> str:
    return _string(method, "method", "auto, robust, schur (varga), ackermann (acker)")


def place(A, B, poles=None, method: str = "auto", *, maxiter: Optional[int] = None, rtol: Optional[float] = None,
          alpha: Optional[float] = None, dt=_UNSET, **removed) -> PlacementResult:
    """State-feedback gain ``K`` such that ``eig(A - B K) = poles`` (``u = -K x``).

    Parameters
    ----------
    A, B : array_like
        The pair; a 1-D ``B`` is a column. ``place(sys, poles)`` takes ``A``, ``B`` and ``dt``
        from a :class:`StateSpace`.
    poles : array_like of complex
        ``n`` poles; complex poles must come with their conjugates.
    method : {"auto", "robust", "schur", "ackermann"}
        ``auto`` (default): robust eigenstructure assignment (Kautsky-Nichols-Van Dooren / Tits-Yang
        family, minimizing the eigenvector condition number) where it applies, Varga's Schur method
        when a pole is repeated more often than rank(B) (which scipy, python-control and MATLAB
        refuse); ``ackermann`` is single-input only and numerically poor (a test oracle).
    maxiter, rtol : optional
        Iteration bound and relative stopping tolerance of the robust iteration; hitting the bound
        is reported in ``status`` (``"iteration_limit"``) and ``warnings``, not raised.
    alpha : optional
        Partial placement (``method="schur"``, as ``control.place_varga``): eigenvalues of ``A`` with
        ``Re < alpha`` (or ``|z| < alpha`` when ``dt`` is given) are kept; ``poles`` replace the others.
    dt : float, optional
        Sample time in seconds of a discrete ``A``; absent or ``None`` means continuous time. It
        decides what "stable" means in the warnings and for ``alpha``. See the module docstring
        for the forgotten-``dt`` guard.

    Returns
    -------
    PlacementResult
        ``.gain`` (``K``), ``.achieved_poles``, ``.requested_poles``, ``.status``, ``.warnings``
        and the report fields. MIMO gains are not unique: compare poles, not gains, with other
        tools.

    python-control users: ``K = luenberger.place(A, B, p)`` followed by ``A - B @ K`` works,
    because a :class:`PlacementResult` converts to its gain wherever numpy wants an array
    (``numpy.asarray(K)``, ``B @ K``). It is not an ndarray itself: ``K.T`` or ``K[0]`` raise an
    error saying to use ``.gain``.

    Raises
    ------
    LuenbergerError
        Wrong shapes, NaN/inf, pole count != n, unpaired complex poles, an uncontrollable mode not
        among the poles, multiplicity above rank(B) with ``method="robust"``, unknown method,
        discrete-looking poles without ``dt``.

    Examples
    --------
    >>> import numpy as np, luenberger
    >>> A, B = np.array([[0.0, 1], [0, 0]]), np.array([[0.0], [1]])
    >>> r = luenberger.place(A, B, [-1, -2])
    >>> np.round(r.gain, 12).tolist(), r.status
    ([[2.0, 3.0]], 'converged')
    >>> sorted(np.round(np.linalg.eigvals(A - B @ r).real, 12).tolist())
    [-2.0, -1.0]
    """
    if (type(method) is str and method == "auto" and maxiter is None and rtol is None and alpha is None
            and dt is _UNSET and not removed):
        # The common call, place(A, B, poles) with float64 / complex128 arrays: the core tests
        # the types and, if they fit, designs at once (it validates shapes and values, so the
        # errors are the same); otherwise it returns None and the general path below converts.
        r = _core.place_default(A, B, poles)
        if r is not None:
            return r
    _no_extra("place", removed)
    sys = _system(A)
    if sys is not None:
        if poles is not None:
            raise LuenbergerError("place(sys, poles): B comes from the model; pass the poles second")
        poles, dt_given, dt = B, True, _model_dt(sys, dt, "place")
        a, b = sys.A, sys.B
    else:
        a, b = matrix(A, "A"), matrix(B, "B", vector_as="column")
        dt_given, dt = dt is not _UNSET, _dt(dt)
    return _core.place(a, b, _poles(poles), _method(method), _count(maxiter, "maxiter"), _real(rtol, "rtol"),
                       _real(alpha, "alpha"), dt, dt_given)


def observer_gain(A, C=None, poles=None, form: str = "predictor", dt=_UNSET, method: str = "auto", *,
                  maxiter: Optional[int] = None, rtol: Optional[float] = None) -> PlacementResult:
    """Observer gain by duality: ``eig(A - L C) = poles`` (predictor form).

    Parameters
    ----------
    A, C : array_like
        The pair; for a discrete observer ``A`` is the discrete ``Ad``. A 1-D ``C`` is a row.
        ``observer_gain(sys, poles)`` takes ``A``, ``C`` and ``dt`` from a :class:`StateSpace`
        (such as the one :func:`c2d` returns).
    poles : array_like of complex
        Error-dynamics poles.
    form : {"predictor", "current"}
        ``predictor``: ``xhat[k+1] = Ad xhat + Bd u + L (y - C xhat - D u)``, error dynamics
        ``Ad - L C`` (also the continuous-time observer). ``current`` (discrete only): the filter
        form ``xhat[k] = xbar + M (y[k] - C xbar - D u[k])``, error dynamics ``(I - M C) Ad``, poles
        placed on the pair ``(Ad, C Ad)``.
    dt : float, optional
        Sample time in seconds; absent or ``None`` means continuous time. It decides what
        "stable" means in the warnings (unstable requested poles are allowed but warned, status
        ``"unstable_poles"``) and is required for ``current``. Discrete-looking poles without
        ``dt`` are refused (see the module docstring); ``dt=None`` passes them as continuous.
    method, maxiter, rtol
        As in :func:`place`.

    Returns
    -------
    PlacementResult
        ``.gain`` is ``L`` (n x p) or ``M``; ``.achieved_poles`` are the eigenvalues of the error
        dynamics; ``.dt`` and ``.form`` say what was designed.

    Examples
    --------
    >>> import numpy as np, luenberger
    >>> r = luenberger.observer_gain([[0, 1], [0, 0]], [1, 0], [-2, -2])
    >>> np.round(r.gain, 10).ravel().tolist()
    [4.0, 4.0]
    >>> sys = luenberger.c2d([[0, 1], [0, 0]], [0, 1], [1, 0], dt=0.1)
    >>> luenberger.observer_gain(sys, [0.5, 0.6]).dt
    0.1
    """
    sys = _system(A)
    if sys is not None:
        if poles is not None:
            raise LuenbergerError("observer_gain(sys, poles): C comes from the model; pass the poles second")
        poles, c, a = C, sys.C, sys.A
        dt_given, dt = True, _model_dt(sys, dt, "observer_gain")
    else:
        a, c = matrix(A, "A"), matrix(C, "C")
        dt_given, dt = dt is not _UNSET, _dt(dt)
    form = _string(form, "form", "predictor, current")
    return _core.observer_gain(a, c, _poles(poles), form, dt, dt_given, _method(method), _count(maxiter, "maxiter"),
                               _real(rtol, "rtol"))


def reduced_observer_gain(A, B=None, C=None, poles=None, dt=_UNSET, method: str = "auto", *,
                          maxiter: Optional[int] = None, rtol: Optional[float] = None) -> ReducedObserverResult:
    """Reduced-order (Luenberger/Gopinath) observer for ``C = [I 0]``: estimates only the unmeasured states.

    With the state split as ``x = [x1; x2]``, ``x1 = y`` measured (``p`` states) and ``x2`` the
    ``n - p`` others, the observer is ``z[k+1] = F z + H y + J u``, ``x2_hat = z + G y`` (continuous
    time: ``dz/dt = F z + H y + J u``), with error dynamics ``F = A22 - G A12`` whose eigenvalues
    are ``poles`` (placed on the pair ``(A22, A12)`` by duality).

    Parameters
    ----------
    A, B, C : array_like
        The model; ``C`` must be exactly ``[I_p 0]`` (a selection of the first ``p`` states, e.g.
        positions in the state order ``[q; qdot]``) with ``p < n``. A 1-D ``B`` is a column.
        ``reduced_observer_gain(sys, poles)`` takes them and ``dt`` from a :class:`StateSpace`.
    poles : array_like of complex
        ``n - p`` poles of the estimation error of the unmeasured states.
    dt : float, optional
        Sample time in seconds; absent or ``None`` means continuous time (with the
        forgotten-``dt`` guard of :func:`observer_gain`).
    method, maxiter, rtol
        As in :func:`place`.

    Returns
    -------
    ReducedObserverResult
        ``.gain`` is ``G`` ((n - p) x p); ``.F``, ``.H``, ``.J`` and ``.G`` are the matrices of the
        form above; ``.achieved_poles`` the eigenvalues of ``F``.

    Examples
    --------
    >>> import numpy as np, luenberger
    >>> r = luenberger.reduced_observer_gain([[1, 0.1], [0, 1]], [0.005, 0.1], [1, 0], [0.5], dt=0.1)
    >>> np.round(r.gain, 12).tolist(), np.round(r.F, 12).tolist()
    ([[5.0]], [[0.5]])
    """
    sys = _system(A)
    if sys is not None:
        if C is not None or poles is not None:
            raise LuenbergerError("reduced_observer_gain(sys, poles): B and C come from the model; pass the poles second")
        poles, a, b, c = B, sys.A, sys.B, sys.C
        dt_given, dt = True, _model_dt(sys, dt, "reduced_observer_gain")
    else:
        a, b, c = matrix(A, "A"), matrix(B, "B", vector_as="column"), matrix(C, "C")
        dt_given, dt = dt is not _UNSET, _dt(dt)
    return _core.reduced_observer_gain(a, b, c, _poles(poles), dt, dt_given, _method(method),
                                       _count(maxiter, "maxiter"), _real(rtol, "rtol"))


def faster_poles(poles, factor: float, dt: Optional[float] = None) -> np.ndarray:
    """Poles ``factor`` times faster, mapped in the right domain (the lesson's rule for observers).

    Continuous time (``dt=None``): ``s -> factor * s``. Discrete time: ``z -> z**factor``, which
    is the same speed-up of the underlying continuous poles (``z = exp(s dt)``); a negative real
    discrete pole needs an integer ``factor``.

    Examples
    --------
    >>> import luenberger
    >>> luenberger.faster_poles([-1, -2], 5).real.tolist()
    [-5.0, -10.0]
    >>> [round(z, 12) for z in luenberger.faster_poles([0.9], 2, dt=0.001).real.tolist()]
    [0.81]
    """
    p = _poles(poles)
    try:
        factor = _real(factor, "factor")
    except LuenbergerError:
        raise LuenbergerError(f"factor must be a number, got {factor!r}") from None
    if factor is None:
        raise LuenbergerError("factor must be a number, got None")
    return _core.faster_poles(p, factor, _dt(dt) is not None)


def _optional_vector(x, name):
    return None if x is None else vector(x, name)


class Observer:
    """The deployed observer step (the no_std ``luenberger-runtime`` itself), driven from Python.

    ``Observer(Ad, Bd, C, L, D=None, form="predictor", x0=None, u0=None, y0=None)`` builds the
    discrete observer for the model ``x[k+1] = Ad x + Bd u, y = C x + D u`` in deviation
    coordinates around the operating point ``(x0, u0, y0)`` (zeros by default), so
    :meth:`update` takes raw measurements and raw inputs and :meth:`estimate` returns the raw
    state estimate.

    * ``form="predictor"``: ``update(y[k], u[k])`` computes
      ``xhat[k+1] = Ad xhat + Bd u + L (y - C xhat - D u)`` (error dynamics ``Ad - L C``).
    * ``form="current"``: ``update(y[k], u[k])`` computes ``xbar = Ad xhat[k-1] + Bd u[k-1]``, then
      ``xhat[k] = xbar + M (y[k] - C xbar - D u[k])`` (error dynamics ``(I - M C) Ad``).

    The arithmetic is the runtime's, bit for bit (the same Rust code runs), at any size:
    ``kernel="auto"`` (the default) uses the compiled fixed-size kernel where one exists (``n <= 4``
    states with up to 4 inputs and outputs, and robot sizes ``(2k, k, k)``, ``k = 1..7``) and the
    runtime's run-time-sized observer otherwise (it allocates once here, never in a step);
    ``kernel="fixed"`` or ``"dynamic"`` forces one of them.

    Examples
    --------
    >>> import numpy as np, luenberger
    >>> A = [[1.0, 2, 3], [4, 5, 6], [7, 8, 9]]; B = [10.0, 11, 12]
    >>> C = [[16.0, 17, 18], [19, 20, 21]]; D = [[22.0], [23]]
    >>> L = [[24.0, 25], [26, 27], [28, 29]]
    >>> obs = luenberger.Observer(A, B, C, L, D=D)
    >>> obs.reset([1, 2, 3]); obs.update([5, 6], [4])
    >>> obs.estimate().tolist()
    [-9634.0, -10402.0, -11170.0]
    """

    def __init__(self, A, B, C, L, D=None, form: str = "predictor", x0=None, u0=None, y0=None,
                 kernel: str = "auto"):
        if not isinstance(form, str):
            raise LuenbergerError(f"form must be 'predictor' or 'current', got {form!r}")
        if not isinstance(kernel, str):
            raise LuenbergerError(f"kernel must be 'auto', 'fixed' or 'dynamic', got {kernel!r}")
        self._inner = _core._RuntimeObserver(
            matrix(A, "A"), matrix(B, "B", vector_as="column"), matrix(C, "C"), optional_matrix(D, "D"),
            matrix(L, "L", vector_as="column"), form, _optional_vector(x0, "x0"), _optional_vector(u0, "u0"),
            _optional_vector(y0, "y0"), kernel)
        self.form = form

    def update(self, y, u) -> None:
        """One step with the raw measurement ``y[k]`` and the raw input ``u[k]`` of the same sample."""
        self._inner.update(vector(y, "y"), vector(u, "u"))

    def correct(self, y) -> None:
        """Split step, first half: take the raw measurement of this sample."""
        self._inner.correct(vector(y, "y"))

    def predict(self, u) -> None:
        """Split step, second half: advance one sample with the raw input applied over it."""
        self._inner.predict(vector(u, "u"))

    def estimate(self) -> np.ndarray:
        """The raw state estimate (operating point added back)."""
        return self._inner.estimate()

    def reset(self, xhat0) -> None:
        """Restart from the raw estimate ``xhat0``."""
        self._inner.reset(vector(xhat0, "xhat0"))

    def run(self, ys, us) -> np.ndarray:
        """``update`` for every row of ``ys`` (steps x p) and ``us`` (steps x m); returns the estimates
        after each step (steps x n). One call into Rust for the whole loop."""
        return self._inner.run(matrix(ys, "ys", vector_as="column"), matrix(us, "us", vector_as="column"))


def _lock(lock):
    if lock is None:
        return None
    items = list(lock.items()) if isinstance(lock, dict) else lock
    if isinstance(items, (str, bytes)):
        raise LuenbergerError(f"lock must be a dict {{joint: position}} or a list of (joint, position) pairs, got {lock!r}")
    out = []
    try:
        items = list(items)
    except TypeError:
        raise LuenbergerError(f"lock must be a dict {{joint: position}} or a list of (joint, position) pairs, "
                              f"got {lock!r}") from None
    for item in items:
        if isinstance(item, (str, bytes)) or not hasattr(item, "__len__") or len(item) != 2:
            raise LuenbergerError(f"lock entries must be (joint, position) pairs, got {item!r}")
        name, pos = item
        if not isinstance(name, str):
            raise LuenbergerError(f"lock: the joint name must be a string, got {name!r}")
        out.append((name, _real(pos, f"lock position of {name!r}")))
    return out


def _path(path) -> str:
    try:
        p = os.fspath(path)
    except TypeError:
        raise LuenbergerError(f"path must be a str or os.PathLike naming a URDF file, got {path!r}") from None
    return os.fsdecode(p) if isinstance(p, bytes) else p


def linearize_urdf(path, q0, qd0=None, tau0=None, *, joints=None, lock=None, measured=None, mimic: str = "follow",
                   gravity=None, damping: str = "viscous") -> Linearization:
    """Linearize a fixed-base URDF robot at ``(q0, qd0, tau0)`` with exact (analytic) derivatives.

    ``M(q) qdd + C(q, qd) qd + g(q) = tau`` becomes ``dx/dt = A x + B u``, ``y = C x`` in deviation
    coordinates around the operating point, state ``x = [q; qdot]``, input ``u = tau``, with
    ``A = [[0, I], [d qdd/dq, d qdd/d qdot]]`` and ``B = [[0], [M^-1]]``.

    Parameters
    ----------
    path : str or os.PathLike
        The URDF file. Revolute, continuous, prismatic and fixed joints; floating and planar
        joints are refused (fixed-base arms are the scope).
    q0 : array_like
        Positions of the modelled joints (state order: the tree order).
    qd0, tau0 : array_like, optional
        Velocities (default 0) and joint forces (default gravity compensation ``g(q0)``, so the
        point is an equilibrium; otherwise the affine term is kept in ``drift``).
    joints : list of str, optional
        Modelled joints (default: every movable non-mimic joint); the others are locked.
    lock : dict or list of (name, position), optional
        Positions of locked joints (default 0 clamped into the limits).
    measured : list of str, optional
        Measured joints (rows of ``C``; default all, ``C = [I 0]``).
    mimic : {"follow", "lock"}
    gravity : 3 floats, optional
        Base-frame gravity, default ``[0, 0, -9.81]``.
    damping : {"viscous", "rigid_body"}
        Whether the URDF ``<dynamics damping>`` enters ``A`` (Coulomb friction is only reported).

    Returns
    -------
    Linearization
        ``A``, ``B``, ``C``, ``D`` (numpy arrays), ``x0``, ``u0``, ``y0``, ``drift``, ``qdd0``,
        ``equilibrium``, ``drift_norm_inf``, ``tau0_source`` (``"gravity_compensation"`` or
        ``"given"``), ``damping``, ``coordinates``, ``measured``, ``friction``
        (:class:`JointFriction`), ``locked`` (:class:`LockedJoint`). It can be passed to
        :func:`c2d` and the design functions in place of the matrices.
    """
    opt = (lambda v, name: None if v is None else vector(v, name).tolist())
    g = None
    if gravity is not None:
        g = vector(gravity, "gravity").tolist()
        if len(g) != 3:
            raise LuenbergerError(f"gravity must have 3 entries (x, y, z in the base frame), got {len(g)}")
    return _core.linearize_urdf(_path(path), vector(q0, "q0").tolist(), opt(qd0, "qd0"), opt(tau0, "tau0"),
                                _names(joints, "joints"), _lock(lock), _names(measured, "measured"),
                                _string(mimic, "mimic", "follow, lock"),
                                g, _string(damping, "damping", "viscous, rigid_body"))


# --- Riccati equations, LQR and steady-state Kalman gains (issue #14) -------------------------
# python-control's argument order and return tuples, so these drop in for control.dare, care,
# lqr, dlqr, lqe and dlqe. Sign convention: u = -K x (closed loop A - B K), observer error
# dynamics A - L C.


def _regulator(function: str, A, B, Q, R, N, discrete: bool, identity_r: bool = False):
    """(A, B, Q, R, N) as arrays; ``A`` may be a :class:`StateSpace`, then the rest shift left
    (``lqr(sys, Q, R[, N])``, as python-control). ``identity_r``: a missing ``R`` is the identity."""
    if isinstance(A, StateSpace):
        sys, Q, R, N = A, B, Q, R
        if discrete and sys.dt is None:
            raise LuenbergerError(f"{function}() needs a discrete model, got a continuous StateSpace; use lqr()")
        if not discrete and sys.dt is not None:
            raise LuenbergerError(f"{function}() needs a continuous model, got one with dt={sys.dt!r}; use dlqr()")
        a, b = sys.A, sys.B
    else:
        a, b = matrix(A, "A"), matrix(B, "B", vector_as="column")
    if R is None and identity_r:
        R = np.eye(b.shape[1])
    if Q is None or R is None:
        raise LuenbergerError(f"{function}() needs the weights Q and R")
    return a, b, matrix(Q, "Q"), matrix(R, "R"), optional_matrix(N, "N", vector_as="column")


def dare(A, B, Q, R, S=None):
    """Stabilizing solution of the discrete algebraic Riccati equation
    ``A^T X A - X - (A^T X B + S)(R + B^T X B)^-1 (B^T X A + S^T) + Q = 0``.

    Returns ``X, L, G`` as python-control's ``dare``: the solution, the closed-loop eigenvalues
    ``eig(A - B G)`` (complex array) and the gain ``G = (R + B^T X B)^-1 (B^T X A + S^T)``.
    ``X`` equals ``scipy.linalg.solve_discrete_are(A, B, Q, R, s=S)``. Solved by a
    structure-preserving doubling algorithm with Newton refinement (see ``docs/kalman.md``).

    Raises :class:`LuenbergerError` for bad shapes or values, a singular or indefinite ``R``, and
    an unstabilizable problem (the message names the mode).

    >>> import luenberger
    >>> X, L, G = luenberger.dare([[1, 0.1], [0, 1]], [0, 1], [[1, 0], [0, 1]], [[1]])
    >>> [round(float(v), 12) for v in G[0]]
    [0.589088171379, 0.71188394348]
    >>> bool(abs(L).max() < 1)
    True
    """
    a, b, q, r, s = _regulator("dare", A, B, Q, R, S, True)
    x, g, e = _core.riccati(a, b, q, r, s, True)
    return x, e, g


def care(A, B, Q, R=None, S=None):
    """Stabilizing solution of the continuous algebraic Riccati equation
    ``A^T X + X A - (X B + S) R^-1 (B^T X + S^T) + Q = 0``.

    Returns ``X, L, G`` as python-control's ``care``: the solution, ``eig(A - B G)`` and
    ``G = R^-1 (B^T X + S^T)``. ``R`` defaults to the identity, as in python-control.

    >>> import luenberger
    >>> X, L, G = luenberger.care([[0, 1], [0, 0]], [0, 1], [[1, 0], [0, 1]], [[1]])
    >>> [[round(float(v), 12) for v in row] for row in X]
    [[1.732050807569, 1.0], [1.0, 1.732050807569]]
    """
    a, b, q, r, s = _regulator("care", A, B, Q, R, S, False, identity_r=True)
    x, g, e = _core.riccati(a, b, q, r, s, False)
    return x, e, g


def lqr(A, B, Q=None, R=None, N=None):
    """Continuous linear-quadratic regulator: ``K, S, E = lqr(A, B, Q, R[, N])`` (or
    ``lqr(sys, Q, R[, N])``), as python-control.

    Minimizes ``integral of x^T Q x + u^T R u + 2 x^T N u`` for ``dx/dt = A x + B u`` with
    ``u = -K x``: ``K = R^-1 (B^T S + N^T)``, ``S`` the CARE solution, ``E = eig(A - B K)``.

    >>> import luenberger
    >>> K, S, E = luenberger.lqr([[0, 1], [0, 0]], [0, 1], [[1, 0], [0, 1]], [[1]])
    >>> [round(float(v), 12) for v in K[0]]
    [1.0, 1.732050807569]
    >>> sorted(round(float(z.real), 12) for z in E)
    [-0.866025403784, -0.866025403784]
    """
    a, b, q, r, n = _regulator("lqr", A, B, Q, R, N, False)
    x, k, e = _core.riccati(a, b, q, r, n, False)
    return k, x, e


def dlqr(A, B, Q=None, R=None, N=None):
    """Discrete linear-quadratic regulator: ``K, S, E = dlqr(A, B, Q, R[, N])`` (or
    ``dlqr(sys, Q, R[, N])`` with a discrete :class:`StateSpace`), as python-control.

    Minimizes ``sum of x^T Q x + u^T R u + 2 x^T N u`` for ``x[k+1] = A x + B u`` with
    ``u = -K x``: ``K = (R + B^T S B)^-1 (B^T S A + N^T)``, ``S`` the DARE solution,
    ``E = eig(A - B K)``.

    >>> import luenberger
    >>> K, S, E = luenberger.dlqr([[1, 0.1], [0, 1]], [0, 1], [[1, 0], [0, 1]], [[1]])
    >>> [round(float(v), 12) for v in K[0]]
    [0.589088171379, 0.71188394348]
    """
    a, b, q, r, n = _regulator("dlqr", A, B, Q, R, N, True)
    x, k, e = _core.riccati(a, b, q, r, n, True)
    return k, x, e


def _estimator(function: str, args, discrete: bool):
    """(A, G, C, QN, RN, NN, dt) from ``(A, G, C, QN, RN[, NN])`` or ``(sys, QN, RN[, NN])``
    (then ``G = sys.B``, as python-control)."""
    if args and isinstance(args[0], StateSpace):
        sys = args[0]
        if len(args) not in (3, 4):
            raise LuenbergerError(f"{function}(sys, QN, RN[, NN]) takes 3 or 4 arguments, got {len(args)}")
        if discrete and sys.dt is None and function != "kalman":
            raise LuenbergerError(f"{function}() needs a discrete model, got a continuous StateSpace; use lqe()")
        if not discrete and sys.dt is not None:
            raise LuenbergerError(f"{function}() needs a continuous model, got one with dt={sys.dt!r}; use dlqe()")
        qn, rn, nn = args[1], args[2], (args[3] if len(args) == 4 else None)
        a, g, c, dt = sys.A, sys.B, sys.C, sys.dt
    else:
        if len(args) not in (5, 6):
            raise LuenbergerError(f"{function}(A, G, C, QN, RN[, NN]) takes 5 or 6 arguments, got {len(args)}")
        a, g, c = matrix(args[0], "A"), matrix(args[1], "G", vector_as="column"), matrix(args[2], "C")
        qn, rn, nn = args[3], args[4], (args[5] if len(args) == 6 else None)
        dt = None
    return (a, g, c, matrix(qn, "QN"), matrix(rn, "RN"), optional_matrix(nn, "NN", vector_as="column"), dt)


def lqe(*args):
    """Continuous steady-state Kalman gain: ``L, P, E = lqe(A, G, C, QN, RN[, NN])`` (or
    ``lqe(sys, QN, RN[, NN])`` with ``G = sys.B``), as python-control.

    For ``dx/dt = A x + B u + G w``, ``y = C x + D u + v`` with noise densities ``E[w w^T] = QN``,
    ``E[v v^T] = RN``, ``E[w v^T] = NN``: ``L = (P C^T + G NN) RN^-1``, ``P`` the steady-state error
    covariance, ``E = eig(A - L C)``.

    >>> import luenberger
    >>> L, P, E = luenberger.lqe([[0, 1], [0, 0]], [[1, 0], [0, 1]], [[1, 0]], [[1, 0], [0, 1]], [[1]])
    >>> [round(float(v), 12) for v in L[:, 0]]
    [1.732050807569, 1.0]
    """
    a, g, c, qn, rn, nn, _ = _estimator("lqe", args, False)
    k = _core.kalman_gains(a, g, c, qn, rn, nn, False, None)
    return k.predictor_gain, k.a_priori, k.poles


def dlqe(*args):
    """Discrete steady-state Kalman **predictor** gain: ``L, P, E = dlqe(A, G, C, QN, RN[, NN])``
    (or ``dlqe(sys, QN, RN[, NN])`` with ``G = sys.B``), as python-control.

    For ``x[k+1] = A x + B u + G w``, ``y = C x + D u + v`` with per-sample covariances ``QN``,
    ``RN`` and cross covariance ``NN``: ``L = (A P C^T + G NN)(C P C^T + RN)^-1`` for
    ``xhat[k+1|k] = A xhat[k|k-1] + B u + L (y - C xhat[k|k-1] - D u)``, ``P`` the a-priori
    covariance, ``E = eig(A - L C)``. The filter (current-form) gain is in :func:`kalman`.

    With ``A = 0`` the prediction cannot use the measurement: ``L = 0``.

    >>> import luenberger
    >>> L, P, E = luenberger.dlqe([[0]], [[0.1]], [[1]], [[10]], [[2]])
    >>> float(L[0, 0]), round(float(P[0, 0]), 15)
    (0.0, 0.1)
    """
    a, g, c, qn, rn, nn, _ = _estimator("dlqe", args, True)
    k = _core.kalman_gains(a, g, c, qn, rn, nn, True, None)
    return k.predictor_gain, k.a_priori, k.poles


def kalman(*args, dt=_UNSET) -> KalmanResult:
    """Steady-state Kalman design: ``kalman(A, G, C, QN, RN, dt=...)`` or ``kalman(sys, QN, RN)``
    (``G = sys.B``, ``dt`` from the model). Returns a :class:`KalmanResult`.

    Discrete (``dt`` given, or a discrete ``sys``): both forms and both covariances, with
    ``S = C P C^T + RN``:

    * ``predictor_gain`` ``L = A P C^T S^-1``: ``xhat[k+1|k] = A xhat[k|k-1] + B u + L (y - C xhat[k|k-1] - D u)``,
      error dynamics ``A - L C`` (python-control ``dlqe``'s ``L``; :class:`Observer` ``form="predictor"``);
    * ``filter_gain`` ``M = P C^T S^-1``: ``xhat[k|k] = xhat[k|k-1] + M (y - C xhat[k|k-1] - D u)``,
      error dynamics ``(I - M C) A`` (MATLAB ``kalman``'s ``M``; :class:`Observer` ``form="current"``);
    * ``a_priori`` ``P`` (covariance of ``x[k] - xhat[k|k-1]``) and ``a_posteriori``
      ``Z = (I - M C) P`` (of ``x[k] - xhat[k|k]``).

    Continuous (no ``dt``): ``predictor_gain`` is ``lqe``'s ``L`` and ``a_priori`` its ``P``; the
    filter fields are ``None``. No cross covariance: the filter form needs ``NN = 0``.

    >>> import luenberger
    >>> k = luenberger.kalman([[0]], [[0.1]], [[1]], [[10]], [[2]], dt=0.01)
    >>> float(k.predictor_gain[0, 0]), round(float(k.filter_gain[0, 0] * 21), 12), k.status
    (0.0, 1.0, 'converged')
    >>> round(float(k.a_posteriori[0, 0]), 15) == round(0.1 * 2 / 2.1, 15)
    True
    """
    if args and isinstance(args[0], StateSpace):
        if len(args) != 3:
            raise LuenbergerError(f"kalman(sys, QN, RN) takes 3 arguments, got {len(args)}")
        a, g, c, qn, rn, _, _ = _estimator("kalman", args, True)
        dt = _model_dt(args[0], dt, "kalman")
    else:
        if len(args) != 5:
            raise LuenbergerError(f"kalman(A, G, C, QN, RN, dt=...) takes 5 arguments, got {len(args)}")
        a, g, c, qn, rn, _, _ = _estimator("kalman", args, True)
        dt = _dt(dt)
    return _core.kalman_gains(a, g, c, qn, rn, None, dt is not None, dt)
class SimulationResult:
    """What :func:`simulate` returns: trajectories as numpy arrays (one row per period
    ``k = 0 … steps_run - 1``), the metrics and the status.

    Attributes
    ----------
    times : ndarray (steps_run,)
        ``k * dt``.
    states, estimates : ndarray (steps_run, n)
        True plant states ``x[k]`` and the runtime's estimate of them (the prediction
        ``xhat[k|k-1]`` in the predictor form, the filtered ``xhat[k|k]`` in the current form).
    measurements : ndarray (steps_run, p)
        Encoder outputs given to the observer.
    inputs : ndarray (steps_run, m)
        Inputs applied over each period.
    fd_velocity, filtered_velocity : ndarray (steps_run, pairs)
        Finite-differenced encoder velocity per (position output, velocity state) pair, and the
        same low-pass filtered at the observer's bandwidth (empty when ``C`` is not ``[I 0]``).
    error_norms : ndarray (steps_run,)
        ``||x[k] - xhat[k]||_2``.
    gain : ndarray (n, p)
        The observer gain designed (``L`` or ``M``).
    metrics : dict
        ``initial_error``, ``final_error``, ``settling_steps`` (steps until the error falls by
        1e-3 and stays there, or ``None``), ``peak_amplification``, ``steady_state_error``,
        ``filter_bandwidth`` (rad/s), ``rms_from``, ``velocity_rms`` (a list of dicts: ``output``,
        ``state``, ``observer``, ``finite_difference``, ``filtered``); defined in
        ``docs/verification.md``.
    status : {"completed", "diverged"}
        ``diverged_step`` and ``diverged_norm`` are set when the plant state blew up (the
        trajectories hold the periods before).
    warnings : list of str
    """

    def __init__(self, d: dict):
        self.times = d["times"]
        self.states = d["states"]
        self.estimates = d["estimates"]
        self.measurements = d["measurements"]
        self.inputs = d["inputs"]
        self.fd_velocity = d["fd_velocity"]
        self.filtered_velocity = d["filtered_velocity"]
        self.error_norms = d["error_norms"]
        self.gain = d["gain"]
        self.dt = d["dt"]
        self.steps_run = d["steps_run"]
        self.status = d["status"]
        self.diverged_step = d.get("diverged_step")
        self.diverged_norm = d.get("diverged_norm")
        self.metrics = d["metrics"]
        self.warnings = d["warnings"]

    def __repr__(self) -> str:
        return (f"SimulationResult(status={self.status!r}, steps_run={self.steps_run}, "
                f"final_error={self.metrics['final_error']:.3e})")


def simulate(sys, poles, x0, steps: int, *, form: str = "predictor", method: str = "auto", plant=None,
             xhat0=None, u=None, counts_per_revolution: Optional[float] = None, noise_std: float = 0.0,
             seed: int = 0, delay: int = 0) -> SimulationResult:
    """Designs an observer on the discrete model ``sys`` and runs it, in the deployed runtime
    (``luenberger-runtime``, the code that goes on the robot), against a plant for ``steps``
    periods.

    Each period ``k``: the plant's output goes through the encoder (quantized, noisy, delayed as
    asked); the runtime takes the measurement and the input held on the plant; the plant
    advances one period with that input held (ZOH). Error dynamics ``Ad - L C`` (predictor) or
    ``(I - M C) Ad`` (current).

    Parameters
    ----------
    sys : StateSpace
        The discrete design model (``dt`` set), e.g. from :func:`c2d`.
    poles : array_like of complex
        Observer error-dynamics poles (discrete, inside the unit circle for a stable observer).
    x0 : array_like
        Initial plant state.
    steps : int
        Periods to run (> 0).
    form : {"predictor", "current"}
    method : str
        Placement method, as in :func:`place`.
    plant : StateSpace, optional
        Default: the design model itself (then the error obeys the error dynamics exactly). A
        continuous :class:`StateSpace` (``dt=None``) is integrated exactly over each period with
        the input held (ZOH) at ``sys.dt``, so a design made at one sample time can be tried on
        the plant sampled at another (``c2d`` the same continuous model at a different ``dt``).
    xhat0 : array_like, optional
        Initial estimate (default zero).
    u : array_like, optional
        Input held on the plant and given to the observer at every step (default zero).
    counts_per_revolution : float, optional
        Encoder resolution: outputs quantized to ``2 pi / counts`` (default none).
    noise_std : float
        Standard deviation of seeded Gaussian measurement noise (default 0).
    seed : int
        Seed of the noise.
    delay : int
        Measurement delay in whole samples (shorter than the run).

    Returns
    -------
    SimulationResult

    Raises
    ------
    LuenbergerError
        For a continuous ``sys``, non-positive ``steps``, a negative or NaN noise level or count
        resolution, a delay not shorter than the run, wrong sizes or non-finite vectors, or a
        failed placement.

    Examples
    --------
    The lesson's experiment: the 2-DOF arm, ``x0 = [0.1, 0, -0.2, 0]``, ``xhat0 = 0``, ``u = 0``,
    1000 steps at 1 ms.

    >>> import luenberger
    >>> A = [[0, 1, 0, 0], [0, -1, 0, 0], [0, 0, 0, 1], [0, 0, 0, -1]]  # [q1, qd1, q2, qd2]
    >>> B = [[0, 0], [5, 0], [0, 0], [0, 5]]
    >>> C = [[1, 0, 0, 0], [0, 0, 1, 0]]
    >>> sys = luenberger.c2d(A, B, C, dt=0.001)
    >>> r = luenberger.simulate(sys, [0.3, 0.35, 0.4, 0.45], [0.1, 0, -0.2, 0], 1000)
    >>> r.states.shape, r.status
    ((1000, 4), 'completed')
    >>> bool(r.metrics["final_error"] < 1e-12)
    True
    """
    if not isinstance(sys, StateSpace):
        raise LuenbergerError("simulate(sys, ...): sys must be a discrete StateSpace (for example from c2d)")
    if sys.dt is None:
        raise LuenbergerError("simulate: sys is continuous (dt=None); discretize it first, e.g. c2d(sys, dt=...)")
    steps = _count(steps, "steps")
    form = _string(form, "form", "predictor, current")
    plant_mats = None
    if plant is not None:
        if not isinstance(plant, StateSpace) or plant.dt is not None:
            raise LuenbergerError("plant must be a continuous StateSpace (dt=None); "
                                  "leave it out to simulate on the discrete design model")
        plant_mats = (plant.A, plant.B, plant.C, plant.D)
    opt = (lambda v, name: None if v is None else vector(v, name).tolist())
    counts = None if counts_per_revolution is None else _real(counts_per_revolution, "counts_per_revolution")
    noise = _real(noise_std, "noise_std")
    d = _core.simulate(sys.A, sys.B, sys.C, sys.D, sys.dt, _poles(poles), form, _method(method),
                       vector(x0, "x0").tolist(), steps, opt(xhat0, "xhat0"), opt(u, "u"), plant_mats,
                       counts, noise, _nonnegative_int(seed, "seed"), _nonnegative_int(delay, "delay"))
    return SimulationResult(d)
