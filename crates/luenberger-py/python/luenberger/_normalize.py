"""Argument normalization shared by the public functions.

Lists are accepted wherever arrays are. A 1-D ``B`` is a column and a 1-D ``C`` a row, as
python-control does; a scalar is a 1x1 matrix. Everything becomes a 2-D float64 array (any memory
layout: the core copies element by element) before it reaches the Rust core, which validates shapes and values and raises
:class:`LuenbergerError` (a ``ValueError``) with the Rust message.
"""

from __future__ import annotations

import numbers
import sys

import numpy as np

from ._core import LuenbergerError

# numpy's native-byte-order descriptors are singletons: an identity test is the cheap exact check
# (a byte-swapped float64 array fails it and takes the converting path).
_FLOAT64 = np.dtype(np.float64)
_COMPLEX128 = np.dtype(np.complex128)


def matrix(x, name: str, vector_as: str = "row") -> np.ndarray:
    """``x`` as a 2-D float64 array; a 1-D input becomes a ``row`` or a ``column``."""
    if type(x) is np.ndarray and x.ndim == 2 and x.dtype is _FLOAT64:
        return x  # already what the core takes; the common case, kept cheap
    if x is None:
        raise LuenbergerError(f"matrix {name} is missing")
    try:
        arr = np.asarray(x)
    except (TypeError, ValueError, OverflowError) as e:  # ragged lists and the like
        raise LuenbergerError(f"matrix {name} is not a rectangular array of numbers: {e}") from None
    if arr.dtype == object:
        raise LuenbergerError(f"matrix {name} is not a rectangular array of numbers")
    if np.iscomplexobj(arr):
        if np.any(arr.imag != 0):
            raise LuenbergerError(f"matrix {name} has complex entries; luenberger works with real matrices")
        arr = arr.real
    try:
        arr = arr.astype(np.float64, copy=False)
    except (TypeError, ValueError, OverflowError):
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


def poles(p, name: str = "poles") -> np.ndarray:
    """Poles as a 1-D complex128 array; a 1xN row or Nx1 column is accepted."""
    if type(p) is np.ndarray and p.ndim == 1 and p.dtype is _COMPLEX128:
        return p  # the common case, kept cheap
    if p is None:
        raise LuenbergerError(f"{name} are missing")
    if isinstance(p, (str, bytes)):
        raise LuenbergerError(f"{name} must be numbers (real or complex), got {p!r}")
    try:
        arr = np.asarray(p, dtype=np.complex128)
    except (TypeError, ValueError, OverflowError) as e:
        raise LuenbergerError(f"{name} must be numbers (real or complex): {e}") from None
    if arr.ndim == 0:
        arr = arr.reshape(1)
    elif arr.ndim == 2 and 1 in arr.shape:
        arr = arr.ravel()
    elif arr.ndim != 1:
        raise LuenbergerError(f"{name} must be a 1-D sequence, got shape {arr.shape}")
    return arr


def real(x, name: str):
    """``x`` as a Python float: a real number (bool, complex and strings refused); ``None`` stays ``None``.

    Finiteness and range are checked where the value is used (the Rust core names the option)."""
    if x is None:
        return None
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Real):
        raise LuenbergerError(f"{name} must be a real number, got {x!r}")
    try:
        return float(x)
    except (OverflowError, ValueError) as e:  # an int beyond the float range
        raise LuenbergerError(f"{name} is not representable as a float: {e}") from None


# The largest iteration bound the core takes (a Rust usize on 64-bit machines is larger still).
MAX_ITERATIONS = sys.maxsize


def count(x, name: str):
    """``x`` as a positive Python int no larger than :data:`MAX_ITERATIONS`; ``None`` stays ``None``."""
    if x is None:
        return None
    if isinstance(x, (bool, np.bool_)) or not isinstance(x, numbers.Integral) or x < 1:
        raise LuenbergerError(f"{name} must be a positive integer, got {x!r}")
    if x > MAX_ITERATIONS:
        raise LuenbergerError(f"{name} = {x} exceeds the largest supported bound {MAX_ITERATIONS} (sys.maxsize)")
    return int(x)


def _is_index(x) -> bool:
    """A non-negative integer (Python or numpy), not a bool."""
    return not isinstance(x, (bool, np.bool_)) and isinstance(x, numbers.Integral) and x >= 0


def nonnegative_int(x, name: str) -> int:
    """``x`` as a non-negative Python int (a step count, a delay)."""
    if not _is_index(x):
        raise LuenbergerError(f"{name} must be a non-negative integer, got {x!r}")
    return int(x)


def indices(x, name: str):
    """A list of non-negative indices; ``None`` stays ``None``; a bare string is refused."""
    if x is None:
        return None
    if isinstance(x, (str, bytes)):
        raise LuenbergerError(f"{name} must be a list of joint indices, got {x!r}")
    try:
        items = list(x)
    except TypeError:
        raise LuenbergerError(f"{name} must be a list of joint indices, got {x!r}") from None
    bad = [i for i in items if not _is_index(i)]
    if bad:
        raise LuenbergerError(f"{name} must hold non-negative joint indices; {bad[0]!r} is not one")
    return [int(i) for i in items]


def string(x, name: str, choices: str) -> str:
    """``x`` if it is a ``str``; otherwise the error names the choices."""
    if not isinstance(x, str):
        raise LuenbergerError(f"{name} must be a string, one of {choices}; got {x!r}")
    return x


def names(x, name: str):
    """A list of names (``str``); a bare string is refused (it is not a list of joints)."""
    if x is None:
        return None
    if isinstance(x, (str, bytes)):
        raise LuenbergerError(f"{name} must be a list of names, not the single string {x!r}: write [{x!r}]")
    try:
        items = list(x)
    except TypeError:
        raise LuenbergerError(f"{name} must be a list of names, got {x!r}") from None
    bad = [v for v in items if not isinstance(v, str)]
    if bad:
        raise LuenbergerError(f"{name} must hold strings; {bad[0]!r} is not one")
    return items
