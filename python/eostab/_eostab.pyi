"""Type stub of the compiled module eostab._eostab (docs/python.md).

tests/python/test_stub.py checks that every public name of the module is here
and every name here is in the module, with the same parameters.
"""

import os
from typing import Any, Callable, Dict, Iterator, List, Mapping, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

_PathLike = Union[str, os.PathLike]
_SetArg = Union[None, Mapping[str, Any], Sequence[str]]
_ShardArg = Union[None, str, Tuple[int, int]]
_ArrayLike = npt.ArrayLike
_FloatArray = npt.NDArray[np.float64]

class ScenarioError(ValueError):
    """A scenario (or a value in one) that is not valid, with the CLI's one-line message
    ``FILE:LINE:COL: KEY: what was expected (got VALUE)``.

    file: the file, ``--set KEY=VALUE`` or ``<dict>`` (None when no file is involved);
    line, column: the place in the file (None when there is none: dicts, --set, missing
    files); key: the key (None when the error is not about one key).
    """

    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]

class SweepError(ValueError):
    """A bad sweep file, a shard mismatch or an incomplete merge (the CLI's exit status 2).

    file, line, column, key: as ScenarioError's (None when unknown).
    """

    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]

class OutputError(OSError):
    """An output folder or file that cannot be written (the CLI's exit status 2).

    file, line, column, key: as ScenarioError's (None when unknown).
    """

    file: Optional[str]
    line: Optional[int]
    column: Optional[int]
    key: Optional[str]

def keys() -> List[Dict[str, Any]]:
    """Every scenario key of the key table (``eostab list --format json``): one dict per key
    with section, title, path, key, type, unit, default, required, range, min, max, choices,
    description, label, symbol, member, group, applies_when, scale and tune."""

def controller_types() -> List[str]:
    """The controller types of the registry, in its order."""

class Scenario:
    """A validated scenario: the same key table, validation and messages as the CLI.

    Make one with :func:`load`, :meth:`from_toml` or :meth:`from_dict`. Immutable:
    :meth:`with_set` returns a new one. Picklable (the text, source and overrides).
    """

    @staticmethod
    def from_toml(text: str, *, source: str = "<string>", set: _SetArg = None) -> "Scenario":
        """A scenario from TOML text; errors are located as SOURCE:LINE:COL."""
    @staticmethod
    def from_dict(d: Mapping[str, Any], *, set: _SetArg = None) -> "Scenario":
        """A scenario from a dict shaped like the TOML file (tables as dicts, ``[[controller]]``
        as a list of dicts). Errors name ``<dict>`` and the key, with the loader's message."""
    def to_dict(self) -> Dict[str, Any]:
        """The scenario as a dict, overrides written in; ``from_dict(to_dict())`` is the same scenario."""
    def to_toml(self) -> str:
        """The scenario as TOML with the overrides written in (comments are not kept)."""
    def with_set(self, set: _SetArg) -> "Scenario":
        """A new scenario with more overrides, applied and validated as ``--set`` does."""
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def source(self) -> str:
        """The file it was loaded from, ``<string>`` or ``<dict>``."""
    @property
    def overrides(self) -> List[str]:
        """The overrides applied, as ``KEY=VALUE`` strings."""
    @property
    def duration_s(self) -> float: ...
    @property
    def dt_s(self) -> float:
        """The integration step [s]."""
    @property
    def seed(self) -> int: ...
    @property
    def controllers(self) -> List[str]:
        """The controller names, in the file's order."""
    def __eq__(self, other: object) -> bool: ...

def load(path: _PathLike, *, set: _SetArg = None) -> Scenario:
    """Load and validate a scenario file, like ``eostab run PATH --set KEY=VALUE ...``.

    set: ``{"plant.inertia_kg_m2": 0.7}`` (values written as TOML) or
    ``["plant.inertia_kg_m2=0.7"]`` (as the CLI takes them). Raises ScenarioError.
    """

class Result:
    """One controller's run of a scenario.

    The trace columns are read-only float64 arrays that view the C++ trace (no copy),
    kept alive by the arrays themselves; ``t, theta = result`` unpacks time and angle.
    """

    @property
    def t_s(self) -> _FloatArray:
        """time [s] (view)"""
    @property
    def theta_rad(self) -> _FloatArray:
        """pitch angle θ [rad] (view)"""
    @property
    def theta_ref_rad(self) -> _FloatArray:
        """reference θd [rad] (view)"""
    @property
    def error_rad(self) -> _FloatArray:
        """tracking error e = θ - θd [rad] (view)"""
    @property
    def omega_rad_s(self) -> _FloatArray:
        """pitch rate ω [rad/s] (view)"""
    @property
    def u_V(self) -> _FloatArray:
        """applied command U [V] (view)"""
    @property
    def s_rad(self) -> _FloatArray:
        """sliding variable s [rad] (eq. 7; PID: the angle error; smc: c e + ė [rad/s]) (view)"""
    @property
    def d_rad_s2(self) -> _FloatArray:
        """true lumped disturbance D of eq. (2) [rad/s^2] (view)"""
    @property
    def d_hat_rad_s2(self) -> _FloatArray:
        """observer estimate D̂ [rad/s^2] (view)"""
    @property
    def gamma_rad_s2(self) -> _FloatArray:
        """time-varying switching gain γ [rad/s^2] (view)"""
    @property
    def columns(self) -> Tuple[str, ...]:
        """The column names, in the order of the CSV header of ``eostab run``."""
    def __getitem__(self, column: str) -> _FloatArray: ...
    def __iter__(self) -> Iterator[_FloatArray]: ...
    @property
    def controller(self) -> str:
        """The controller's name."""
    @property
    def type(self) -> str:
        """The controller's type (one of ``controller_types()``)."""
    @property
    def samples(self) -> int:
        """Logged samples (the length of every column)."""
    @property
    def metrics(self) -> Dict[str, Any]:
        """The metrics as ``eostab run`` writes them into metrics.json (same keys and values)."""
    @property
    def status(self) -> str:
        """``"ok"`` or ``"diverged"``."""
    @property
    def diverged(self) -> bool: ...
    @property
    def diverged_time_s(self) -> Optional[float]:
        """Time of the first bad state, None when the run is ok."""
    @property
    def message(self) -> str:
        """``controller X diverged at t = ... s: ...``, empty when ok."""
    @property
    def ticks(self) -> Optional[Dict[str, _FloatArray]]:
        """With ``simulate(..., ticks=True)``: every control tick (t_s, theta_rad, omega_rad_s,
        theta_ref_rad, omega_ref_rad_s, alpha_ref_rad_s2, u_V, s, gamma, d_hat, sigma) as
        float64 arrays (copies); otherwise None."""
    def to_csv(self) -> str:
        """The trace as the CSV text ``eostab run`` writes (<controller>.csv)."""
    def to_pandas(self) -> Any:
        """The trace as a pandas DataFrame (pandas copies; needs pandas)."""

class Run:
    """Every controller's run of one scenario, in the scenario's order:
    ``run[0]``, ``run["i-nftsmc"]``, ``for result in run``, ``len(run)``."""

    def __len__(self) -> int: ...
    def __getitem__(self, key: Union[int, str]) -> Result: ...
    def __iter__(self) -> Iterator[Result]: ...
    @property
    def scenario(self) -> Scenario: ...
    @property
    def controllers(self) -> List[str]: ...
    @property
    def diverged(self) -> bool:
        """Whether any controller diverged."""
    @property
    def metrics(self) -> Dict[str, Dict[str, Any]]:
        """{controller: metrics} as in metrics.json."""
    def to_dict(self) -> Dict[str, Any]:
        """The content of metrics.json (``eostab run``), also ``eostab compare --format json``."""
    def write(self, out: _PathLike) -> None:
        """Write OUT/metrics.json and OUT/<controller>.csv, the files of ``eostab run --out OUT``."""
    def to_pandas(self) -> Any:
        """The metrics table, one row per controller, as a pandas DataFrame."""

def simulate(scenario: Union[Scenario, _PathLike], *, jobs: int = 0, ticks: bool = False) -> Run:
    """Simulate every controller of the scenario on up to ``jobs`` threads (0 = one per core),
    the GIL released; Ctrl-C stops between simulations. The result does not depend on ``jobs``.
    ticks=True also records every control tick (Result.ticks)."""

def simulate_many(scenarios: Sequence[Union[Scenario, _PathLike]], *, jobs: int = 0) -> List[Run]:
    """Simulate many scenarios as one pool of simulations on ``jobs`` engine threads (GIL released);
    each Run is identical to ``simulate(scenario)`` alone."""

def read_trace(path: _PathLike, *, as_frame: bool = False) -> Tuple[Any, Dict[str, Any]]:
    """Read a trace CSV (``<controller>.csv`` of ``eostab run``, ``paper``, ``tune``) as
    ``(table, provenance)``.

    table: a numpy structured array, one float64 field per column (``t_s``, ``theta_rad``, ...,
    ``gamma_rad_s2``; a version-1 header's columns get these names), or with ``as_frame=True`` a
    pandas DataFrame whose ``attrs["provenance"]`` holds the block too. provenance: the ``#``
    lines as a dict (format, format_version, eostab_version, git_commit, git_dirty, scenario,
    scenario_hash, scenario_source, set). Raises ScenarioError as ``eostab metrics`` refuses the file.
    """

def compare(scenario: Union[Scenario, _PathLike], *, jobs: int = 0) -> Dict[str, Any]:
    """The output of ``eostab compare SCENARIO --format json`` as a dict."""

def metrics(
    t: _ArrayLike,
    y: _ArrayLike,
    reference: Union[float, _ArrayLike],
    *,
    u: Optional[_ArrayLike] = None,
    omega: Optional[_ArrayLike] = None,
    d: Optional[_ArrayLike] = None,
    d_hat: Optional[_ArrayLike] = None,
    step_response: Union[bool, str] = "auto",
    settling_band: float = 0.02,
    convergence_threshold_rad: float = 0.001,
    transient_s: float = 5.0,
    convention: str = "eostab",
    rise_limits: Tuple[float, float] = (0.1, 0.9),
    step_time_s: Optional[float] = None,
    initial_value: Optional[float] = None,
    final_value: Optional[float] = None,
    angle_unit: str = "rad",
) -> Dict[str, Any]:
    """The metrics of any recorded response with the conventions of ``eostab metrics``.

    convention ("eostab", "python-control" or "matlab"), rise_limits (LOW, HIGH), step_time_s,
    initial_value and final_value are ``eostab metrics``' --convention, --rise-limits,
    --step-time, --initial-value and --final-value; angle_unit ("rad", "mrad", "deg") is the unit
    of y, reference, initial_value and final_value (the metrics are in rad).
    t [s] strictly increasing, y the angle, reference a number or an array;
    u [V], omega [rad/s], d and d_hat [rad/s^2] are optional (the metrics that need them are then
    None). step_response:
    "auto" (step metrics when the reference is a single step), True or False. Arrays of
    different lengths, non-finite values or t not increasing raise ValueError naming the
    argument and the sample. Returns the dict of ``eostab metrics --format json``.
    """

class Sweep:
    """A validated sweep file (docs/sweeps.md). Picklable (by its path)."""

    def __init__(self, path: _PathLike) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def scenario(self) -> str:
        """The base scenario's path."""
    @property
    def mode(self) -> str:
        """``"grid"`` or ``"monte-carlo"``."""
    @property
    def runs(self) -> int: ...
    @property
    def seed(self) -> int: ...
    @property
    def hash(self) -> str:
        """The hash of the sweep and scenario texts that resume and merge check."""
    @property
    def controllers(self) -> List[str]: ...
    @property
    def vary(self) -> List[str]:
        """The varied keys."""
    def shard_range(self, shard: _ShardArg) -> Tuple[int, int]:
        """Runs [begin, end) of shard "I/N" or (I, N)."""
    def manifest(self, shard: _ShardArg = None) -> Dict[str, Any]:
        """The sweep.json of a shard (or of the whole sweep)."""
    def record(self, index: int) -> Dict[str, Any]:
        """Simulate run ``index`` and return its results.jsonl record."""

def sweep(
    sweep: Union[Sweep, _PathLike],
    *,
    out: Optional[_PathLike] = None,
    jobs: int = 0,
    shard: _ShardArg = None,
    resume: bool = False,
    figures: bool = False,
    callback: Optional[Callable[[Dict[str, Any]], Optional[bool]]] = None,
) -> Dict[str, Any]:
    """Run a sweep as ``eostab sweep`` does, on ``jobs`` engine threads with the GIL released.

    out: the ``--out`` folder (None: a temporary folder, removed afterwards). callback(record)
    is called with each run's results.jsonl record, in run order, as it is written; returning
    False stops the sweep (then ``resume=True`` continues it). Ctrl-C stops it the same way and
    raises KeyboardInterrupt. Returns {out_dir, begin, end, resumed, computed, seconds, stopped,
    summary}.
    """

def merge(dirs: Sequence[_PathLike], out: _PathLike, *, figures: bool = False) -> Dict[str, Any]:
    """Join shard folders into OUT as ``eostab merge`` does; returns summary.json's content."""

class ControllerStatus:
    """What the controller reported after its last step (core::Status)."""

    @property
    def u_V(self) -> float:
        """command after the output limit [V]"""
    @property
    def s(self) -> float:
        """sliding variable (PID: angle error)"""
    @property
    def gamma(self) -> float:
        """time-varying switching gain γ [rad/s^2]"""
    @property
    def d_hat(self) -> float:
        """observer estimate D̂ [rad/s^2]"""
    @property
    def sigma(self) -> float:
        """σ(D̂) of eq. (10), 0 or 1"""

class Controller:
    """The controller core (core::Controller<double>), the code the simulator runs, stepped
    from Python for a loop closed around your own plant. step() does not allocate."""

    def __init__(
        self,
        type: str,
        params: Optional[Mapping[str, Any]] = None,
        model: Union[None, Scenario, Mapping[str, Any]] = None,
        *,
        name: Optional[str] = None,
    ) -> None:
        """type: one of ``controller_types()`` but "replay"; params: keys of a [[controller]]
        table (``eostab list``); model: [plant] keys, {"a_per_s": a, "b_rad_s2_per_V": b}, or a
        Scenario (its nominal plant); None: the [plant] defaults. Raises ScenarioError."""
    @staticmethod
    def from_scenario(scenario: Union[Scenario, _PathLike], name: str) -> "Controller":
        """The controller ``name`` of a scenario, exactly as the simulator builds it."""
    def step(
        self,
        theta_rad: float,
        omega_rad_s: float,
        theta_ref_rad: float,
        omega_ref_rad_s: float = 0.0,
        alpha_ref_rad_s2: float = 0.0,
        *,
        dt_s: float,
    ) -> float:
        """One control tick: measured angle and rate, the reference and its derivatives, the time
        since the last call [s]; returns the command u [V]."""
    def reset(self) -> None:
        """Back to the initial state; the parameters stay."""
    @property
    def status(self) -> ControllerStatus: ...
    @property
    def type(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def a_per_s(self) -> float:
        """the nominal model's a [1/s]"""
    @property
    def b_rad_s2_per_V(self) -> float:
        """the nominal model's b [rad/s^2 per V]"""

def paper(
    scenario_dir: Optional[_PathLike] = None,
    *,
    out: Optional[_PathLike] = None,
    set: _SetArg = None,
    jobs: int = 0,
    figures: bool = False,
) -> Dict[str, Any]:
    """The paper's reproduction as ``eostab paper`` runs it: {claims: [{claim, section, scenario,
    unit, paper, ours, difference, holds, reason, basis}], held, total, any_diverged, runs, report_markdown,
    out_dir}. out: keep the files there (None: a temporary folder, removed)."""
