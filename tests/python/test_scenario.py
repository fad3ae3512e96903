"""Scenarios from Python: the CLI's validation and located messages, dict and TOML round trips."""

import copy
import pickle

import numpy as np
import pytest

import eostab
from conftest import SCENARIOS, run_cli

STEP = SCENARIOS / "step.toml"


def cli_error(*args):
    """The one-line message the CLI prints for bad input (exit status 2), without 'eostab: '."""
    p = run_cli(*args, check=False)
    assert p.returncode == 2, p.stderr
    line = p.stderr.strip().splitlines()[-1]
    assert line.startswith("eostab: ")
    return line[len("eostab: "):]


def test_load_applies_overrides_like_the_cli():
    sc = eostab.load(STEP, set={"plant.inertia_kg_m2": 0.7, "controller.i-nftsmc.k": 2.5})
    assert sc.overrides == ["plant.inertia_kg_m2=0.7", "controller.i-nftsmc.k=2.5"]
    d = sc.to_dict()
    assert d["plant"]["inertia_kg_m2"] == 0.7
    assert d["controller"][0]["k"] == 2.5
    # the list form is the CLI's --set text
    assert sc == eostab.load(STEP, set=["plant.inertia_kg_m2=0.7", "controller.i-nftsmc.k=2.5"])
    assert sc.name == "step" and sc.duration_s == 10.0 and sc.dt_s == 1e-4
    assert sc.controllers == ["i-nftsmc", "nftsmc-fixed", "smc"]
    assert sc.source == str(STEP)


def test_file_error_carries_file_line_column_key_and_the_cli_message(tmp_path):
    bad = tmp_path / "bad.toml"
    text = STEP.read_text().replace("inertia_kg_m2 = 0.6", "inertia_kg_m2 = -0.6")
    bad.write_text(text)
    line = next(i for i, l in enumerate(text.splitlines(), 1) if l.startswith("inertia_kg_m2 = -0.6"))
    with pytest.raises(eostab.ScenarioError) as ei:
        eostab.load(bad)
    e = ei.value
    assert isinstance(e, ValueError)
    assert (e.file, e.line, e.column, e.key) == (str(bad), line, 17, "plant.inertia_kg_m2")
    assert str(e) == cli_error("validate", bad)
    assert str(e) == f"{bad}:{line}:17: plant.inertia_kg_m2: expected > 0 (got -0.6)"


@pytest.mark.parametrize(
    "value, cli_text",
    [
        (float("nan"), "nan"),
        (float("inf"), "inf"),
        ("heavy", '"heavy"'),
        (True, "true"),
        (-1, "-1"),
    ],
)
def test_override_errors_equal_the_cli(value, cli_text):
    with pytest.raises(eostab.ScenarioError) as ei:
        eostab.load(STEP, set={"plant.inertia_kg_m2": value})
    e = ei.value
    assert str(e) == cli_error("validate", STEP, "--set", f"plant.inertia_kg_m2={cli_text}")
    assert e.file == f"--set plant.inertia_kg_m2={cli_text}"
    assert e.line is None and e.column is None and e.key == "plant.inertia_kg_m2"


def test_unknown_override_key_suggests_like_the_cli():
    with pytest.raises(eostab.ScenarioError) as ei:
        eostab.load(STEP, set={"plant.inertia_kg_m": 0.7})
    assert str(ei.value) == cli_error("validate", STEP, "--set", "plant.inertia_kg_m=0.7")
    assert 'did you mean "inertia_kg_m2"' in str(ei.value)


def test_missing_file_and_directory_like_the_cli(tmp_path):
    for p in (tmp_path / "nope.toml", tmp_path):
        with pytest.raises(eostab.ScenarioError) as ei:
            eostab.load(p)
        assert str(ei.value) == cli_error("validate", p)


def test_from_dict_round_trip_and_identical_results():
    sc = eostab.load(SCENARIOS / "step-disturbed.toml", set={"duration_s": 1.0})
    d = sc.to_dict()
    again = eostab.Scenario.from_dict(d)
    assert again == sc
    assert again.to_toml() == sc.to_toml()
    a, b = eostab.simulate(sc, jobs=1), eostab.simulate(again, jobs=1)
    for ra, rb in zip(a, b):
        assert np.array_equal(ra.theta_rad, rb.theta_rad) and ra.metrics == rb.metrics
    # to_toml is a scenario file: it loads back to the same scenario
    assert eostab.Scenario.from_toml(sc.to_toml()) == sc


def test_from_dict_errors_name_the_key_with_the_loaders_message(tmp_path):
    base = eostab.load(STEP).to_dict()
    cases = [
        (("plant", "inertia_kg_m2"), "heavy", "plant.inertia_kg_m2"),
        (("plant", "inertia_kg_m2"), float("nan"), "plant.inertia_kg_m2"),
        (("simulation", "dt_s"), 0, "simulation.dt_s"),
    ]
    for (table, key), value, path in cases:
        d = copy.deepcopy(base)
        d[table][key] = value
        with pytest.raises(eostab.ScenarioError) as ei:
            eostab.Scenario.from_dict(d)
        e = ei.value
        assert (e.file, e.line, e.column, e.key) == ("<dict>", None, None, path)
        # The same message the loader gives for the same value in a file.
        f = tmp_path / "v.toml"
        f.write_text(eostab.Scenario.from_dict(base).to_toml().replace(
            f"{key} = ", f"{key} = {toml_literal(value)} #", 1))
        file_msg = cli_error("validate", f)
        assert str(e).split(f"{path}: ", 1)[1] == file_msg.split(f"{path}: ", 1)[1]


def toml_literal(v):
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, float) and v != v:
        return "nan"
    return repr(v)


def test_from_dict_unknown_keys_and_untyped_values():
    d = eostab.load(STEP).to_dict()
    d["plant"]["inertia_kg_m"] = 0.7
    with pytest.raises(eostab.ScenarioError, match=r'^<dict>: plant\.inertia_kg_m: unknown key in \[plant\]; did you mean "inertia_kg_m2"\?$'):
        eostab.Scenario.from_dict(d)
    d = eostab.load(STEP).to_dict()
    d["plant"]["inertia_kg_m2"] = None
    with pytest.raises(eostab.ScenarioError, match=r"^<dict>: plant\.inertia_kg_m2: expected a TOML value.*got None"):
        eostab.Scenario.from_dict(d)
    d["plant"]["inertia_kg_m2"] = object()
    with pytest.raises(eostab.ScenarioError, match=r"got object\)$"):
        eostab.Scenario.from_dict(d)
    with pytest.raises(eostab.ScenarioError, match="table keys must be strings"):
        eostab.Scenario.from_dict({1: 2})
    with pytest.raises(eostab.ScenarioError, match=r"expected a table \(a dict\) \(got list\)"):
        eostab.Scenario.from_dict([1, 2])
    # numpy scalars are numbers
    d = eostab.load(STEP).to_dict()
    d["plant"]["inertia_kg_m2"] = np.float32(0.5)
    d["controller"][0]["g"] = np.int64(7)
    sc = eostab.Scenario.from_dict(d)
    assert sc.to_dict()["plant"]["inertia_kg_m2"] == 0.5 and sc.to_dict()["controller"][0]["g"] == 7


def test_unknown_keywords_and_bad_argument_types_raise_type_error():
    with pytest.raises(TypeError):
        eostab.load(STEP, sett={"plant.inertia_kg_m2": 0.7})
    with pytest.raises(TypeError):
        eostab.simulate(eostab.load(STEP), job=2)
    with pytest.raises(TypeError, match="set: expected a dict"):
        eostab.load(STEP, set="plant.inertia_kg_m2=0.7")
    with pytest.raises(TypeError, match="path: expected a path"):
        eostab.load(42)


def test_with_set_and_pickle_keep_the_source_for_messages():
    sc = eostab.load(STEP)
    heavier = sc.with_set({"plant.inertia_kg_m2": 0.8})
    assert heavier.to_dict()["plant"]["inertia_kg_m2"] == 0.8 and sc.to_dict()["plant"]["inertia_kg_m2"] == 0.6
    assert pickle.loads(pickle.dumps(heavier)) == heavier
    with pytest.raises(eostab.ScenarioError) as ei:
        heavier.with_set({"simulation.dt_s": -1.0})
    assert ei.value.file == "--set simulation.dt_s=-1.0"


def test_toml_text_errors_are_located():
    text = 'name = "x"\nduration_s = 1.0\n[plant]\ninertia_kg_m2 = "a"\n[[controller]]\ntype = "smc"\n'
    with pytest.raises(eostab.ScenarioError) as ei:
        eostab.Scenario.from_toml(text, source="mine.toml")
    assert (ei.value.file, ei.value.line, ei.value.column, ei.value.key) == ("mine.toml", 4, 17, "plant.inertia_kg_m2")


def test_key_table():
    keys = eostab.keys()
    paths = {k["path"] for k in keys}
    assert {"duration_s", "plant.inertia_kg_m2", "controller.i-nftsmc.k", "simulation.dt_s"} <= paths
    dt = next(k for k in keys if k["path"] == "simulation.dt_s")
    assert dt["unit"] == "s" and dt["type"] == "real"
    listed = run_cli("list").stdout
    for k in keys:
        if k["section"] == "plant":
            assert k["key"] in listed


def test_deep_or_cyclic_dicts_are_refused_not_recursed():
    deep = {}
    cur = deep
    for _ in range(100_000):
        cur["a"] = {}
        cur = cur["a"]
    with pytest.raises(eostab.ScenarioError, match="nested deeper than 64 levels"):
        eostab.Scenario.from_dict(deep)
    cyclic = {"name": "x"}
    cyclic["plant"] = cyclic
    with pytest.raises(eostab.ScenarioError, match="nested deeper than 64 levels"):
        eostab.Scenario.from_dict(cyclic)
    lists = []
    for _ in range(1000):
        lists = [lists]
    with pytest.raises(eostab.ScenarioError, match="nested deeper than 64 levels"):
        eostab.load(STEP, set={"plant.inertia_kg_m2": lists})
