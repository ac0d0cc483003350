"""luenberger: observer and state-feedback design for robot control, numpy in and out.

Conventions (the same as the Rust crates and the CLI):

* state feedback ``u = -K x``, closed loop ``A - B K``;
* observer error dynamics ``A - L C``; discrete predictor form
  ``xhat[k+1] = Ad xhat[k] + Bd u[k] + L (y[k] - C xhat[k] - D u[k])``;
  current (filter) form ``xbar = Ad xhat[k-1] + Bd u[k-1]``,
  ``xhat[k] = xbar + M (y[k] - C xbar - D u[k])`` with error dynamics ``(I - M C) Ad``;
* joint-space state order ``[q; qdot]``.

Arrays may be numpy arrays or nested lists; a 1-D ``B`` is a column and a 1-D ``C`` a row, as in
python-control. Results are float64 numpy arrays. Every error is a :class:`LuenbergerError`,
which subclasses ``ValueError`` and carries the Rust message.
"""

from __future__ import annotations

from typing import Optional, Tuple

import json
import os

import numpy as np

from . import _core
from ._core import LuenbergerError
from ._normalize import matrix, optional_matrix, poles as _poles, vector
from ._report import PlacementResult, Report

__all__ = [
    "LuenbergerError",
    "Report",
    "PlacementResult",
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
]

__version__ = "0.1.0"


def _dt(dt) -> Optional[float]:
    if dt is None:
        return None
    try:
        return float(dt)
    except (TypeError, ValueError):
        raise LuenbergerError(f"sample time must be a number, got {dt!r}") from None


def c2d(A, B, C=None, D=None, ts: float = None, method: str = "zoh", prewarp: Optional[float] = None
        ) -> Tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Discretize ``dx/dt = A x + B u, y = C x + D u`` at sample time ``ts``.

    Parameters
    ----------
    A, B, C, D : array_like
        Continuous model. ``C`` defaults to the identity (full state), ``D`` to zeros.
    ts : float
        Sample time in seconds (positive, finite).
    method : {"zoh", "foh", "tustin" (or "bilinear"), "euler", "backward_euler"}
        ZOH is exact for inputs held over each period (a digital controller driving a plant);
        it is computed with the block matrix exponential of ``[[A, B], [0, 0]] ts``.
    prewarp : float, optional
        Tustin only: frequency in rad/s at which the frequency response is matched exactly.

    Returns
    -------
    Ad, Bd, Cd, Dd : ndarray
        As ``scipy.signal.cont2discrete`` returns them (``Cd``, ``Dd`` change only for FOH,
        Tustin and backward Euler).

    Examples
    --------
    >>> import luenberger
    >>> Ad, Bd, Cd, Dd = luenberger.c2d([[0, 1], [0, 0]], [0, 1], [1, 0], ts=1.0)
    >>> Ad.tolist(), Bd.ravel().tolist()
    ([[1.0, 1.0], [0.0, 1.0]], [0.5, 1.0])
    """
    if ts is None:
        raise LuenbergerError("c2d needs the sample time ts")
    a = matrix(A, "A")
    b = matrix(B, "B", vector_as="column")
    c = np.eye(a.shape[0]) if C is None else matrix(C, "C")
    d = optional_matrix(D, "D")
    if not isinstance(method, str):
        raise LuenbergerError(f"method must be a string, got {method!r}")
    return _core.c2d(a, b, c, d, float(ts), method, None if prewarp is None else float(prewarp))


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


def observability(A, C, dt=None, *, rank_tol=None, pbh_tol=None, staircase_tol=None, margin: float = 0.0
                  ) -> Report:
    """Observability and detectability of ``(A, C)``, with their margins.

    Continuous time unless ``dt`` (the sample time) is given, which decides what a stable hidden
    mode is (``Re < -margin`` or ``|z| < 1 - margin``).

    Returns a :class:`Report` with ``holds`` (observable), ``weakly_holds`` (detectable),
    ``matrix_rank`` (rank of ``obsv(A, C)`` with its tolerance and singular values), ``modes``
    (PBH test per eigenvalue: ``eigenvalue``, ``sigma_min``, ``verdict``), ``hidden_modes``,
    ``offending_modes``, ``min_mode_sigma`` and ``warnings``. Tolerances default as documented in
    the Rust crate; the values used are in the report.

    >>> import luenberger
    >>> r = luenberger.observability([[0, 1], [0, -1]], [1, 0])
    >>> r.holds, r.weakly_holds, r.matrix_rank.rank
    (True, True, 2)
    """
    return Report.from_json(
        _core.observability_report(matrix(A, "A"), matrix(C, "C"), _dt(dt), rank_tol, pbh_tol, staircase_tol,
                                   float(margin)))


def controllability(A, B, dt=None, *, rank_tol=None, pbh_tol=None, staircase_tol=None, margin: float = 0.0
                    ) -> Report:
    """Controllability and stabilizability of ``(A, B)``: the dual of :func:`observability`.

    >>> import luenberger
    >>> luenberger.controllability([[0, 1], [0, 0]], [0, 1]).holds
    True
    """
    return Report.from_json(
        _core.controllability_report(matrix(A, "A"), matrix(B, "B", vector_as="column"), _dt(dt), rank_tol,
                                     pbh_tol, staircase_tol, float(margin)))


def _maxiter(maxiter) -> Optional[int]:
    if maxiter is None:
        return None
    if isinstance(maxiter, bool) or not isinstance(maxiter, (int, np.integer)) or maxiter < 1:
        raise LuenbergerError(f"maxiter must be a positive integer, got {maxiter!r}")
    return int(maxiter)


def _method(method) -> str:
    if not isinstance(method, str):
        raise LuenbergerError(f"method must be a string, got {method!r}")
    return method


def place(A, B, poles, method: str = "auto", *, maxiter: Optional[int] = None, rtol: Optional[float] = None,
          alpha: Optional[float] = None, dtime: bool = False) -> PlacementResult:
    """State-feedback gain ``K`` such that ``eig(A - B K) = poles`` (``u = -K x``).

    Parameters
    ----------
    A, B : array_like
        The pair; a 1-D ``B`` is a column.
    poles : array_like of complex
        ``n`` poles; complex poles must come with their conjugates.
    method : {"auto", "robust", "schur", "ackermann"}
        ``auto`` (default): robust eigenstructure assignment (Kautsky-Nichols-Van Dooren / Tits-Yang
        family, minimizing the eigenvector condition number) where it applies, Varga's Schur method
        when a pole is repeated more often than rank(B) (which scipy, python-control and MATLAB
        refuse); ``ackermann`` is single-input only and numerically poor (a test oracle).
    maxiter, rtol : optional
        Iteration bound and relative stopping tolerance of the robust iteration; hitting the bound
        is reported in ``warnings``, not raised.
    alpha, dtime : optional
        Partial placement (``method="schur"``, as ``control.place_varga``): eigenvalues of ``A`` with
        ``Re < alpha`` (or ``|z| < alpha`` when ``dtime``) are kept; ``poles`` replace the others.

    Returns
    -------
    PlacementResult
        ``.gain``, ``.achieved_poles``, ``.requested_poles`` and the report fields. MIMO gains are
        not unique: compare poles, not gains, with other tools.

    Raises
    ------
    LuenbergerError
        Wrong shapes, NaN/inf, pole count != n, unpaired complex poles, an uncontrollable mode not
        among the poles, multiplicity above rank(B) with ``method="robust"``, unknown method.

    Examples
    --------
    >>> import numpy as np, luenberger
    >>> r = luenberger.place([[0, 1], [0, 0]], [0, 1], [-1, -2])
    >>> np.round(r.gain, 12).tolist()
    [[2.0, 3.0]]
    >>> sorted(np.round(r.achieved_poles.real, 12).tolist())
    [-2.0, -1.0]
    """
    a = matrix(A, "A")
    b = matrix(B, "B", vector_as="column")
    re, im = _poles(poles)
    k, report = _core.place(a, b, re, im, _method(method), _maxiter(maxiter),
                            None if rtol is None else float(rtol), None if alpha is None else float(alpha),
                            bool(dtime))
    return PlacementResult(k, report)


def observer_gain(A, C, poles, form: str = "predictor", dt: Optional[float] = None, method: str = "auto", *,
                  maxiter: Optional[int] = None, rtol: Optional[float] = None) -> PlacementResult:
    """Observer gain by duality: ``eig(A - L C) = poles`` (predictor form).

    Parameters
    ----------
    A, C : array_like
        The pair; for a discrete observer ``A`` is the discrete ``Ad``. A 1-D ``C`` is a row.
    poles : array_like of complex
        Error-dynamics poles.
    form : {"predictor", "current"}
        ``predictor``: ``xhat[k+1] = Ad xhat + Bd u + L (y - C xhat - D u)``, error dynamics
        ``Ad - L C`` (also the continuous-time observer). ``current`` (discrete only): the filter
        form ``xhat[k] = xbar + M (y[k] - C xbar - D u[k])``, error dynamics ``(I - M C) Ad``, poles
        placed on the pair ``(Ad, C Ad)``.
    dt : float, optional
        Sample time; ``None`` means continuous time. It decides what "stable" means in the
        warnings (unstable requested poles are allowed but warned) and is required for ``current``.
    method, maxiter, rtol
        As in :func:`place`.

    Returns
    -------
    PlacementResult
        ``.gain`` is ``L`` (n x p) or ``M``; ``.achieved_poles`` are the eigenvalues of the error
        dynamics.

    Examples
    --------
    >>> import numpy as np, luenberger
    >>> r = luenberger.observer_gain([[0, 1], [0, 0]], [1, 0], [-2, -2])
    >>> np.round(r.gain, 10).ravel().tolist()
    [4.0, 4.0]
    """
    a = matrix(A, "A")
    c = matrix(C, "C")
    re, im = _poles(poles)
    if not isinstance(form, str):
        raise LuenbergerError(f"form must be 'predictor' or 'current', got {form!r}")
    gain, report = _core.observer_gain(a, c, re, im, form, _dt(dt), _method(method),
                                       _maxiter(maxiter),
                                       None if rtol is None else float(rtol))
    return PlacementResult(gain, report)


def reduced_observer_gain(A, B, C, poles, dt: Optional[float] = None, method: str = "auto", *,
                          maxiter: Optional[int] = None, rtol: Optional[float] = None) -> PlacementResult:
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
    poles : array_like of complex
        ``n - p`` poles of the estimation error of the unmeasured states.
    dt : float, optional
        Sample time; ``None`` means continuous time.
    method, maxiter, rtol
        As in :func:`place`.

    Returns
    -------
    PlacementResult
        ``.gain`` is ``G`` ((n - p) x p); ``.F``, ``.H``, ``.J`` and ``.G`` are the matrices of the
        form above; ``.achieved_poles`` the eigenvalues of ``F``.

    Examples
    --------
    >>> import numpy as np, luenberger
    >>> r = luenberger.reduced_observer_gain([[1, 0.1], [0, 1]], [0.005, 0.1], [1, 0], [0.5], dt=0.1)
    >>> np.round(r.gain, 12).tolist(), np.round(r.F, 12).tolist()
    ([[5.0]], [[0.5]])
    """
    a = matrix(A, "A")
    b = matrix(B, "B", vector_as="column")
    c = matrix(C, "C")
    re, im = _poles(poles)
    g, f, h, j, report = _core.reduced_observer_gain(a, b, c, re, im, _dt(dt), _method(method),
                                                     _maxiter(maxiter),
                                                     None if rtol is None else float(rtol))
    return PlacementResult(g, report, G=g, F=f, H=h, J=j)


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
    re, im = _poles(poles)
    try:
        factor = float(factor)
    except (TypeError, ValueError):
        raise LuenbergerError(f"factor must be a number, got {factor!r}") from None
    out_re, out_im = _core.faster_poles(re, im, factor, _dt(dt) is not None)
    return out_re + 1j * out_im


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

    The arithmetic is the runtime's, bit for bit (the same Rust code runs), for ``n <= 4`` states
    with up to 4 inputs and outputs and for robot sizes ``(2k, k, k)``, ``k = 1..7``; other sizes
    raise :class:`LuenbergerError`.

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

    def __init__(self, A, B, C, L, D=None, form: str = "predictor", x0=None, u0=None, y0=None):
        if not isinstance(form, str):
            raise LuenbergerError(f"form must be 'predictor' or 'current', got {form!r}")
        self._inner = _core._RuntimeObserver(
            matrix(A, "A"), matrix(B, "B", vector_as="column"), matrix(C, "C"), optional_matrix(D, "D"),
            matrix(L, "L", vector_as="column"), form, _optional_vector(x0, "x0"), _optional_vector(u0, "u0"),
            _optional_vector(y0, "y0"))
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


def linearize_urdf(path, q0, qd0=None, tau0=None, *, joints=None, lock=None, measured=None, mimic: str = "follow",
                   gravity=None, damping: str = "viscous") -> Report:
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
    Report
        ``A``, ``B``, ``C``, ``D`` (numpy arrays), ``x0``, ``u0``, ``y0``, ``drift``,
        ``equilibrium``, ``qdd0``, ``coordinates``, ``measured``, ``friction``, ``locked``.
    """
    if isinstance(lock, dict):
        lock = list(lock.items())
    lock_list = None if lock is None else [(str(name), float(pos)) for name, pos in lock]
    opt = (lambda v, name: None if v is None else vector(v, name).tolist())
    text = _core.linearize_urdf(os.fspath(path), vector(q0, "q0").tolist(), opt(qd0, "qd0"), opt(tau0, "tau0"),
                                None if joints is None else [str(j) for j in joints], lock_list,
                                None if measured is None else [str(m) for m in measured], str(mimic),
                                None if gravity is None else [float(g) for g in vector(gravity, "gravity")],
                                str(damping))
    raw = json.loads(text)
    for key in ("A", "B", "C", "D"):
        raw[key] = np.array(raw[key], dtype=float).reshape(len(raw[key]), -1) if raw[key] else np.zeros((0, 0))
    for key in ("x0", "u0", "y0", "drift", "qdd0"):
        raw[key] = np.array(raw[key], dtype=float)
    rep = Report.__new__(Report)
    object.__setattr__(rep, "_raw", {k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in raw.items()})
    object.__setattr__(rep, "_fields", {k: (v if isinstance(v, np.ndarray) else Report(v) if isinstance(v, dict)
                                             else [Report(x) if isinstance(x, dict) else x for x in v]
                                             if isinstance(v, list) else v) for k, v in raw.items()})
    return rep
