"""The module behaves as Python code does: Python's own argument errors, located exceptions,
messages that name Python arguments, a clean namespace (docs/python.md#errors)."""

import inspect
import json
import subprocess
import sys

import pytest

import eostab
import eostab._eostab as ext
from conftest import DATA, SCENARIOS, run_cli

STEP = SCENARIOS / "step.toml"
SWEEP = DATA / "mini-sweep.toml"


def type_error(call):
    with pytest.raises(TypeError) as ei:
        call()
    return str(ei.value)


# ---- Python's argument errors -----------------------------------------------------------


def test_an_unknown_keyword_is_pythons_type_error():
    assert type_error(lambda: eostab.simulate(STEP, x=1)) == "simulate() got an unexpected keyword argument 'x'"
    assert type_error(lambda: eostab.load(STEP, sett={})) == "load() got an unexpected keyword argument 'sett'"
    assert type_error(lambda: eostab.Controller("smc", gain=1.0)) == \
        "Controller.__init__() got an unexpected keyword argument 'gain'"
    c = eostab.Controller("smc")
    assert type_error(lambda: c.step(0.0, 0.0, 1.0, dt=1e-3)) == \
        "Controller.step() got an unexpected keyword argument 'dt'"
    assert type_error(lambda: eostab.Scenario.from_toml("", sourc="x")) == \
        "Scenario.from_toml() got an unexpected keyword argument 'sourc'"
    assert type_error(lambda: eostab.sweep(SWEEP, resum=True)) == "sweep() got an unexpected keyword argument 'resum'"
    # no dump of pybind11's overloads
    assert "incompatible" not in type_error(lambda: eostab.metrics([0, 1], [0, 1], 0.0, band=0.02))


def every_callable():
    """(qualified name, object) of every function and method of the module, constructors included."""
    out = []
    for name in eostab.__all__:
        obj = getattr(eostab, name)
        if isinstance(obj, type):
            if issubclass(obj, BaseException):
                continue
            if (obj.__init__.__doc__ or "").startswith("__init__("):  # a class with a constructor
                out.append((f"{name}.__init__", obj))
            for attr, member in vars(obj).items():
                if attr.startswith("_") or isinstance(member, property):
                    continue
                out.append((f"{name}.{attr}", getattr(obj, attr)))
        elif callable(obj) and name != "iter_sweep":
            out.append((name, obj))
    return out


@pytest.mark.parametrize("qualname,fn", every_callable(), ids=[q for q, _ in every_callable()])
def test_every_function_and_method_refuses_an_unknown_keyword_as_python_does(qualname, fn):
    assert type_error(lambda: fn(not_an_argument=1)) == \
        f"{qualname}() got an unexpected keyword argument 'not_an_argument'"


def test_the_other_argument_errors_are_the_ones_cpython_gives():
    # Pure-Python twins with the same signatures: their TypeErrors are the reference.
    def simulate(scenario, *, jobs=0, ticks=False):
        pass

    def metrics(t, y, reference, *, u=None):
        pass

    class Controller:
        def step(self, theta_rad, omega_rad_s, theta_ref_rad, omega_ref_rad_s=0.0, alpha_ref_rad_s2=0.0, *, dt_s):
            pass

    c, twin = eostab.Controller("smc"), Controller()
    pairs = [
        (lambda: eostab.simulate(), lambda: simulate()),
        (lambda: eostab.simulate(STEP, 2), lambda: simulate(STEP, 2)),
        (lambda: eostab.simulate(STEP, scenario=STEP), lambda: simulate(STEP, scenario=STEP)),
        (lambda: eostab.metrics(), lambda: metrics()),
        (lambda: eostab.metrics([0, 1]), lambda: metrics([0, 1])),
        (lambda: c.step(0.0), lambda: twin.step(0.0)),
        (lambda: c.step(0.0, 0.0, 1.0), lambda: twin.step(0.0, 0.0, 1.0)),
        (lambda: c.step(0.0, 0.0, 1.0, 0.0, 0.0, 9.0, dt_s=1e-3), lambda: twin.step(0.0, 0.0, 1.0, 0.0, 0.0, 9.0, dt_s=1e-3)),
    ]
    for ours, theirs in pairs:
        expected = type_error(theirs).replace("test_the_other_argument_errors_are_the_ones_cpython_gives.<locals>.",
                                              "")
        assert type_error(ours) == expected
    # e.g.
    assert type_error(lambda: c.step(0.0, 0.0, 1.0)) == \
        "Controller.step() missing 1 required keyword-only argument: 'dt_s'"


def test_an_argument_of_the_wrong_type_is_named():
    assert type_error(lambda: eostab.simulate(STEP, jobs="2")) == "simulate() argument 'jobs' must be int, not str"
    assert type_error(lambda: eostab.simulate(STEP, ticks="yes")) == "simulate() argument 'ticks' must be bool, not str"
    assert type_error(lambda: eostab.metrics([0, 1], [0, 1], 0.0, step_time_s="1")) == \
        "metrics() argument 'step_time_s' must be float or None, not str"
    assert type_error(lambda: eostab.Controller("smc").step(0.0, 0.0, 1.0, dt_s="fast")) == \
        "Controller.step() argument 'dt_s' must be float, not str"
    # The engine's own TypeErrors pass through as they are.
    assert type_error(lambda: eostab.load(STEP, set=3)) == \
        'set: expected a dict {"KEY": value} or a list of "KEY=VALUE" strings (got int)'


def test_signatures_are_visible_to_inspect():
    sig = inspect.signature(eostab.simulate)
    assert [(p.name, p.kind.name, p.default) for p in sig.parameters.values()] == [
        ("scenario", "POSITIONAL_OR_KEYWORD", inspect.Parameter.empty),
        ("jobs", "KEYWORD_ONLY", 0),
        ("ticks", "KEYWORD_ONLY", False),
    ]
    assert inspect.signature(eostab.metrics).parameters["rise_limits"].default == (0.1, 0.9)
    assert list(inspect.signature(eostab.Controller.step).parameters)[-1] == "dt_s"
    assert eostab.simulate is ext.simulate  # one object, whichever module it is reached from
    assert eostab.simulate.__doc__.startswith("simulate(scenario: ")


# ---- exceptions with their place ------------------------------------------------------


def located(e):
    return (e.file, e.line, e.column, e.key)


def test_every_exception_class_has_file_line_column_key():
    for cls in (eostab.ScenarioError, eostab.SweepError, eostab.OutputError):
        assert located(cls("made by hand")) == (None, None, None, None)
    assert issubclass(eostab.ScenarioError, ValueError) and issubclass(eostab.SweepError, ValueError)
    assert issubclass(eostab.OutputError, OSError)


def test_a_sweep_file_error_is_located(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text(f'[sweep]\nname = "bad"\nscenario = "{STEP}"\nmode = "grid"\nspeed = 3\n')
    with pytest.raises(eostab.SweepError) as ei:
        eostab.Sweep(bad)
    e = ei.value
    assert located(e) == (str(bad), 5, 9, "speed")
    assert str(e) == f'{bad}:5:9: speed: unknown key in [sweep]; did you mean "seed"?'
    assert "eostab: " + str(e) == run_cli("sweep", bad, check=False).stderr.strip()


def test_a_scenario_error_without_a_file_has_none():
    with pytest.raises(eostab.ScenarioError) as ei:
        eostab.Controller("smc", {"k": -1.0})
    assert located(ei.value)[1:] == (None, None, "controller.smc.k")


# ---- messages name Python arguments -------------------------------------------------------


def test_sweep_messages_name_python_arguments_not_flags(tmp_path):
    out = tmp_path / "s"
    eostab.sweep(SWEEP, out=out, jobs=1, callback=lambda rec: rec["run"] < 3)  # stopped after 4 runs
    with pytest.raises(eostab.OutputError) as ei:
        eostab.sweep(SWEEP, out=out)
    assert str(ei.value) == f"{out}/results.jsonl: already exists; pass resume=True to continue it, or choose " \
                            f"another out folder"
    # The CLI keeps its flag.
    assert "pass --resume to continue it, or choose another --out" in \
        run_cli("sweep", SWEEP, "--out", out, "--no-figures", check=False).stderr
    # An incomplete shard in a merge.
    with pytest.raises(eostab.SweepError) as ei:
        eostab.merge([out], tmp_path / "m")
    assert str(ei.value) == f"merge: {out} is incomplete (4 of 16 runs; finish it with resume=True)"
    with pytest.raises(eostab.SweepError) as ei:
        eostab.sweep(SWEEP, shard="1/1")
    assert str(ei.value) == 'shard: expected "I/N" or (I, N) with 0 <= I < N, e.g. "0/4" (got "1/1")'


# ---- the namespace ------------------------------------------------------------------------


def test_dir_shows_only_the_api():
    code = "import eostab, json; print(json.dumps([n for n in dir(eostab) if not n.startswith('_')]))"
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    public = json.loads(p.stdout)
    assert public == sorted(n for n in eostab.__all__ if n != "__version__")
    for internal in ("queue", "threading", "Dict", "Any", "Optional", "Iterator", "Tuple", "Union", "annotations",
                     "numpy", "sys"):
        assert internal not in public
    assert len(eostab.__all__) == len(set(eostab.__all__))
    for n in eostab.__all__:
        assert hasattr(eostab, n), n
