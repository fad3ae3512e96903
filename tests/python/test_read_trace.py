"""eostab.read_trace: a trace CSV back as a structured array (or DataFrame) and its provenance dict
(docs/python.md#reading-outputs, docs/output-format.md#trace-csv)."""

import json

import numpy as np
import pytest

import eostab
from conftest import SCENARIOS, run_cli

STEP = SCENARIOS / "step.toml"
SET = "plant.inertia_kg_m2=0.7"


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("read-trace") / "run"
    run_cli("run", STEP, "--out", out, "--set", SET, "--jobs", "2")
    return out


def test_the_table_is_the_simulated_trace_bit_for_bit(cli_run):
    table, provenance = eostab.read_trace(cli_run / "i-nftsmc.csv")
    r = eostab.simulate(eostab.load(STEP, set=[SET]), jobs=2)["i-nftsmc"]
    assert isinstance(table, np.ndarray) and table.ndim == 1 and len(table) == r.samples
    assert table.dtype.names == r.columns == (
        "t_s", "theta_rad", "theta_ref_rad", "error_rad", "omega_rad_s", "u_V", "s_rad", "d_rad_s2", "d_hat_rad_s2",
        "gamma_rad_s2")
    assert table.dtype.itemsize == 80 and all(table.dtype[n] == np.float64 for n in table.dtype.names)
    for name in r.columns:
        assert np.array_equal(table[name], r[name]), name  # the CSV's shortest round-trip text: the same doubles
    assert table["t_s"][1] == r.t_s[1] > 0


def test_the_provenance_is_the_block_metrics_json_holds(cli_run):
    _, provenance = eostab.read_trace(cli_run / "smc.csv")
    written = json.loads((cli_run / "metrics.json").read_text())["provenance"]
    # One writer (provenance()), two files: only the format differs.
    assert written["format"] == "eostab.metrics"
    assert provenance == {**written, "format": "eostab.trace", "format_version": 3}
    assert provenance["set"] == [SET] and provenance["scenario"] == "step"
    assert provenance["scenario_source"] == str(STEP)
    assert isinstance(provenance["git_dirty"], bool) and provenance["eostab_version"] == eostab.__version__
    assert provenance["scenario_hash"].startswith("fnv1a64:") and len(provenance["scenario_hash"]) == 24
    assert list(provenance) == ["eostab_version", "format", "format_version", "git_commit", "git_dirty", "scenario",
                                "scenario_hash", "scenario_source", "set"]


def test_as_frame_gives_a_dataframe_with_the_provenance_in_attrs(cli_run):
    pd = pytest.importorskip("pandas")
    frame, provenance = eostab.read_trace(cli_run / "i-nftsmc.csv", as_frame=True)
    table, same = eostab.read_trace(cli_run / "i-nftsmc.csv")
    assert isinstance(frame, pd.DataFrame) and frame.attrs["provenance"] == provenance == same
    assert list(frame.columns) == list(table.dtype.names) and len(frame) == len(table)
    assert np.array_equal(frame["u_V"].to_numpy(), table["u_V"])
    # what pandas' and numpy's default readers read themselves (the header is the first line), the same numbers
    plain = pd.read_csv(cli_run / "i-nftsmc.csv", float_precision="round_trip")
    assert np.array_equal(plain.to_numpy(), frame.to_numpy())
    named = np.genfromtxt(cli_run / "i-nftsmc.csv", delimiter=",", names=True)
    assert named.dtype.names == table.dtype.names and np.array_equal(named["theta_rad"], table["theta_rad"])


def test_a_result_written_by_to_csv_reads_back(tmp_path):
    r = eostab.simulate(STEP, jobs=2)["smc"]
    path = tmp_path / "smc.csv"
    path.write_text(r.to_csv())
    table, provenance = eostab.read_trace(path)
    assert np.array_equal(table["theta_rad"], r.theta_rad) and np.array_equal(table["gamma_rad_s2"], r.gamma_rad_s2)
    assert provenance == {}  # to_csv() is the CSV alone; its provenance is a file beside it


def test_a_trace_of_format_version_2_gives_its_comment_lines_as_the_provenance(cli_run, tmp_path):
    old = tmp_path / "old.csv"
    old.write_text("# format: eostab.trace\n# format_version: 2\n# git_dirty: false\n# scenario: null\n"
                   "# set: a=1\n# set: b=2\n" + (cli_run / "smc.csv").read_text())
    table, provenance = eostab.read_trace(old)
    assert provenance == {"format": "eostab.trace", "format_version": 2, "git_dirty": False, "scenario": None,
                          "set": ["a=1", "b=2"]}
    same, _ = eostab.read_trace(cli_run / "smc.csv")
    assert np.array_equal(table, same)


def test_a_provenance_file_that_is_not_one_is_a_located_error(cli_run, tmp_path):
    (tmp_path / "t.csv").write_text((cli_run / "smc.csv").read_text())
    (tmp_path / "t.provenance.json").write_text('{"file": "t.csv"}\n')
    with pytest.raises(eostab.ScenarioError) as ei:
        eostab.read_trace(tmp_path / "t.csv")
    assert str(ei.value).startswith(str(tmp_path / "t.provenance.json") + ": ")
    assert "expected a provenance file" in str(ei.value)


def test_no_provenance_and_the_version_1_header(tmp_path):
    v1 = tmp_path / "v1.csv"
    v1.write_text("t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s,d,d_hat,gamma\n"
                  "0,0,1,-1,0,0.5,-1,0,0,4\n"
                  "0.1,0.25,1,-0.75,2.5,0.25,-0.5,0.125,0.0625,3.5\n")
    table, provenance = eostab.read_trace(v1)
    assert provenance == {}
    assert table.dtype.names[6:] == ("s_rad", "d_rad_s2", "d_hat_rad_s2", "gamma_rad_s2")
    assert table.tolist() == [(0.0, 0.0, 1.0, -1.0, 0.0, 0.5, -1.0, 0.0, 0.0, 4.0),
                              (0.1, 0.25, 1.0, -0.75, 2.5, 0.25, -0.5, 0.125, 0.0625, 3.5)]


def test_a_bad_trace_is_the_located_error_eostab_metrics_gives(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("# format: eostab.trace\n"
                   "t_s,theta_rad,theta_ref_rad,error_rad,omega_rad_s,u_V,s_rad,d_rad_s2,d_hat_rad_s2,gamma_rad_s2\n"
                   "0,0,1,-1,0,0,0,0,0,0\n"
                   "0.1,x,1,-1,0,0,0,0,0,0\n")
    with pytest.raises(eostab.ScenarioError) as ei:
        eostab.read_trace(bad)
    e = ei.value
    assert (e.file, e.line) == (str(bad), 4)
    p = run_cli("metrics", bad, check=False)
    assert p.returncode == 2 and p.stderr.strip() == "eostab: " + str(e)
    with pytest.raises(TypeError) as ei:
        eostab.read_trace(bad, as_dataframe=True)
    assert str(ei.value) == "read_trace() got an unexpected keyword argument 'as_dataframe'"
