"""The Python side of the result types of the compiled module (docs/python.md#results).

:func:`install` adds to the classes of ``eostab._eostab`` what needs an
optional package: ``to_dataframe()`` (pandas) on the tabular results and
``Identification.to_lti()`` (scipy). Each imports its package when called, so
``import eostab`` needs neither; a missing one raises ImportError saying what
to install.
"""

import sys
from typing import Any, Dict, List

import numpy as np


def _require(name: str, what: str) -> Any:
    import importlib

    try:
        return importlib.import_module(name)
    except ImportError as e:
        package = {"pandas": "pandas", "scipy.signal": "scipy", "matplotlib.pyplot": "matplotlib"}[name]
        raise ImportError(
            f"{what} needs {package}, which this interpreter ({sys.executable}) cannot import: install it with "
            f"`{sys.executable} -m pip install {package}` (Debian's python3: `apt-get install python3-{package}`)"
        ) from e


def _frame(columns: Dict[str, Any], what: str) -> Any:
    pd = _require("pandas", what)
    return pd.DataFrame(columns)


# ---- FrequencyResponse / FrequencySweep -------------------------------------------


def _frf_columns(r: Any) -> Dict[str, Any]:
    return {
        "frequency_hz": r.frequency_hz,
        "requested_hz": r.requested_hz,
        "gain_db": r.gain_db,
        "phase_deg": r.phase_deg,
        "coherence": r.coherence,
        "thd": r.thd,
        "response": r.response,
        "status": r.status,
    }


def _frf_to_dataframe(self: Any) -> Any:
    """The points as a DataFrame: frequency_hz, requested_hz, gain_db, phase_deg, coherence, thd,
    response (complex) and status, one row per requested frequency (the columns of <controller>.frf.csv
    and more)."""
    return _frame(_frf_columns(self), "FrequencyResponse.to_dataframe()")


def _sweep_to_dataframe(self: Any) -> Any:
    """Every response's points in one DataFrame, with the columns controller and amplitude first."""
    pd = _require("pandas", "FrequencySweep.to_dataframe()")
    frames = []
    for r in self.responses:
        cols = _frf_columns(r)
        n = len(cols["frequency_hz"])
        frames.append(pd.DataFrame({"controller": [r.controller] * n, "amplitude": np.full(n, r.amplitude), **cols}))
    return pd.concat(frames, ignore_index=True)


# ---- Identification ----------------------------------------------------------------


def _ident_to_dataframe(self: Any) -> Any:
    """The estimates as a DataFrame indexed by key: value, std (Newey-West), std_white, unit, at_bound
    (the table `eostab identify` prints)."""
    pd = _require("pandas", "Identification.to_dataframe()")
    keys = list(self.parameters)
    at_bound = set(self.at_bound)
    return pd.DataFrame(
        {
            "value": [self.parameters[k] for k in keys],
            "std": [self.std[k] for k in keys],
            "std_white": [self.std_white[k] for k in keys],
            "unit": [self.units[k] for k in keys],
            "at_bound": [k in at_bound for k in keys],
        },
        index=pd.Index(keys, name="key"),
    )


def _ident_to_lti(self: Any, output: str = "rate") -> Any:
    """The identified plant as a scipy.signal.lti transfer function, from the command u [V]:

    - output="rate":  G(s) = Omega(s)/U(s) = b / (s - a)       [rad/s per V]
    - output="angle": G(s) = Theta(s)/U(s) = b / (s (s - a))   [rad per V]

    with a = a_per_s and b = b_rad_s2_per_V: the linear part of w' = a w + b u(t - delay) - f(w) + d0.
    The friction f, the offset d0 and the input delay (a factor exp(-s delay_s), not rational:
    ``self.delay_s``) are not in it. Its pole is a, its DC gain (rate) -b/a.
    """
    signal = _require("scipy.signal", "Identification.to_lti()")
    a, b = self.a_per_s, self.b_rad_s2_per_V
    if output == "rate":
        return signal.lti([b], [1.0, -a])
    if output == "angle":
        return signal.lti([b], [1.0, -a, 0.0])
    raise ValueError(f"output: expected \"rate\" or \"angle\" (got {output!r})")


def _logfit_to_dataframe(self: Any) -> Any:
    """The log's fit as a DataFrame: t_s, then the measured and simulated channels it has, and part
    ("estimation" or "validation")."""
    cols: Dict[str, Any] = {"t_s": self.t_s}
    for name in ("measured_rate_rad_s", "simulated_rate_rad_s", "measured_angle_rad", "simulated_angle_rad"):
        v = getattr(self, name)
        if len(v):
            cols[name] = v
    n = len(self.t_s)
    cols["part"] = np.where(np.arange(n) < self.split, "estimation", "validation")
    return _frame(cols, "LogFit.to_dataframe()")


def _excitation_to_dataframe(self: Any) -> Any:
    """t_s, u_V: the rows of the CSV `eostab excite` writes."""
    return _frame({"t_s": self.t_s, "u_V": self.u_V}, "Excitation.to_dataframe()")


# ---- margins, jitter, tune, robustness ------------------------------------------------


def _rows_frame(rows: List[Dict[str, Any]], index: str, what: str) -> Any:
    pd = _require("pandas", what)
    return pd.DataFrame(rows).set_index(index)


def _margins_to_dataframe(self: Any) -> Any:
    """One row per controller: gain_margin_factor, delay_at_limit_cycle_s, GM/PM, ... (None -> NaN)."""
    return _rows_frame([{"controller": c, **self[c]} for c in self.controllers], "controller",
                       "Margins.to_dataframe()")


def _jitter_to_dataframe(self: Any) -> Any:
    """One row per controller: diverged, rms_urad, peak_urad, mean_urad, variance_share_below_first_bin."""
    keys = ("diverged", "rms_urad", "peak_urad", "mean_urad", "variance_share_below_first_bin")
    return _rows_frame([{"controller": c, **{k: self[c][k] for k in keys}} for c in self.controllers], "controller",
                       "Jitter.to_dataframe()")


def _tune_to_dataframe(self: Any) -> Any:
    """The history: one row per candidate evaluated, objective (NaN when not scored) and feasible."""
    return _frame({"objective": self.history_objective, "feasible": self.history_feasible},
                  "TuneResult.to_dataframe()")


def _robustness_to_dataframe(self: Any) -> Any:
    """The delay search, one row per controller (the observer rows: ``pandas.DataFrame(r.observer_error)``)."""
    return _rows_frame(self.delays, "controller", "Robustness.to_dataframe()")


def _pareto_to_dataframe(self: Any) -> Any:
    """One row per front point: controller, type, effort, metric, bound, objective, effort_value,
    feasible (the leading columns of pareto.csv)."""
    pd = _require("pandas", "ParetoResult.to_dataframe()")
    frames = []
    for f in self.fronts:
        n = len(f["bound"])
        frames.append(pd.DataFrame({"controller": [f["controller"]] * n, "type": [f["type"]] * n,
                                    "effort": [f["effort"]] * n, "metric": [f["metric"]] * n, "bound": f["bound"],
                                    "objective": f["objective"], "effort_value": f["effort_value"],
                                    "feasible": f["feasible"]}))
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()


def _method(cls: Any, name: str, fn: Any) -> None:
    """fn as cls.name, named so (help(), and Python's own TypeError: "Identification.to_lti() got an
    unexpected keyword argument 'x'")."""
    qualname = f"{cls.__name__}.{name}"
    code = fn.__code__.replace(co_name=name)
    if hasattr(code, "co_qualname"):  # Python 3.11: the name TypeError's messages use
        code = code.replace(co_qualname=qualname)
    fn.__code__ = code
    fn.__name__ = name
    fn.__qualname__ = qualname
    setattr(cls, name, fn)


def install(module: Any) -> None:
    """Adds the methods above to the module's classes."""
    _method(module.FrequencyResponse, "to_dataframe", _frf_to_dataframe)
    _method(module.FrequencySweep, "to_dataframe", _sweep_to_dataframe)
    _method(module.Identification, "to_dataframe", _ident_to_dataframe)
    _method(module.Identification, "to_lti", _ident_to_lti)
    _method(module.LogFit, "to_dataframe", _logfit_to_dataframe)
    _method(module.Excitation, "to_dataframe", _excitation_to_dataframe)
    _method(module.Margins, "to_dataframe", _margins_to_dataframe)
    _method(module.Jitter, "to_dataframe", _jitter_to_dataframe)
    _method(module.TuneResult, "to_dataframe", _tune_to_dataframe)
    _method(module.Robustness, "to_dataframe", _robustness_to_dataframe)
    _method(module.ParetoResult, "to_dataframe", _pareto_to_dataframe)
