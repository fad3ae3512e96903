"""Simulating from Python: bit for bit the CLI's outputs, arrays that view the C++ trace, threads."""

import gc
import io
import json
import threading
import time

import numpy as np
import pytest

import eostab
from conftest import PAPER_SCENARIOS, SCENARIOS, run_cli

COLUMNS = ("t_s", "theta_rad", "theta_ref_rad", "error_rad", "omega_rad_s", "u_V", "s_rad", "d_rad_s2", "d_hat_rad_s2",
           "gamma_rad_s2")


@pytest.fixture(scope="module")
def runs():
    """simulate() of each paper scenario, with 2 engine threads (as the CLI run)."""
    return {name: eostab.simulate(SCENARIOS / f"{name}.toml", jobs=2) for name in PAPER_SCENARIOS}


@pytest.mark.parametrize("name", PAPER_SCENARIOS)
def test_metrics_equal_the_clis_metrics_json_bit_for_bit(name, runs, cli_runs):
    cli = json.loads((cli_runs[name] / "metrics.json").read_text())
    run = runs[name]
    # The same document (the CLI's source is the path it was given; ours too).
    assert run.to_dict() == cli
    for r in run:
        for key, value in cli["controllers"][r.controller].items():
            got = r.metrics[key]
            assert type(got) is type(value) and got == value, (r.controller, key, got, value)


@pytest.mark.parametrize("name", PAPER_SCENARIOS)
def test_traces_equal_the_clis_csv_bit_for_bit(name, runs, cli_runs):
    for r in runs[name]:
        csv = (cli_runs[name] / f"{r.controller}.csv").read_text()
        assert r.to_csv() == csv
        assert csv.startswith("t_s,") and "#" not in csv  # the header first; the provenance is beside it
        table = np.loadtxt(io.StringIO(csv), delimiter=",", skiprows=1)
        assert table.shape == (r.samples, len(COLUMNS))
        for j, c in enumerate(COLUMNS):
            assert np.array_equal(getattr(r, c), table[:, j]), c  # shortest round-trip text: exact


def test_arrays_are_read_only_float64_views_of_the_documented_length(runs):
    r = runs["step"]["i-nftsmc"]
    assert r.columns == COLUMNS
    n = r.samples
    assert n == r.metrics["samples"] == 10001  # 10 s logged every 1 ms, both ends
    for c in COLUMNS:
        a = getattr(r, c)
        assert a.dtype == np.float64 and a.shape == (n,) and a.ndim == 1
        assert not a.flags.writeable and not a.flags.owndata and a.flags.c_contiguous
        with pytest.raises(ValueError):
            a[0] = 1.0
        # a view: two accesses see the same memory, no copy is made
        assert np.shares_memory(a, getattr(r, c)) and np.shares_memory(a, r[c])
    t, theta = r
    assert np.array_equal(t, r.t_s) and np.array_equal(theta, r.theta_rad)
    assert t[0] == 0.0 and t[-1] == 10.0 and np.array_equal(t, (np.arange(n) * 10) * 1e-4)  # integer step count times dt
    with pytest.raises(KeyError, match="no trace column"):
        r["theta"]


def test_arrays_keep_the_trace_alive():
    run = eostab.simulate(SCENARIOS / "step.toml", jobs=1)
    theta = run["smc"].theta_rad
    expected = theta.copy()
    del run
    gc.collect()
    for _ in range(3):
        eostab.simulate(SCENARIOS / "step.toml", jobs=1)  # reuse freed memory, if it were freed
    assert np.array_equal(theta, expected)


def test_run_indexing_and_status(runs):
    run = runs["sine-disturbed"]
    assert len(run) == 3 and run.controllers == ["i-nftsmc", "nftsmc-fixed", "smc"]
    assert [r.controller for r in run] == run.controllers
    assert run[-1].controller == "smc" and run["smc"].type == "smc"
    with pytest.raises(IndexError):
        run[3]
    with pytest.raises(KeyError, match="have: i-nftsmc, nftsmc-fixed, smc"):
        run["pid"]
    r = run[0]
    assert (r.status, r.diverged, r.diverged_time_s, r.message) == ("ok", False, None, "")
    assert not run.diverged
    assert run.metrics == {k: v for k, v in run.to_dict()["controllers"].items()}


def test_divergence_is_reported_like_the_cli(tmp_path):
    sc = eostab.load(SCENARIOS / "step.toml", set={"simulation.divergence_bound_rad": 0.5})
    run = eostab.simulate(sc)
    p = run_cli("run", SCENARIOS / "step.toml", "--set", "simulation.divergence_bound_rad=0.5", "--out", tmp_path,
                check=False)
    assert p.returncode == 3
    cli = json.loads((tmp_path / "metrics.json").read_text())
    assert run.to_dict()["controllers"] == cli["controllers"]
    for r in run:
        assert r.status == "diverged" and r.diverged
        assert r.diverged_time_s == cli["controllers"][r.controller]["diverged_time_s"]
        assert r.message.startswith(f"controller {r.controller} diverged at t = ")
        # the trace is kept up to the divergence: |theta| <= 0.5 in every logged sample
        assert np.all(np.abs(r.theta_rad) <= 0.5) and r.t_s[-1] < r.diverged_time_s
    assert run.diverged


def test_compare_equals_the_clis_json():
    p = run_cli("compare", SCENARIOS / "step-disturbed.toml", "--format", "json")
    assert eostab.compare(str(SCENARIOS / "step-disturbed.toml")) == json.loads(p.stdout)


def test_write_gives_the_files_of_eostab_run(tmp_path, cli_runs):
    eostab.simulate(SCENARIOS / "sine-disturbed.toml").write(tmp_path)
    for f in sorted(p.name for p in cli_runs["sine-disturbed"].iterdir()):
        assert (tmp_path / f).read_bytes() == (cli_runs["sine-disturbed"] / f).read_bytes(), f


def test_results_do_not_depend_on_jobs_and_threads_equal_serial():
    scs = [eostab.load(SCENARIOS / f"{n}.toml", set={"duration_s": 3.0}) for n in PAPER_SCENARIOS]
    scs += [s.with_set({"plant.actual.inertia_kg_m2": 0.5}) for s in scs]
    serial = [eostab.simulate(s, jobs=1) for s in scs]
    for jobs in (2, 3):
        parallel = eostab.simulate_many(scs, jobs=jobs)
        assert len(parallel) == len(serial)
        for a, b in zip(serial, parallel):
            assert a.to_dict() == b.to_dict()
            for ra, rb in zip(a, b):
                for c in COLUMNS:
                    assert np.array_equal(ra[c], rb[c])
    # Python threads calling the engine at once: the same numbers again
    out = [None] * len(scs)

    def work(i):
        out[i] = eostab.simulate(scs[i], jobs=1)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(len(scs))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for a, b in zip(serial, out):
        assert a.to_dict() == b.to_dict()
        assert all(np.array_equal(ra.u_V, rb.u_V) for ra, rb in zip(a, b))


def test_the_gil_is_released_while_simulating():
    """Another Python thread keeps running during a simulation (a held GIL would stop it)."""
    sc = eostab.load(SCENARIOS / "sine-disturbed.toml")
    stamps = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            stamps.append(time.perf_counter())

    t = threading.Thread(target=ticker)
    t.start()
    time.sleep(0.05)
    t0 = time.perf_counter()
    eostab.simulate(sc, jobs=1)
    t1 = time.perf_counter()
    stop.set()
    t.join()
    inside = [s for s in stamps if t0 + 0.25 * (t1 - t0) < s < t0 + 0.75 * (t1 - t0)]
    assert t1 - t0 > 0.05  # three 20 s runs: long enough to see the other thread
    assert len(inside) > 100, (len(inside), t1 - t0)


def test_ctrl_c_stops_simulate_many(tmp_path):
    """SIGINT during simulate_many raises KeyboardInterrupt (polled between simulations)."""
    import subprocess
    import sys

    code = f"""
import os, signal, threading, time, eostab
sc = eostab.load({str(SCENARIOS / 'sine-disturbed.toml')!r})
threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
t0 = time.perf_counter()
try:
    eostab.simulate_many([sc] * 200, jobs=1)
    print("finished")
except KeyboardInterrupt:
    print("interrupted", round(time.perf_counter() - t0, 1))
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("interrupted"), p.stdout


def test_to_pandas():
    pd = pytest.importorskip("pandas")
    run = eostab.simulate(SCENARIOS / "step.toml", jobs=1)
    df = run["smc"].to_pandas()
    assert list(df.columns) == list(COLUMNS) and len(df) == run["smc"].samples
    assert np.array_equal(df["theta_rad"].to_numpy(), run["smc"].theta_rad)
    table = run.to_pandas()
    assert list(table.index) == run.controllers
    assert table.loc["smc", "settling_time_s"] == run["smc"].metrics["settling_time_s"]
    assert isinstance(table, pd.DataFrame)
