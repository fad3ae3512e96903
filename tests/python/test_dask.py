"""eostab.dask.sweep on a real dask.distributed cluster: a LocalCluster of two worker processes."""

import hashlib

import pytest

import eostab
from conftest import DATA, run_cli

distributed = pytest.importorskip("dask.distributed")

SWEEP = DATA / "mini-sweep.toml"


def sha(p):
    return hashlib.sha256(p.read_bytes()).hexdigest()


@pytest.fixture(scope="module")
def client():
    # Two worker processes (each its own interpreter importing eostab), one thread each:
    # every task crosses a process boundary, as on a real cluster.
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  scheduler_port=0, silence_logs=40) as cluster:
        with distributed.Client(cluster) as c:
            yield c


def test_dask_sweep_is_byte_identical_to_one_machine(tmp_path, client):
    single = tmp_path / "single"
    run_cli("sweep", SWEEP, "--jobs", "2", "--out", single, "--no-figures")
    out = tmp_path / "dask"
    arrived = []
    with distributed.get_task_stream(client) as stream:
        r = eostab.dask.sweep(SWEEP, client, shards=5, out=out, on_shard=lambda i, n: arrived.append(i))
    workers = {t["worker"] for t in stream.data if "eostab-shard" in str(t["key"])}
    assert (r["shards"], r["runs"], r["submitted"]) == (5, 16, 5)
    assert sorted(arrived) == [0, 1, 2, 3, 4]
    for f in ("results.jsonl", "sweep.json", "summary.json", "results.csv"):
        assert (out / f).read_bytes() == (single / f).read_bytes(), f
    print(f"\ndask: 5 shards on 2 workers, results.jsonl sha256 {sha(out / 'results.jsonl')} "
          f"(one machine: {sha(single / 'results.jsonl')})")
    # the five tasks ran on both worker processes
    assert len(workers) == 2, workers
    # resume: nothing left to submit, the same merge
    r = eostab.dask.sweep(SWEEP, client, shards=5, out=out, resume=True)
    assert r["submitted"] == 0
    assert sha(out / "results.jsonl") == sha(single / "results.jsonl")


def test_default_shard_count_is_the_clusters_threads(tmp_path, client):
    r = eostab.dask.sweep(str(SWEEP), client, out=tmp_path / "d")
    assert r["shards"] == 2


def test_bad_input_fails_before_any_task(tmp_path, client):
    with pytest.raises(ValueError, match="shards"):
        eostab.dask.sweep(SWEEP, client, shards=0, out=tmp_path / "x")
    with pytest.raises((eostab.SweepError, eostab.ScenarioError)):
        eostab.dask.sweep(DATA / "nope.toml", client, out=tmp_path / "y")
    assert not (tmp_path / "x").exists() and not (tmp_path / "y").exists()
