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

import numpy as np

from . import _core
from ._core import LuenbergerError
from ._normalize import matrix, optional_matrix
from ._report import Report

__all__ = [
    "LuenbergerError",
    "Report",
    "c2d",
    "ctrb",
    "obsv",
    "observability",
    "controllability",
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
