"""eostab: line-of-sight stabilization control of airborne electro-optical gimbals.

The Python interface over the same C++ engine as the ``eostab`` command line
(docs/python.md)::

    import eostab
    sc = eostab.load("scenarios/step.toml", set={"plant.inertia_kg_m2": 0.7})
    run = eostab.simulate(sc)
    r = run["i-nftsmc"]
    r.metrics["settling_time_s"], r.t_s, r.theta_rad     # numpy views of the trace

``eostab.dask`` runs sweeps on a Dask cluster, ``eostab.plot`` draws the CLI's figures
with matplotlib (both imported on demand).
"""

import sys as _sys

try:
    import numpy as _numpy  # noqa: F401  (every result array is a numpy array)
except ImportError as _e:
    raise ImportError(
        f"eostab requires numpy, which this interpreter ({_sys.executable}) cannot import: install it with "
        f"`{_sys.executable} -m pip install numpy` (Debian's python3: `apt-get install python3-numpy`)"
    ) from _e

import queue as _queue
import threading as _threading
from typing import Any as _Any, Dict as _Dict, Iterator as _Iterator, Optional as _Optional
from typing import Tuple as _Tuple, Union as _Union

from . import _eostab, _pythonic, _results

# Python's own TypeError for a wrong keyword or argument, on every function and method.
_pythonic.install(_eostab)
# to_dataframe() (pandas) and Identification.to_lti() (scipy), importing their package when called.
_results.install(_eostab)

from ._eostab import (  # noqa: E402
    Controller,
    ControllerStatus,
    Excitation,
    FrequencyResponse,
    FrequencySweep,
    Identification,
    Jitter,
    LogFit,
    Margins,
    OutputError,
    ParetoResult,
    Result,
    Robustness,
    Run,
    Scenario,
    ScenarioError,
    Sweep,
    SweepError,
    Theory,
    TuneResult,
    compare,
    controller_style,
    controller_types,
    excite,
    freq,
    identify,
    jitter,
    keys,
    load,
    margins,
    merge,
    metrics,
    paper,
    pareto,
    read_trace,
    robustness,
    simulate,
    simulate_many,
    sweep,
    theory,
    tune,
    __version__,
)

__all__ = [
    "Controller",
    "ControllerStatus",
    "Excitation",
    "FrequencyResponse",
    "FrequencySweep",
    "Identification",
    "Jitter",
    "LogFit",
    "Margins",
    "OutputError",
    "ParetoResult",
    "Result",
    "Robustness",
    "Run",
    "Scenario",
    "ScenarioError",
    "Sweep",
    "SweepError",
    "Theory",
    "TuneResult",
    "compare",
    "controller_style",
    "controller_types",
    "excite",
    "freq",
    "identify",
    "iter_sweep",
    "jitter",
    "keys",
    "load",
    "margins",
    "merge",
    "metrics",
    "paper",
    "pareto",
    "read_trace",
    "robustness",
    "simulate",
    "simulate_many",
    "sweep",
    "theory",
    "tune",
    "__version__",
]

_DONE = object()


def __getattr__(name: str) -> _Any:
    # eostab.dask on first use: `import eostab` itself needs no Dask.
    if name in ("dask", "plot"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'eostab' has no attribute {name!r}")


def iter_sweep(
    sweep_file: _Union[str, "Sweep"],
    *,
    out: _Optional[str] = None,
    jobs: int = 0,
    shard: _Union[None, str, _Tuple[int, int]] = None,
    resume: bool = False,
    figures: bool = False,
    buffer: int = 64,
) -> _Iterator[_Dict[str, _Any]]:
    """The run records of a sweep, in run order, as the engine writes them.

    The sweep runs on ``jobs`` engine threads (the GIL released) while the
    caller consumes the records; at most ``buffer`` records wait, so a slow
    consumer slows the sweep instead of filling memory. Leaving the loop early
    (``break``, an exception, Ctrl-C) stops the sweep: runs in flight finish,
    and with ``out`` the folder holds the complete leading runs (continue it
    with ``resume=True``). Arguments as in :func:`sweep`.
    """
    if buffer < 1:
        raise ValueError(f"buffer: expected a positive number of records (got {buffer})")
    records: "_queue.Queue[_Any]" = _queue.Queue(maxsize=buffer)
    stop = _threading.Event()

    def deliver(record: _Dict[str, _Any]) -> bool:
        while not stop.is_set():
            try:
                records.put(record, timeout=0.1)
                return True
            except _queue.Full:
                continue
        return False

    def work() -> None:
        try:
            sweep(sweep_file, out=out, jobs=jobs, shard=shard, resume=resume, figures=figures, callback=deliver)
            item: _Any = _DONE
        except BaseException as e:  # handed to the consumer, raised there
            item = e
        while not stop.is_set():
            try:
                records.put(item, timeout=0.1)
                return
            except _queue.Full:
                continue

    worker = _threading.Thread(target=work, name="eostab-sweep", daemon=True)
    worker.start()
    try:
        while True:
            item = records.get()
            if item is _DONE:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        stop.set()
        worker.join()
