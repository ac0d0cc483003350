"""Reports returned by luenberger: read-only objects with attribute access.

They come from the Rust core as JSON (its serde form). Complex numbers, serialized there as
``[re, im]`` pairs, become Python ``complex`` for the fields listed in ``_COMPLEX``; lists of
them become complex numpy arrays.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

# Fields whose values are complex numbers (or lists of them) in the Rust reports.
_COMPLEX = {
    "eigenvalue",
    "hidden_modes",
    "offending_modes",
    "requested",
    "achieved",
    "requested_poles",
    "achieved_poles",
    "controller_poles",
    "observer_poles",
    "augmented_poles",
    "expected_poles",
    "pole",
    "mode",
}


def _convert(key: str, value: Any) -> Any:
    if key in _COMPLEX:
        if isinstance(value, list) and value and isinstance(value[0], list):
            return np.array([complex(re, im) for re, im in value])
        if isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value):
            return complex(value[0], value[1])
        if isinstance(value, list) and not value:
            return np.array([], dtype=complex)
    if isinstance(value, dict):
        return Report(value)
    if isinstance(value, list) and value and isinstance(value[0], dict):
        return [Report(v) for v in value]
    return value


class Report:
    """A read-only record; fields are attributes, ``as_dict()`` gives plain Python data."""

    __slots__ = ("_fields", "_raw")

    def __init__(self, raw: dict):
        object.__setattr__(self, "_raw", raw)
        object.__setattr__(self, "_fields", {k: _convert(k, v) for k, v in raw.items()})

    @classmethod
    def from_json(cls, text: str) -> "Report":
        return cls(json.loads(text))

    def __getattr__(self, name: str) -> Any:
        try:
            return self._fields[name]
        except KeyError:
            raise AttributeError(f"report has no field {name!r}; fields: {', '.join(self._fields)}") from None

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("reports are read-only")

    def __getitem__(self, name: str) -> Any:
        return self._fields[name]

    def __contains__(self, name: str) -> bool:
        return name in self._fields

    def __dir__(self):
        return list(self._fields)

    def keys(self):
        return self._fields.keys()

    def as_dict(self) -> dict:
        """The report as plain JSON-compatible data (complex numbers as ``[re, im]``)."""
        return json.loads(json.dumps(self._raw))

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={_short(v)}" for k, v in self._fields.items())
        return f"Report({inner})"


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 60 else text[:57] + "..."


class PlacementResult(Report):
    """Result of :func:`luenberger.place` / :func:`luenberger.observer_gain`.

    ``gain`` is the gain matrix (``K`` for ``u = -K x``; ``L`` or ``M`` for observers);
    ``achieved_poles`` are the eigenvalues of the closed loop (error dynamics), matched pairwise
    to ``requested_poles``; the other fields are the placement report: ``max_relative_pole_error``,
    ``eigenvector_condition`` (kappa_2 of the eigenvector matrix X), ``gain_norm``, ``iterations``,
    ``method`` (the method actually used) and ``warnings``.
    """

    __slots__ = ()

    def __init__(self, gain: np.ndarray, report_json: str, **extra: np.ndarray):
        super().__init__(json.loads(report_json))
        self._fields.update(extra)
        self._fields["gain"] = gain
        self._fields["gain_matrix"] = gain  # scipy's name
        self._fields["achieved_poles"] = self._fields["achieved"]
        self._fields["requested_poles"] = self._fields["requested"]
        self._fields["computed_poles"] = self._fields["achieved"]  # scipy's name
