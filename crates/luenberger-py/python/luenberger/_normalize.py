"""Argument normalization shared by the public functions.

Lists are accepted wherever arrays are. A 1-D ``B`` is a column and a 1-D ``C`` a row, as
python-control does; a scalar is a 1x1 matrix. Everything becomes a 2-D float64 array (any memory
layout: the core copies element by element) before it reaches the Rust core, which validates shapes and values and raises
:class:`LuenbergerError` (a ``ValueError``) with the Rust message.
"""

from __future__ import annotations

import numpy as np

from ._core import LuenbergerError


def matrix(x, name: str, vector_as: str = "row") -> np.ndarray:
    """``x`` as a 2-D float64 array; a 1-D input becomes a ``row`` or a ``column``."""
    if type(x) is np.ndarray and x.ndim == 2 and x.dtype == np.float64:
        return x  # already what the core takes; the common case, kept cheap
    if x is None:
        raise LuenbergerError(f"matrix {name} is missing")
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError) as e:  # ragged lists and the like
        raise LuenbergerError(f"matrix {name} is not a rectangular array of numbers: {e}") from None
    if arr.dtype == object:
        raise LuenbergerError(f"matrix {name} is not a rectangular array of numbers")
    if np.iscomplexobj(arr):
        if np.any(arr.imag != 0):
            raise LuenbergerError(f"matrix {name} has complex entries; luenberger works with real matrices")
        arr = arr.real
    try:
        arr = arr.astype(np.float64, copy=False)
    except (TypeError, ValueError):
        raise LuenbergerError(f"matrix {name} does not hold numbers (dtype {arr.dtype})") from None
    if arr.ndim == 0:
        arr = arr.reshape(1, 1)
    elif arr.ndim == 1:
        arr = arr.reshape(-1, 1) if vector_as == "column" else arr.reshape(1, -1)
    elif arr.ndim > 2:
        raise LuenbergerError(f"matrix {name} must be 1-D or 2-D, got {arr.ndim}-D with shape {arr.shape}")
    return arr


def optional_matrix(x, name: str, vector_as: str = "row"):
    """Like :func:`matrix`, but ``None`` stays ``None``."""
    return None if x is None else matrix(x, name, vector_as)


def vector(x, name: str) -> np.ndarray:
    """``x`` as a 1-D float64 array; a column or row matrix is flattened, a scalar has length 1."""
    arr = matrix(x, name, vector_as="column")
    if arr.shape[0] != 1 and arr.shape[1] != 1:
        raise LuenbergerError(f"vector {name} must be 1-D, got shape {arr.shape}")
    return arr.ravel().copy()


def poles(p, name: str = "poles"):
    """Poles as (real parts, imaginary parts), 1-D; a 1xN row or Nx1 column is accepted."""
    if p is None:
        raise LuenbergerError(f"{name} are missing")
    try:
        arr = np.asarray(p, dtype=np.complex128)
    except (TypeError, ValueError) as e:
        raise LuenbergerError(f"{name} must be numbers (real or complex): {e}") from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    elif arr.ndim == 2 and 1 in arr.shape:
        arr = arr.ravel()
    elif arr.ndim != 1:
        raise LuenbergerError(f"{name} must be a 1-D sequence, got shape {arr.shape}")
    return np.ascontiguousarray(arr.real, dtype=np.float64), np.ascontiguousarray(arr.imag, dtype=np.float64)


def complex_vector(re, im) -> np.ndarray:
    """Joins the core's (real, imaginary) pair into a complex array; real when every imaginary part is 0."""
    out = np.asarray(re) + 1j * np.asarray(im)
    return out
