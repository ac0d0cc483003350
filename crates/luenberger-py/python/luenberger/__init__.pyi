from os import PathLike
from typing import Iterator, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Matrix = npt.NDArray[np.float64]
Vector = npt.NDArray[np.float64]
ComplexVector = npt.NDArray[np.complex128]

__version__: str
__all__: list[str]

class LuenbergerError(ValueError): ...

class StateSpace:
    """A continuous (``dt is None``) or discrete linear model; unpacks as ``(A, B, C, D)``."""
    def __init__(
        self,
        A: ArrayLike,
        B: ArrayLike,
        C: Optional[ArrayLike] = ...,
        D: Optional[ArrayLike] = ...,
        dt: Optional[float] = ...,
    ) -> None: ...
    @property
    def A(self) -> Matrix: ...
    @property
    def B(self) -> Matrix: ...
    @property
    def C(self) -> Matrix: ...
    @property
    def D(self) -> Matrix: ...
    @property
    def dt(self) -> Optional[float]:
        """Sample time in seconds; ``None`` for a continuous model."""
    def isdtime(self) -> bool: ...
    def __iter__(self) -> Iterator[Matrix]: ...
    def __len__(self) -> int: ...
    def __getitem__(self, index: int) -> Matrix: ...

class PlacementResult:
    """A pole placement: the gain and what it achieved. Converts to ``gain`` where numpy wants an array."""

    gain: Matrix
    """``K`` (``u = -K x``), ``L`` (predictor observer) or ``M`` (current observer)."""
    gain_matrix: Matrix
    """scipy's name for ``gain``."""
    requested_poles: ComplexVector
    """The poles asked for, in the order given."""
    achieved_poles: ComplexVector
    """Eigenvalues of the closed loop (error dynamics), matched pairwise to ``requested_poles``."""
    computed_poles: ComplexVector
    """scipy's name for ``achieved_poles``."""
    max_relative_pole_error: float
    """Largest ``|achieved - requested| / max(1, |requested|)`` (coefficient error for coinciding poles)."""
    eigenvector_condition: float
    """kappa_2 of the closed-loop eigenvector matrix X (1 is ideal)."""
    gain_norm: float
    """Frobenius norm of the gain."""
    iterations: int
    """Iterations of an iterative method (0 for direct methods)."""
    method: str
    """The method used: ``"robust"``, ``"schur"`` or ``"ackermann"``."""
    status: str
    """``"converged"``, ``"iteration_limit"``, ``"inaccurate"``, ``"defective"``, ``"ill_conditioned"``, ``"marginal"`` or ``"unstable_poles"``."""
    warnings: list[str]
    """Human-readable warnings (the status names the most serious one)."""
    dt: Optional[float]
    """Sample time of the model designed on; ``None`` for continuous time."""
    form: Optional[str]
    """``"predictor"`` or ``"current"`` for an observer gain; ``None`` for state feedback."""
    def __array__(self, dtype: Optional[npt.DTypeLike] = ..., copy: Optional[bool] = ...) -> Matrix: ...

class ReducedObserverResult:
    """A reduced-order observer ``z+ = F z + H y + J u``, ``x2_hat = z + G y``."""

    gain: Matrix
    """``G`` ((n - p) x p)."""
    G: Matrix
    """The same matrix as ``gain``."""
    F: Matrix
    """Error dynamics ``A22 - G A12``."""
    H: Matrix
    """Measurement matrix of the form."""
    J: Matrix
    """Input matrix of the form."""
    requested_poles: ComplexVector
    achieved_poles: ComplexVector
    """Eigenvalues of ``F``, matched pairwise to ``requested_poles``."""
    max_relative_pole_error: float
    eigenvector_condition: float
    gain_norm: float
    iterations: int
    method: str
    status: str
    """As :attr:`PlacementResult.status`."""
    warnings: list[str]
    dt: Optional[float]

class RankReport:
    """Rank of the Kalman matrix ``obsv(A, C)`` or ``ctrb(A, B)``."""

    rank: int
    required: int
    """The number of states."""
    tolerance: float
    singular_values: Vector
    sigma_min: float
    condition: float
    full_rank: bool

class ModeReport:
    """The PBH test at one eigenvalue of ``A``."""

    eigenvalue: complex
    sigma_min: float
    """Smallest singular value of ``[lambda I - A; C]`` (``[A - lambda I, B]``)."""
    tolerance: float
    verdict: str
    """``"retained"`` or ``"lost"`` (unobservable / uncontrollable mode)."""
    stable: bool
    stability_distance: float
    """``-Re lambda`` (continuous) or ``1 - |lambda|`` (discrete); positive when stable."""

class ObservabilityReport:
    """Observability and detectability of ``(A, C)``."""

    observable: bool
    detectable: bool
    status: str
    """``"observable"``, ``"detectable"`` (only detectable) or ``"undetectable"``."""
    states: int
    dt: Optional[float]
    matrix_rank: RankReport
    modes: list[ModeReport]
    staircase_order: int
    """Dimension of the observable part."""
    hidden_modes: ComplexVector
    """Eigenvalues of the unobservable part."""
    offending_modes: ComplexVector
    """Hidden modes that are not stable with the margin (they make the pair undetectable)."""
    stability_margin: float
    stability_tolerance: float
    min_mode_sigma: float
    """Smallest PBH singular value: how close the pair is to losing observability."""
    confidence: str
    """How far to trust the verdict: ``"clear"``, ``"ill_conditioned"`` or ``"ambiguous"`` (the rank tests disagree)."""
    warnings: list[str]

class ControllabilityReport:
    """Controllability and stabilizability of ``(A, B)``."""

    controllable: bool
    stabilizable: bool
    status: str
    """``"controllable"``, ``"stabilizable"`` (only stabilizable) or ``"unstabilizable"``."""
    states: int
    dt: Optional[float]
    matrix_rank: RankReport
    modes: list[ModeReport]
    staircase_order: int
    """Dimension of the controllable part."""
    hidden_modes: ComplexVector
    """Eigenvalues of the uncontrollable part."""
    offending_modes: ComplexVector
    """Hidden modes that are not stable with the margin (they make the pair unstabilizable)."""
    stability_margin: float
    stability_tolerance: float
    min_mode_sigma: float
    confidence: str
    """How far to trust the verdict: ``"clear"``, ``"ill_conditioned"`` or ``"ambiguous"`` (the rank tests disagree)."""
    warnings: list[str]

class JointFriction:
    """Friction of a modelled joint, from the URDF ``<dynamics>``."""

    joint: str
    viscous: float
    coulomb: float

class LockedJoint:
    """A joint held fixed by the linearization."""

    joint: str
    position: float

class Linearization:
    """A linearized robot (continuous, deviation coordinates around the operating point)."""

    A: Matrix
    B: Matrix
    C: Matrix
    D: Matrix
    x0: Vector
    u0: Vector
    y0: Vector
    drift: Vector
    """Affine term at the point (zero at an equilibrium)."""
    qdd0: Vector
    equilibrium: bool
    drift_norm_inf: float
    tau0_source: str
    """``"gravity_compensation"`` or ``"given"``."""
    damping: str
    """``"viscous"`` or ``"rigid_body"``."""
    coordinates: list[str]
    measured: list[str]
    friction: list[JointFriction]
    locked: list[LockedJoint]

_System = Union[StateSpace, Linearization]

@overload
def joint_model(d: ArrayLike, b: ArrayLike, *, state_order: str = ...) -> StateSpace:
    """The independent-joint model ``q_i'' = -d_i q_i' + b_i tau_i``, every position measured."""
    ...

def second_order_model(M0: ArrayLike, D0: ArrayLike, K0: Optional[ArrayLike] = ..., *,
                       measured: Optional[Sequence[int]] = ...) -> StateSpace:
    """``M0 q'' + D0 q' + K0 q = tau`` with state ``[q; q']``; ``C`` selects the measured positions."""
    ...

def c2d(
    A: ArrayLike,
    B: ArrayLike,
    C: Optional[ArrayLike] = ...,
    D: Optional[ArrayLike] = ...,
    dt: Optional[float] = ...,
    method: str = ...,
    prewarp: Optional[float] = ...,
) -> StateSpace: ...
@overload
def c2d(A: _System, B: Optional[float] = ..., *, dt: Optional[float] = ..., method: str = ...,
        prewarp: Optional[float] = ...) -> StateSpace: ...
def ctrb(A: ArrayLike, B: ArrayLike) -> Matrix: ...
def obsv(A: ArrayLike, C: ArrayLike) -> Matrix: ...
@overload
def observability(
    A: ArrayLike,
    C: ArrayLike,
    dt: Optional[float] = ...,
    *,
    rank_tol: Optional[float] = ...,
    pbh_tol: Optional[float] = ...,
    staircase_tol: Optional[float] = ...,
    margin: float = ...,
) -> ObservabilityReport: ...
@overload
def observability(
    A: _System,
    *,
    dt: Optional[float] = ...,
    rank_tol: Optional[float] = ...,
    pbh_tol: Optional[float] = ...,
    staircase_tol: Optional[float] = ...,
    margin: float = ...,
) -> ObservabilityReport: ...
@overload
def controllability(
    A: ArrayLike,
    B: ArrayLike,
    dt: Optional[float] = ...,
    *,
    rank_tol: Optional[float] = ...,
    pbh_tol: Optional[float] = ...,
    staircase_tol: Optional[float] = ...,
    margin: float = ...,
) -> ControllabilityReport: ...
@overload
def controllability(
    A: _System,
    *,
    dt: Optional[float] = ...,
    rank_tol: Optional[float] = ...,
    pbh_tol: Optional[float] = ...,
    staircase_tol: Optional[float] = ...,
    margin: float = ...,
) -> ControllabilityReport: ...
@overload
def place(
    A: ArrayLike,
    B: ArrayLike,
    poles: ArrayLike,
    method: str = ...,
    *,
    maxiter: Optional[int] = ...,
    rtol: Optional[float] = ...,
    alpha: Optional[float] = ...,
    dt: Optional[float] = ...,
) -> PlacementResult: ...
@overload
def place(
    A: _System,
    B: ArrayLike,
    *,
    method: str = ...,
    maxiter: Optional[int] = ...,
    rtol: Optional[float] = ...,
    alpha: Optional[float] = ...,
    dt: Optional[float] = ...,
) -> PlacementResult: ...
@overload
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
@overload
def observer_gain(
    A: _System,
    C: ArrayLike,
    *,
    form: str = ...,
    dt: Optional[float] = ...,
    method: str = ...,
    maxiter: Optional[int] = ...,
    rtol: Optional[float] = ...,
) -> PlacementResult: ...
@overload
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
) -> ReducedObserverResult: ...
@overload
def reduced_observer_gain(
    A: _System,
    B: ArrayLike,
    *,
    dt: Optional[float] = ...,
    method: str = ...,
    maxiter: Optional[int] = ...,
    rtol: Optional[float] = ...,
) -> ReducedObserverResult: ...
def faster_poles(poles: ArrayLike, factor: float, dt: Optional[float] = ...) -> ComplexVector: ...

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
        kernel: str = ...,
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
    lock: Optional[Union[dict[str, float], Sequence[Tuple[str, float]]]] = ...,
    measured: Optional[Sequence[str]] = ...,
    mimic: str = ...,
    gravity: Optional[ArrayLike] = ...,
    damping: str = ...,
) -> Linearization: ...

# Riccati equations, LQR and Kalman gains (issue #14): python-control's argument order and returns.
class KalmanResult:
    """Steady-state Kalman design; discrete designs hold both forms."""
    predictor_gain: Matrix
    filter_gain: Optional[Matrix]
    a_priori: Matrix
    a_posteriori: Optional[Matrix]
    poles: ComplexVector
    dt: Optional[float]
    discrete: bool
    residual: float
    condition: float
    status: str
    warnings: list[str]

def dare(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, S: Optional[ArrayLike] = ...
) -> Tuple[Matrix, ComplexVector, Matrix]: ...
def care(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: Optional[ArrayLike] = ..., S: Optional[ArrayLike] = ...
) -> Tuple[Matrix, ComplexVector, Matrix]: ...
@overload
def lqr(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = ...
) -> Tuple[Matrix, Matrix, ComplexVector]: ...
@overload
def lqr(sys: StateSpace, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = ...) -> Tuple[Matrix, Matrix, ComplexVector]: ...
@overload
def dlqr(
    A: ArrayLike, B: ArrayLike, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = ...
) -> Tuple[Matrix, Matrix, ComplexVector]: ...
@overload
def dlqr(sys: StateSpace, Q: ArrayLike, R: ArrayLike, N: Optional[ArrayLike] = ...) -> Tuple[Matrix, Matrix, ComplexVector]: ...
@overload
def lqe(
    A: ArrayLike, G: ArrayLike, C: ArrayLike, QN: ArrayLike, RN: ArrayLike, NN: Optional[ArrayLike] = ...
) -> Tuple[Matrix, Matrix, ComplexVector]: ...
@overload
def lqe(sys: StateSpace, QN: ArrayLike, RN: ArrayLike, NN: Optional[ArrayLike] = ...) -> Tuple[Matrix, Matrix, ComplexVector]: ...
@overload
def dlqe(
    A: ArrayLike, G: ArrayLike, C: ArrayLike, QN: ArrayLike, RN: ArrayLike, NN: Optional[ArrayLike] = ...
) -> Tuple[Matrix, Matrix, ComplexVector]: ...
@overload
def dlqe(sys: StateSpace, QN: ArrayLike, RN: ArrayLike, NN: Optional[ArrayLike] = ...) -> Tuple[Matrix, Matrix, ComplexVector]: ...
@overload
def kalman(
    A: ArrayLike, G: ArrayLike, C: ArrayLike, QN: ArrayLike, RN: ArrayLike, *, dt: Optional[float] = ...
) -> KalmanResult: ...
@overload
def kalman(sys: StateSpace, QN: ArrayLike, RN: ArrayLike, *, dt: Optional[float] = ...) -> KalmanResult: ...
class SimulationResult:
    """Trajectories (one row per period), metrics and status of :func:`simulate`."""

    times: Vector
    states: Matrix
    estimates: Matrix
    measurements: Matrix
    inputs: Matrix
    fd_velocity: Matrix
    filtered_velocity: Matrix
    error_norms: Vector
    gain: Matrix
    dt: float
    steps_run: int
    status: str
    """``"completed"`` or ``"diverged"``."""
    diverged_step: Optional[int]
    diverged_norm: Optional[float]
    metrics: dict
    warnings: list[str]

def simulate(
    sys: StateSpace,
    poles: ArrayLike,
    x0: ArrayLike,
    steps: int,
    *,
    form: str = ...,
    method: str = ...,
    plant: Optional[StateSpace] = ...,
    xhat0: Optional[ArrayLike] = ...,
    u: Optional[ArrayLike] = ...,
    counts_per_revolution: Optional[float] = ...,
    noise_std: float = ...,
    seed: int = ...,
    delay: int = ...,
) -> SimulationResult: ...
