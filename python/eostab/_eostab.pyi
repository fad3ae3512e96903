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
_ComplexArray = npt.NDArray[np.complex128]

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

# ---- identify, excite, freq, margins, jitter, tune, theory, robustness (docs/python.md#cli-parity) ----

class Excitation:
    """The result of eostab.excite: the command t_s, u_V to play on the axis."""

    @property
    def t_s(self) -> _FloatArray: ...
    @property
    def u_V(self) -> _FloatArray: ...
    @property
    def period_s(self) -> float: ...
    @property
    def periods(self) -> int: ...
    @property
    def band_lo_hz(self) -> float: ...
    @property
    def band_hi_hz(self) -> float: ...
    @property
    def prbs_order(self) -> int: ...
    @property
    def hold_samples(self) -> int: ...
    @property
    def crest_factor(self) -> float: ...
    @property
    def rms_V(self) -> float: ...
    def to_csv(self) -> str: ...
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""

class FrequencyResponse:
    """One controller's stepped-sine response at one amplitude (a row of frf.json). The arrays
    are per point, in the order of the requested frequencies; `response` is the complex
    first-harmonic ratio output/input (|response| = 10**(gain_db/20), angle = phase_deg)."""

    @property
    def controller(self) -> str: ...
    @property
    def amplitude(self) -> float: ...
    @property
    def input(self) -> str: ...
    @property
    def output(self) -> str: ...
    @property
    def frequency_hz(self) -> _FloatArray: ...
    @property
    def requested_hz(self) -> _FloatArray: ...
    @property
    def gain_db(self) -> _FloatArray: ...
    @property
    def phase_deg(self) -> _FloatArray: ...
    @property
    def coherence(self) -> _FloatArray: ...
    @property
    def thd(self) -> _FloatArray: ...
    @property
    def response(self) -> _ComplexArray: ...
    @property
    def input_phasor(self) -> _ComplexArray: ...
    @property
    def output_phasor(self) -> _ComplexArray: ...
    @property
    def status(self) -> List[str]: ...
    @property
    def isolation_response(self) -> _ComplexArray: ...
    @property
    def isolation_hz(self) -> _FloatArray: ...
    @property
    def figures(self) -> Dict[str, Any]: ...
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""

class FrequencySweep:
    """The result of eostab.freq: one FrequencyResponse per controller and amplitude."""

    @property
    def responses(self) -> List[FrequencyResponse]: ...
    @property
    def controllers(self) -> List[str]: ...
    @property
    def input(self) -> str: ...
    @property
    def output(self) -> str: ...
    @property
    def frequencies_hz(self) -> _FloatArray: ...
    def __getitem__(self, controller: str) -> FrequencyResponse: ...
    def __len__(self) -> int: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""

class Identification:
    """The result of eostab.identify: the axis model w' = a w + b u(t - delay) - f(w) + d0
    (docs/identify.md). parameters/std map each estimated key (a_per_s, b_rad_s2_per_V,
    coulomb_rad_s2, ..., delay_s) to its value and Newey-West standard error."""

    @property
    def parameters(self) -> Dict[str, Any]: ...
    @property
    def std(self) -> Dict[str, Any]: ...
    @property
    def std_white(self) -> Dict[str, Any]: ...
    @property
    def units(self) -> Dict[str, Any]: ...
    @property
    def at_bound(self) -> List[str]: ...
    @property
    def a_per_s(self) -> float: ...
    @property
    def b_rad_s2_per_V(self) -> float: ...
    @property
    def delay_s(self) -> float: ...
    @property
    def fitted(self) -> str: ...
    @property
    def noise_rate_rad_s(self) -> float: ...
    @property
    def noise_angle_rad(self) -> float: ...
    @property
    def estimation_rate_pct(self) -> float: ...
    @property
    def validation_rate_pct(self) -> float: ...
    @property
    def estimation_angle_pct(self) -> float: ...
    @property
    def validation_angle_pct(self) -> float: ...
    @property
    def iterations(self) -> int: ...
    @property
    def residuals(self) -> int: ...
    @property
    def condition_number(self) -> float: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def correlation(self) -> List[List[float]]: ...
    @property
    def logs(self) -> List[LogFit]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_toml(self) -> str: ...
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""
    def to_lti(self, output: str = "rate") -> Any:
        """scipy.signal.lti of b/(s - a) (output="rate") or b/(s (s - a)) ("angle")."""

class Jitter:
    """The result of eostab.jitter (jitter.json as typed fields)."""

    @property
    def window_s(self) -> float: ...
    @property
    def controllers(self) -> List[str]: ...
    def __getitem__(self, controller: str) -> Dict[str, Any]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def table(self) -> str: ...
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""

class LogFit:
    """The fit of one log of an identification: measured and simulated channels."""

    @property
    def source(self) -> str: ...
    @property
    def validation_only(self) -> bool: ...
    @property
    def sample_period_s(self) -> float: ...
    @property
    def split(self) -> int: ...
    @property
    def t_s(self) -> _FloatArray: ...
    @property
    def measured_rate_rad_s(self) -> _FloatArray: ...
    @property
    def simulated_rate_rad_s(self) -> _FloatArray: ...
    @property
    def measured_angle_rad(self) -> _FloatArray: ...
    @property
    def simulated_angle_rad(self) -> _FloatArray: ...
    @property
    def estimation_rate_pct(self) -> float: ...
    @property
    def validation_rate_pct(self) -> float: ...
    @property
    def estimation_angle_pct(self) -> float: ...
    @property
    def validation_angle_pct(self) -> float: ...
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""

class Margins:
    """The result of eostab.margins (margins.json as typed fields)."""

    @property
    def controllers(self) -> List[str]: ...
    def __getitem__(self, controller: str) -> Dict[str, Any]: ...
    def loop(self, controller: str) -> _ComplexArray: ...
    def loop_frequency_hz(self, controller: str) -> _FloatArray: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def table(self) -> str: ...
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""

class Robustness:
    """The result of eostab.robustness."""

    @property
    def delays(self) -> object: ...
    @property
    def observer_error(self) -> object: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""

class Theory:
    """The result of eostab.theory (theory.json as a dict, the tables as text)."""

    @property
    def violations(self) -> int: ...
    @property
    def controllers(self) -> List[str]: ...
    @property
    def skipped(self) -> List[str]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def table(self) -> str: ...
    def markdown(self) -> str: ...

class TuneResult:
    """The result of eostab.tune (tune.json as typed fields)."""

    @property
    def status(self) -> str: ...
    @property
    def stop(self) -> str: ...
    @property
    def controller(self) -> str: ...
    @property
    def best(self) -> Dict[str, Any]: ...
    @property
    def original(self) -> Dict[str, Any]: ...
    @property
    def best_objective(self) -> float: ...
    @property
    def original_objective(self) -> float: ...
    @property
    def best_constraints(self) -> _FloatArray: ...
    @property
    def best_overrides(self) -> List[str]: ...
    @property
    def verified(self) -> bool: ...
    @property
    def evaluations(self) -> int: ...
    @property
    def seconds(self) -> float: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def history_objective(self) -> _FloatArray: ...
    @property
    def history_feasible(self) -> List[bool]: ...
    def to_toml(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def summary(self) -> str: ...
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""

def excite(
    *,
    signal: str = 'prbs',
    amplitude_V: float = 0.5,
    mean_V: float = 0.0,
    band_hz: Tuple[float, float] = (0.1,
    20.0),
    duration_s: float = 60.0,
    sample_rate_hz: float = 1000.0,
    periods: int = 1,
    lines: int = 0,
    seed: int = 0,
    limit_V: float = 0.0,
) -> Excitation:
    """An excitation command (PRBS or multisine) as `eostab excite` writes it (--amplitude -> amplitude_V,
    --band LOW:HIGH -> band_hz=(LOW, HIGH), ...). Returns an Excitation (t_s, u_V arrays, to_csv())."""

def freq(
    scenario: Union[_PathLike, Scenario],
    *,
    input: str = 'reference',
    output: str = 'angle',
    from_hz: float = 0.1,
    to_hz: float = 50.0,
    points: int = 30,
    frequencies_hz: Optional[_ArrayLike] = None,
    amplitudes: Union[float, _ArrayLike] = 0.01,
    isolation_hz: Union[float, _ArrayLike] = [1.0, 5.0, 10.0, 20.0],
    controllers: Union[None,
    str,
    Sequence[str]] = None,
    settle_min_s: float = 3.0,
    settle_periods: int = 2,
    measure_periods: int = 4,
    measure_min_s: float = 1.0,
    settle_tolerance: float = 0.01,
    max_settle_doublings: int = 2,
    harmonics: int = 10,
    keep_scenario_inputs: bool = False,
    set: _SetArg = None,
    jobs: int = 0,
    out: Optional[_PathLike] = None,
    figures: bool = False,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> FrequencySweep:
    """Stepped-sine frequency response of every controller, as `eostab freq` (docs/freq.md): one
    simulation per frequency (and amplitude) on the scenario's real loop. The options are the
    command's (--from-hz -> from_hz, --amplitude -> amplitudes, --controller -> controllers, ...);
    out writes the command's files (frf.json, <controller>.frf.csv, with figures=True the Bode
    figure). The GIL is released; progress({done, total, elapsed_s}) is called about every 0.1 s;
    Ctrl-C (or a progress callback raising) stops the sweep with KeyboardInterrupt."""

def identify(
    logs: Union[_PathLike,
    Sequence[_PathLike]],
    *,
    validate: Union[None,
    _PathLike,
    Sequence[_PathLike]] = None,
    time_column: Optional[str] = None,
    command_column: Optional[str] = None,
    rate_column: Optional[str] = None,
    angle_column: Optional[str] = None,
    time_unit: Optional[str] = None,
    command_unit: Optional[str] = None,
    rate_unit: Optional[str] = None,
    angle_unit: Optional[str] = None,
    friction: str = 'coulomb',
    friction_smoothing_rad_s: float = 0.001,
    offset: bool = False,
    delay: bool = False,
    delay_max_s: float = 0.05,
    estimation_fraction: Optional[float] = None,
    fit: str = 'auto',
    inertia_kg_m2: Optional[float] = None,
    max_iterations: int = 200,
    substeps: int = 0,
    max_jitter: float = 0.01,
    delay_search: str = 'profile',
    saturation_V: Optional[float] = None,
    saturation_detect: bool = True,
    log_format: Optional[_PathLike] = None,
    delimiter: Optional[str] = None,
    decimal: Optional[str] = None,
    where: Union[None,
    str,
    Sequence[str]] = None,
    join: Union[None,
    _PathLike,
    Sequence[_PathLike]] = None,
    join_time: Optional[str] = None,
    resample_hz: Optional[float] = None,
    command_scale_V_per_unit: Optional[float] = None,
    command_offset_V: Optional[float] = None,
    quaternion: Optional[Sequence[str]] = None,
    axis: Optional[str] = None,
    out: Optional[_PathLike] = None,
    figures: bool = False,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> Identification:
    """Identify the axis model from recorded logs (a path or a list), as `eostab identify`: the options
    are its flags (--rate COL -> rate_column, --inertia -> inertia_kg_m2, --no-saturation-detect ->
    saturation_detect=False, --angle none -> angle_column="", the log reader's --log-format ...
    --axis alike). out writes identification.json and identified.toml (figures=True: the fit figures).
    Returns an Identification; to_lti() gives the identified plant for scipy.signal. The GIL is
    released; progress({elapsed_s}) about every 0.1 s; Ctrl-C (or a progress callback raising) stops
    the fit before its next solver run with KeyboardInterrupt."""

def jitter(
    scenario: Union[_PathLike, Scenario],
    *,
    window_s: float = 0.0,
    segment: int = 0,
    segment_s: float = 0.0,
    controllers: Union[None,
    str,
    Sequence[str]] = None,
    set: _SetArg = None,
    jobs: int = 0,
    out: Optional[_PathLike] = None,
    figures: bool = False,
) -> Jitter:
    """Line-of-sight jitter of every controller (RMS, PSD, cumulative RMS), as `eostab jitter`."""

def margins(
    scenario: Union[_PathLike, Scenario],
    *,
    controllers: Union[None,
    str,
    Sequence[str]] = None,
    probe_step_rad: float = 0.01,
    probe_duration_s: float = 12.0,
    sustain_ratio: float = 0.9,
    floor_fraction: float = 0.001,
    max_gain: float = 1000.0,
    gain_tolerance: float = 0.001,
    max_delay_s: float = 1.0,
    loop: bool = True,
    loop_from_hz: float = 0.1,
    loop_to_hz: float = 0.0,
    loop_points: int = 40,
    injection_V: float = 1.0,
    coherence_threshold: float = 0.95,
    amplitude_delays_s: Union[None, float, _ArrayLike] = None,
    set: _SetArg = None,
    jobs: int = 0,
    out: Optional[_PathLike] = None,
    figures: bool = False,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> Margins:
    """Gain margin, delay at the limit cycle and the loop's GM/PM of every controller, as `eostab margins`
    (--no-loop -> loop=False, --max-gain -> max_gain, ...). out writes margins.json and the loop CSVs.
    The GIL is released; progress({elapsed_s}) about every 0.1 s; Ctrl-C (or a progress callback
    raising) stops the search before its next probe run with KeyboardInterrupt."""

def robustness(
    scenario: Union[_PathLike, Scenario],
    *,
    delay_max_s: float = 0.05,
    error_bound_rad: float = 0.1,
    rate_filter_hz: float = 10.0,
    gyro_noise_density_rad_s_rtHz: float = 0.0001,
    noise_control_period_s: float = 0.001,
    set: _SetArg = None,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> Robustness:
    """Delay at divergence and the observer's error with a rate filter, as `eostab robustness`
    (--delay-max -> delay_max_s, --gyro-noise -> gyro_noise_density_rad_s_rtHz, ...). The GIL is
    released; progress({elapsed_s}) about every 0.1 s; Ctrl-C raises KeyboardInterrupt when the
    bisection returns (it has no stop hook)."""

def theory(
    scenario: Union[_PathLike, Scenario],
    *,
    errors_rad: Optional[_ArrayLike] = None,
    max_duration_s: float = 120.0,
    set: _SetArg = None,
    jobs: int = 0,
    out: Optional[_PathLike] = None,
) -> Theory:
    """The finite-time bounds of the surface-(7) controllers against simulation, as `eostab theory`
    (--errors -> errors_rad, a sequence; --max-duration -> max_duration_s)."""

def tune(
    scenario: Union[_PathLike, Scenario],
    *,
    params: Union[str,
    Sequence[str],
    Mapping[str,
    Optional[Tuple[Any, ...]]]],
    objective: str,
    constraints: Union[None,
    str,
    Sequence[str]] = None,
    controller: str = '',
    robust: Optional[_PathLike] = None,
    robust_runs: int = 0,
    robust_statistic: str = 'p95',
    seed: int = 1,
    evaluations: int = 300,
    time_limit_s: float = 0.0,
    starts: int = 4,
    global_method: str = 'isres',
    local_method: str = 'cobyla',
    global_fraction: float = 0.6,
    set: _SetArg = None,
    jobs: int = 0,
    out: Optional[_PathLike] = None,
    figures: bool = False,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> TuneResult:
    """Tune one controller's parameters as `eostab tune` (docs/tune.md): params are --param texts
    ("F=0:10", "k=0.1:10:log", "F") or a dict {KEY: (LOW, HIGH[, "log"]) or None}; --constraint ->
    constraints, --global/--local -> global_method/local_method, --robust SWEEP -> robust. out writes
    the command's files. The GIL is released; progress({evaluations, budget, elapsed_s, best_objective,
    best_violation}) about every 0.1 s; Ctrl-C (or a progress callback raising) stops the search with
    KeyboardInterrupt. No feasible candidate raises ValueError with the command's message."""

class ParetoResult:
    """The result of eostab.pareto (pareto.json as typed fields)."""

    @property
    def objective(self) -> str: ...
    @property
    def added_laws(self) -> List[str]: ...
    @property
    def fronts(self) -> List[Dict[str, Any]]:
        """One dict per front: controller, type, effort (peak, rms, chattering, joint), metric,
        and per point bound, objective and effort_value (NaN where not feasible), feasible."""
    @property
    def evaluations(self) -> int: ...
    def to_dict(self) -> Dict[str, Any]:
        """pareto.json of `eostab pareto` as a dict (the same builder)."""
    def to_csv(self) -> str:
        """pareto.csv of `eostab pareto`: one row per front point."""
    def markdown(self) -> str:
        """pareto.md (what `eostab pareto` prints)."""
    def to_dataframe(self) -> Any:
        """A pandas DataFrame (pandas imported when called)."""

def pareto(
    scenario: Union[_PathLike, Scenario],
    *,
    objective: str = '',
    peak_V: Optional[_ArrayLike] = None,
    rms_V: Optional[_ArrayLike] = None,
    chattering_V_s: Optional[_ArrayLike] = None,
    joint: Optional[Sequence[Union[str, Tuple[float, float, float]]]] = None,
    controllers: Union[None, str, Sequence[str]] = None,
    params: Union[None, str, Sequence[str], Mapping[str, Union[str, Sequence[str]]]] = None,
    add_laws: Union[None, str, Sequence[str]] = None,
    seed: int = 1,
    evaluations: int = 200,
    starts: int = 2,
    set: _SetArg = None,
    jobs: int = 0,
    out: Optional[_PathLike] = None,
    figures: bool = False,
    progress: Optional[Callable[[Dict[str, Any]], Any]] = None,
) -> ParetoResult:
    """Bounded-effort fronts as `eostab pareto` (docs/pareto.md): --peak/--rms/--chattering LIST ->
    peak_V/rms_V/chattering_V_s (sequences), --joint P:R:T -> joint=[(P, R, T), ...], --param
    NAME.KEY=... -> params (texts, or {NAME: [KEY=LOW:HIGH, ...]}), --add-law -> add_laws (a list; []
    adds none). The GIL is released; progress({elapsed_s}) about every 0.1 s; Ctrl-C (or a progress
    callback raising) stops it with KeyboardInterrupt (the engine's cancel hook)."""

def controller_style(name: str) -> Dict[str, Any]:
    """The colour ("#rrggbb") and gnuplot dash (1 solid, 2 dashed, 3 dotted, 4 dash-dot, 5 dash-dot-dot)
    of a controller name in every figure of the CLI (include/eostab/io/style.hpp); "reference" is
    the reference's."""
