"""Sweeps from Python: the CLI's files byte for byte, records as they arrive, stop and resume, shards."""

import hashlib
import json

import pytest

import eostab
from conftest import DATA, run_cli

SWEEP = DATA / "mini-sweep.toml"


def sha(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def single(tmp_path_factory):
    """`eostab sweep` on one machine: the reference every other path must equal."""
    out = tmp_path_factory.mktemp("sweep-cli") / "out"
    run_cli("sweep", SWEEP, "--jobs", "2", "--out", out, "--no-figures")
    return out


def test_sweep_writes_the_clis_files(tmp_path, single):
    out = tmp_path / "py"
    r = eostab.sweep(SWEEP, out=out, jobs=2)
    assert (r["begin"], r["end"], r["computed"], r["resumed"], r["stopped"]) == (0, 16, 16, 0, False)
    for f in ("results.jsonl", "sweep.json", "summary.json", "results.csv", "summary.md"):
        assert (out / f).read_bytes() == (single / f).read_bytes(), f
    assert r["summary"] == json.loads((single / "summary.json").read_text())
    assert r["out_dir"] == str(out)


def test_callback_gets_every_record_in_run_order(single):
    lines = (single / "results.jsonl").read_text().splitlines()
    got = []
    r = eostab.sweep(str(SWEEP), jobs=2, callback=got.append)  # out=None: a temporary folder
    assert r["out_dir"] is None and r["summary"]["runs"] == 16
    assert [g["run"] for g in got] == list(range(16))
    assert got == [json.loads(l) for l in lines]
    assert set(got[0]) >= {"run", "seed", "params", "controllers", "envelope"}


def test_iterator_yields_the_records_and_stops_early(tmp_path, single):
    lines = (single / "results.jsonl").read_text().splitlines()
    assert list(eostab.iter_sweep(SWEEP, jobs=2)) == [json.loads(l) for l in lines]
    out = tmp_path / "it"
    for rec in eostab.iter_sweep(SWEEP, out=out, jobs=1, buffer=1):
        if rec["run"] == 4:
            break  # stops the sweep; the folder keeps the complete leading runs
    kept = (out / "results.jsonl").read_text().splitlines()
    assert 5 <= len(kept) < 16 and kept == lines[: len(kept)]
    assert not (out / "summary.json").exists()
    r = eostab.sweep(SWEEP, out=out, jobs=2, resume=True)
    assert r["resumed"] == len(kept) and r["computed"] == 16 - len(kept)
    assert sha(out / "results.jsonl") == sha(single / "results.jsonl")
    assert (out / "summary.json").read_bytes() == (single / "summary.json").read_bytes()


def test_callback_false_stops_and_resume_completes(tmp_path, single):
    out = tmp_path / "stop"
    r = eostab.sweep(SWEEP, out=out, jobs=1, callback=lambda rec: rec["run"] < 6)
    assert r["stopped"] and r["summary"] is None and r["computed"] == 7
    r = eostab.sweep(SWEEP, out=out, jobs=2, resume=True)
    assert not r["stopped"] and r["resumed"] == 7
    assert sha(out / "results.jsonl") == sha(single / "results.jsonl")


def test_callback_exceptions_propagate_and_leave_a_resumable_folder(tmp_path, single):
    out = tmp_path / "raise"

    def boom(rec):
        if rec["run"] == 2:
            raise RuntimeError("stop here")

    with pytest.raises(RuntimeError, match="stop here"):
        eostab.sweep(SWEEP, out=out, jobs=1, callback=boom)
    eostab.sweep(SWEEP, out=out, resume=True)
    assert sha(out / "results.jsonl") == sha(single / "results.jsonl")


def test_shards_and_merge_equal_one_run(tmp_path, single):
    sw = eostab.Sweep(SWEEP)
    assert (sw.name, sw.runs, sw.mode, sw.seed) == ("mini", 16, "monte-carlo", 7)
    assert sw.vary == ["plant.actual.inertia_kg_m2", "plant.actual.torque_constant_Nm_per_A"]
    ranges = [sw.shard_range((i, 3)) for i in range(3)]
    assert ranges == [(0, 5), (5, 10), (10, 16)]  # [floor(I R / N), floor((I + 1) R / N))
    dirs = []
    for i in range(3):
        d = tmp_path / f"s{i}"
        r = eostab.sweep(sw, out=d, shard=f"{i}/3")
        assert (r["begin"], r["end"]) == ranges[i]
        assert json.loads((d / "sweep.json").read_text()) == sw.manifest((i, 3))
        dirs.append(d)
    summary = eostab.merge(dirs[::-1], tmp_path / "merged")
    for f in ("results.jsonl", "sweep.json", "summary.json"):
        assert (tmp_path / "merged" / f).read_bytes() == (single / f).read_bytes(), f
    assert summary == json.loads((single / "summary.json").read_text())
    # The middle shard left out: its runs are named, and the folder that comes next.
    with pytest.raises(eostab.SweepError, match=r"runs 5 to 9 are missing \(no folder holds them; the next, .*s2, "
                                                r"starts at run 10\)"):
        eostab.merge(dirs[:1] + dirs[2:], tmp_path / "bad")
    assert not (tmp_path / "bad").exists()


def test_record_is_the_results_line(single):
    sw = eostab.Sweep(SWEEP)
    lines = (single / "results.jsonl").read_text().splitlines()
    assert sw.record(9) == json.loads(lines[9])
    with pytest.raises(IndexError):
        sw.record(16)


def test_bad_sweep_input():
    # The engine's message, with the Python argument where the CLI's names its flag --shard.
    with pytest.raises(eostab.SweepError) as ei:
        eostab.sweep(SWEEP, shard="3/3")
    assert str(ei.value) == 'shard: expected "I/N" or (I, N) with 0 <= I < N, e.g. "0/4" (got "3/3")'
    assert (ei.value.file, ei.value.line, ei.value.column, ei.value.key) == (None, None, None, None)
    assert "--shard: expected I/N with 0 <= I < N, e.g. 0/4" in run_cli("sweep", SWEEP, "--shard", "3/3",
                                                                       check=False).stderr
    with pytest.raises(eostab.SweepError, match=r"shard: expected \(I, N\)"):
        eostab.sweep(SWEEP, shard=(3, 3))
    with pytest.raises(TypeError, match="callback"):
        eostab.sweep(SWEEP, callback=3)
    with pytest.raises(ValueError, match="jobs"):
        eostab.sweep(SWEEP, jobs=-1)
    p = run_cli("sweep", DATA / "nope.toml", check=False)
    with pytest.raises((eostab.SweepError, eostab.ScenarioError)) as ei:
        eostab.Sweep(DATA / "nope.toml")
    assert "eostab: " + str(ei.value) == p.stderr.strip()


def test_existing_results_need_resume(tmp_path):
    out = tmp_path / "again"
    eostab.sweep(SWEEP, out=out, jobs=2)
    with pytest.raises(eostab.OutputError) as ei:
        eostab.sweep(SWEEP, out=out)
    assert str(ei.value) == f"{out}/results.jsonl: already exists; pass resume=True to continue it, or choose " \
                            f"another out folder"
    assert (ei.value.file, ei.value.line, ei.value.column, ei.value.key) == (None, None, None, None)


def test_ctrl_c_stops_a_sweep_and_leaves_a_resumable_folder(tmp_path):
    import subprocess
    import sys

    from conftest import SCENARIOS

    out = tmp_path / "rob"
    code = f"""
import os, signal, threading, eostab
threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
try:
    eostab.sweep({str(SCENARIOS / 'robustness.toml')!r}, out={str(out)!r}, jobs=2)
    print("finished")
except KeyboardInterrupt:
    print("interrupted")
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "interrupted"
    lines = (out / "results.jsonl").read_bytes().split(b"\n")
    assert lines[-1] == b""  # every line written is complete
    runs = [json.loads(l)["run"] for l in lines[:-1]]
    assert runs == list(range(len(runs))) and len(runs) < 1000
    assert not (out / "summary.json").exists()
    assert json.loads((out / "sweep.json").read_text())["runs"] == 1000  # the manifest --resume checks
