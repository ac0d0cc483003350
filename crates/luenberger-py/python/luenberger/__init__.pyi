from os import PathLike
from typing import Any, Iterable, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Matrix = npt.NDArray[np.float64]

__version__: str

class LuenbergerError(ValueError): ...

class Report:
    def __getattr__(self, name: str) -> Any: ...
    def __getitem__(self, name: str) -> Any: ...
    def __contains__(self, name: str) -> bool: ...
    def keys(self) -> Iterable[str]: ...
    def as_dict(self) -> dict: ...

class PlacementResult(Report):
    gain: Matrix
    gain_matrix: Matrix
    achieved_poles: npt.NDArray[np.complex128]
    computed_poles: npt.NDArray[np.complex128]
    requested_poles: npt.NDArray[np.complex128]
    max_relative_pole_error: float
    eigenvector_condition: float
    gain_norm: float
    iterations: int
    method: str
    warnings: list[str]

def c2d(
    A: ArrayLike,
    B: ArrayLike,
    C: Optional[ArrayLike] = ...,
    D: Optional[ArrayLike] = ...,
    ts: Optional[float] = ...,
    method: str = ...,
    prewarp: Optional[float] = ...,
) -> Tuple[Matrix, Matrix, Matrix, Matrix]: ...
def ctrb(A: ArrayLike, B: ArrayLike) -> Matrix: ...
def obsv(A: ArrayLike, C: ArrayLike) -> Matrix: ...
def observability(
    A: ArrayLike,
    C: ArrayLike,
    dt: Optional[float] = ...,
    *,
    rank_tol: Optional[float] = ...,
    pbh_tol: Optional[float] = ...,
    staircase_tol: Optional[float] = ...,
    margin: float = ...,
) -> Report: ...
def controllability(
    A: ArrayLike,
    B: ArrayLike,
    dt: Optional[float] = ...,
    *,
    rank_tol: Optional[float] = ...,
    pbh_tol: Optional[float] = ...,
    staircase_tol: Optional[float] = ...,
    margin: float = ...,
) -> Report: ...
def place(
    A: ArrayLike,
    B: ArrayLike,
    poles: ArrayLike,
    method: str = ...,
    *,
    maxiter: Optional[int] = ...,
    rtol: Optional[float] = ...,
    alpha: Optional[float] = ...,
    dtime: bool = ...,
) -> PlacementResult: ...
def observer_gain(
    A: ArrayLike,
    C: ArrayLike,
    poles: ArrayLike,
    form: str = ...,
    dt: Optional[float] = ...,
    method: str = ...,
    *,
    maxiter: Optional[int] = ...,
    rtol: Optional[float] = ...,
) -> PlacementResult: ...

def reduced_observer_gain(
    A: ArrayLike,
    B: ArrayLike,
    C: ArrayLike,
    poles: ArrayLike,
    dt: Optional[float] = ...,
    method: str = ...,
    *,
    maxiter: Optional[int] = ...,
    rtol: Optional[float] = ...,
) -> PlacementResult: ...

def faster_poles(poles: ArrayLike, factor: float, dt: Optional[float] = ...) -> np.ndarray: ...

class Observer:
    form: str
    def __init__(
        self,
        A: ArrayLike,
        B: ArrayLike,
        C: ArrayLike,
        L: ArrayLike,
        D: Optional[ArrayLike] = ...,
        form: str = ...,
        x0: Optional[ArrayLike] = ...,
        u0: Optional[ArrayLike] = ...,
        y0: Optional[ArrayLike] = ...,
    ) -> None: ...
    def update(self, y: ArrayLike, u: ArrayLike) -> None: ...
    def correct(self, y: ArrayLike) -> None: ...
    def predict(self, u: ArrayLike) -> None: ...
    def estimate(self) -> npt.NDArray[np.float64]: ...
    def reset(self, xhat0: ArrayLike) -> None: ...
    def run(self, ys: ArrayLike, us: ArrayLike) -> Matrix: ...

def linearize_urdf(
    path: Union[str, PathLike],
    q0: ArrayLike,
    qd0: Optional[ArrayLike] = ...,
    tau0: Optional[ArrayLike] = ...,
    *,
    joints: Optional[Sequence[str]] = ...,
    lock: Optional[Union[dict, Sequence[Tuple[str, float]]]] = ...,
    measured: Optional[Sequence[str]] = ...,
    mimic: str = ...,
    gravity: Optional[ArrayLike] = ...,
    damping: str = ...,
) -> Report: ...
