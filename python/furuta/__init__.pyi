"""Type stubs of the `furuta` package: every call with its units (SI throughout: time [s],
torque [N·m], voltage [V], current [A], angles [rad] with θ1 = 0 upright and the rest at ±π)."""

from os import PathLike
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, "PathLike[str]"]
_Array = npt.ArrayLike
_Column = Union[str, int]

class PoorFit(ValueError):
    """A fit whose numbers mean nothing (the model explains too little of the logs, or the
    estimate fails a plausibility check). The message is the command line's status line."""

    fit: "Fit"
    """The fit, whose status, notes and report say why."""

class Rig:
    """A rig as a parameter file holds it: the model's parameters [SI], the drive, the encoders'
    lines (cpr0, cpr1) and the logger's delays [samples]."""

    def __init__(self, **values: Union[float, int, str]) -> None:
        """A rig of a parameter file's keys: I0 [kg·m²], L0 [m], m1 [kg], l1 [m], J1 [kg·m²],
        g [m/s²], b0 [N·m·s/rad], fc0 [N·m], b1 [N·m·s/rad], fc1 [N·m], eps [rad/s], cpr0, cpr1
        [lines], drive ("torque", "voltage", "current") with km [N·m/A], Rm [Ω], Lm [H], wc
        [rad/s], i_max [A], v_max [V]; Table I for the others. Raises ValueError naming the key."""
    @staticmethod
    def table1() -> "Rig":
        """Table I of the paper with the torque drive."""
    @staticmethod
    def from_toml(path: _Path) -> "Rig":
        """Reads a parameter file (`--params FILE`). Raises FileNotFoundError, or ValueError
        naming the line and column."""
    @staticmethod
    def from_toml_str(text: str) -> "Rig":
        """Reads a parameter file's text."""
    @staticmethod
    def units() -> Dict[str, str]:
        """Each parameter's unit in the FMI spelling (`kg.m2`, `N.m.s/rad`, …)."""
    def to_toml(self) -> str:
        """The parameter file's text."""
    def write(self, path: _Path) -> None:
        """Writes the parameter file."""
    @property
    def drive(self) -> Literal["torque", "voltage", "current"]:
        """The drive whose command is the model's input."""
    @property
    def cpr(self) -> Tuple[Optional[int], Optional[int]]:
        """Encoder lines per revolution (arm, pendulum), None where the file gives none."""
    @property
    def values(self) -> Dict[str, float]:
        """The model's parameters and the drive's, name → value [SI]."""
    def __getitem__(self, name: str) -> float:
        """A parameter's value [SI]; KeyError for a name the rig does not have."""

class Log:
    """A rig log in SI units; a log with gaps in time holds its pieces."""

    def __init__(
        self,
        t: Any = None,
        source: str = "arrays",
        *,
        tau: Optional[_Array] = None,
        voltage: Optional[_Array] = None,
        current_command: Optional[_Array] = None,
        current: Optional[_Array] = None,
        theta0: Optional[_Array] = None,
        theta1: Optional[_Array] = None,
        **format: Any,
    ) -> None:
        """A log of arrays: time t [s], the input held on [t_k, t_k+1) (tau [N·m], or voltage
        [V] or current_command [A] with an optional logged current [A]), θ0 and θ1 [rad]; or of
        a pandas DataFrame, dict or structured array (FMPy's result) read by column name (`t` or
        `time`, `tau`, …; `tau_column=` … rename them). `format` takes the options of `furuta
        identify` (see `Log.read`). Raises ValueError naming the channel and sample."""
    @staticmethod
    def read(
        path: _Path,
        *,
        time_column: _Column = "t",
        tau_column: _Column = "tau",
        voltage_column: Optional[_Column] = None,
        current_column: Optional[_Column] = None,
        theta0_column: _Column = "theta0",
        theta1_column: _Column = "theta1",
        time_scale: float = 1.0,
        tau_scale: float = 1.0,
        voltage_scale: float = 1.0,
        current_scale: float = 1.0,
        sample_period: Optional[float] = None,
        no_header: bool = False,
        delimiter: Optional[str] = None,
        tau_acts: Literal["after", "before"] = "after",
        lines0: Optional[int] = None,
        lines1: Optional[int] = None,
        counts0: Optional[int] = None,
        counts1: Optional[int] = None,
        degrees: bool = False,
        reverse_theta0: bool = False,
        reverse_theta1: bool = False,
        theta1_zero_hanging: bool = False,
        arm_locked: bool = False,
        jitter: float = 0.02,
        start: Optional[float] = None,
        stop: Optional[float] = None,
        mat: Optional[str] = None,
    ) -> "Log":
        """Reads a CSV log, or a MAT-file (`*.mat`, or any file with `mat="t=time,tau=u(1,:),…"`),
        with `furuta identify`'s format options: seconds per time unit `time_scale` [s], N·m per
        torque unit `tau_scale`, `sample_period` [s] for a log without time, raw encoder counts
        (`lines0`: ×4 counts of an N-line encoder, `counts0`: counts per revolution), the window
        `start`/`stop` [s], the relative `jitter` tolerance [1]. Raises FileNotFoundError, or
        ValueError naming the file, line and column."""
    @property
    def pieces(self) -> List["Log"]:
        """The pieces between gaps in time."""
    @property
    def notes(self) -> List[str]:
        """What the reader did that changes the data (angles unwrapped, gaps split, …)."""
    @property
    def source(self) -> str:
        """The file, or the `source` given."""
    @property
    def drive(self) -> Literal["torque", "voltage", "current"]:
        """The drive whose input `u` is."""
    @property
    def dt(self) -> float:
        """Sample period h [s]."""
    @property
    def t(self) -> npt.NDArray[np.float64]:
        """Sample times [s]. This and the other arrays of a log are read-only views of its own
        storage (no copy); `np.array(log.t)` is a copy to change."""
    @property
    def u(self) -> npt.NDArray[np.float64]:
        """The input held on [t_k, t_k+1): τ [N·m], voltage [V] or current command [A]."""
    @property
    def current(self) -> Optional[npt.NDArray[np.float64]]:
        """The logged motor current [A], or None."""
    @property
    def theta0(self) -> npt.NDArray[np.float64]:
        """Arm angle θ0 [rad]."""
    @property
    def theta1(self) -> npt.NDArray[np.float64]:
        """Pendulum angle θ1 [rad], 0 upright."""
    def to_csv(self, path: _Path) -> None:
        """Writes the log as CSV (`t,tau,theta0,theta1`)."""
    def __len__(self) -> int: ...

class Estimate(TypedDict):
    value: Optional[float]
    """The estimate [the unit's], None where the fit gives none."""
    stderr: Optional[float]
    """Its standard error [the unit's]."""
    fitted: bool
    """Whether the fit estimated it (False: known or fixed)."""
    unit: str
    """The unit, FMI spelling."""

class Fit:
    """A fit as `furuta identify` reports it."""

    @property
    def status(self) -> Literal["converged", "iteration_limit", "not_identifiable", "poor_fit"]: ...
    @property
    def status_line(self) -> str:
        """The status in words, as the command line prints it."""
    @property
    def parameters(self) -> Dict[str, Estimate]:
        """Parameter name → value, stderr, fitted, unit."""
    @property
    def correlation(self) -> npt.NDArray[np.float64]:
        """The fitted parameters' correlation matrix [1], rows and columns `correlation_names`."""
    @property
    def correlation_names(self) -> List[str]: ...
    @property
    def noise(self) -> Optional[Dict[str, float]]:
        """process_torque_std [N·m per sample], theta0 and theta1 residual RMS [rad]."""
    @property
    def delays(self) -> Dict[str, Union[int, bool]]:
        """tau [samples] (and tau_estimated) of torque logs; input, current [samples] (and
        estimated) of drive logs."""
    @property
    def notes(self) -> List[str]: ...
    def to_dict(self) -> Dict[str, Any]:
        """The report as `furuta identify --json` writes it."""
    def to_json(self) -> str:
        """The JSON report's text, byte for byte the command line's."""
    def table(self) -> str:
        """The result table as the command line prints it."""
    def to_toml(self) -> str:
        """The parameter file of the fit (`--params-out`)."""
    def rig(self) -> Rig:
        """The fit as a Rig."""
    def write_params(self, path: _Path) -> None:
        """Writes the parameter file; ValueError for a fit that determines no parameter."""

def identify(
    logs: Union[Log, Sequence[Log]],
    params: Optional[Union[Rig, _Path]] = None,
    known: Optional[Dict[str, float]] = None,
    fix: Optional[Union[str, Sequence[str]]] = None,
    free: Optional[Union[str, Sequence[str]]] = None,
    method: Literal["ls", "consistent", "oe"] = "oe",
    *,
    tau_delay: Optional[int] = None,
    horizons: Optional[Sequence[float]] = None,
    process_noise: Optional[float] = None,
    max_iterations: int = 100,
    theta1_offset: Optional[Union[str, float]] = None,
    terms: Optional[Sequence[Literal["spring", "bias", "stribeck"]]] = None,
) -> Fit:
    """Fits the rig's parameters to the logs, as `furuta identify`: `params` the rig's file
    (known values, drive, encoders, delays), `known` name → value [SI] held, `fix`/`free`
    parameter names, `tau_delay` [samples] (−1 to 3; default estimated), `horizons` [s],
    `process_noise` [N·m], `theta1_offset` "auto", "none" or [rad], `terms` the optional model
    terms to fit too (as `--terms`: k0 [N·m/rad], tau_bias [N·m], fs0, fs1 [N·m] and vs0, vs1
    [rad/s]). The GIL is released and
    Ctrl-C raises KeyboardInterrupt. Raises PoorFit (carrying the fit) for a poor fit,
    ValueError for bad settings or logs."""

class _Trajectory(TypedDict, total=False):
    t: npt.NDArray[np.float64]
    u: npt.NDArray[np.float64]
    theta0: npt.NDArray[np.float64]
    omega0: npt.NDArray[np.float64]
    theta1: npt.NDArray[np.float64]
    omega1: npt.NDArray[np.float64]
    current: npt.NDArray[np.float64]

def simulate(
    rig: Union[Rig, Fit, _Path],
    t: _Array,
    u: _Array,
    x0: Optional[Sequence[float]] = None,
    tolerance: float = 1e-8,
) -> _Trajectory:
    """Simulates the rig with `u` (τ [N·m], or the drive's V or A) held on [t_k, t_k+1) over the
    uniform grid `t` [s] from 0, from x0 = (θ0 [rad], θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]),
    hanging at rest by default: arrays t [s], u, theta0, theta1 [rad], omega0, omega1 [rad/s]
    (and current [A] for a drive with a current state)."""

def synth(
    rig: Optional[Union[Rig, Fit, _Path]] = None,
    duration: float = 10.0,
    excitation: Literal["multisine", "pulse", "pulse-train", "chirp", "none"] = "multisine",
    amplitude: float = 0.05,
    width: float = 0.2,
    period: float = 2.0,
    f_min: float = 0.2,
    f_max: float = 4.0,
    rate: float = 1000.0,
    lines0: Optional[int] = None,
    lines1: Optional[int] = None,
    torque_noise: float = 1e-3,
    seed: int = 1,
    current: bool = False,
    current_noise: float = 3e-3,
    input_delay: int = 0,
    current_delay: int = 0,
) -> Log:
    """A synthetic log as `furuta synth` writes it: `duration` [s] at `rate` [Hz], the
    excitation's `amplitude` [N·m, or a drive rig's V or A] (RMS for the multisine), `width` and
    `period` [s], band `f_min`..`f_max` [Hz], encoders of `lines0`, `lines1` lines (0: exact;
    default the rig's or 500 and 1024), `torque_noise` σ [N·m]; a drive rig's log with its motor
    current (`current=True`, noise σ `current_noise` [A]) and the logger's delays `input_delay`,
    `current_delay` [samples]."""

def validate(logs: Union[Log, Sequence[Log]], rig: Union[Rig, Fit, _Path]) -> Dict[str, Any]:
    """How well the rig's parameters predict the logs (`furuta validate --json`'s report)."""

class _Linearization(TypedDict):
    A: npt.NDArray[np.float64]
    B: npt.NDArray[np.float64]
    C: npt.NDArray[np.float64]
    D: npt.NDArray[np.float64]
    x: npt.NDArray[np.float64]

def linearize(
    rig: Optional[Union[Rig, Fit, _Path]] = None,
    at: Union[Literal["upright", "hanging"], Sequence[float], None] = None,
    u: float = 0.0,
    coulomb_slope: bool = False,
) -> _Linearization:
    """ẋ ≈ A δx + B δu, y ≈ C δx + D δu at the state `at` (upright by default; or θ0 [rad],
    θ̇0 [rad/s], θ1 [rad], θ̇1 [rad/s]) and input `u` [N·m, V or A], as `furuta linearize`."""

class _Design(TypedDict):
    t: npt.NDArray[np.float64]
    u: npt.NDArray[np.float64]
    report: Dict[str, Any]
    table: str

def design(
    rig: Optional[Union[Rig, Fit, _Path]] = None,
    duration: float = 20.0,
    rate: float = 1000.0,
    max_torque: Optional[float] = None,
    max_command: Optional[float] = None,
    max_arm_speed: float = 20.0,
    arm_range: Tuple[float, float] = (-3.0, 3.0),
    keep_hanging: bool = False,
    target: str = "b1,fc1",
    criterion: Literal["d", "a"] = "d",
    signal: Literal["multisine", "steps"] = "multisine",
    hold: float = 0.05,
    f_min: float = 0.2,
    f_max: float = 4.0,
    count: int = 20,
    torque_noise: Optional[float] = None,
    evaluations: int = 150,
    seed: int = 1,
) -> _Design:
    """The input that identifies `target` best within the limits (`furuta design`): `duration`
    [s] at `rate` [Hz], |u| ≤ max_torque [N·m] (default 0.1) or max_command [V or A],
    |θ̇0| ≤ max_arm_speed [rad/s], θ0 within arm_range [rad], `hold` [s] of steps, band
    f_min..f_max [Hz]: the table t [s], u, and the report with the predicted relative errors."""

def fmu(
    path: _Path,
    rig: Optional[Union[Rig, Fit, _Path]] = None,
    fmi_version: Literal[2, 3] = 2,
    library: Optional[_Path] = None,
) -> _Path:
    """Packs the FMU library the package carries into an FMI 2.0 or 3.0 Co-Simulation and
    Model Exchange FMU with the rig's values as its defaults (Table I without one)."""
