"""Sweeps on a Dask cluster (``dask.distributed``; docs/python.md, docs/sweeps.md).

``sweep(sweep_file, client, shards=N, out=DIR)`` cuts a sweep into N shards
(the contiguous blocks of ``eostab sweep --shard I/N``), runs each as one Dask
task, ``eostab.sweep(..., shard=(I, N))`` on a worker, brings the shard's
``sweep.json`` and ``results.jsonl`` back to the client as bytes (no shared
output folder is needed), writes them to ``DIR/shards/I/`` and merges them
into ``DIR`` with the engine's ``merge``. The merged ``results.jsonl`` is
byte-identical to ``eostab sweep`` on one machine: run i's parameters and
noise come from the sweep seed and i alone.

The workers read the sweep file and its scenario (and any file the scenario
names) at the path given, resolved from their working directory: on a
cluster, a shared file system or the same checkout on every worker.
"""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Tuple, Union

import eostab

__all__ = ["sweep", "run_shard"]


def run_shard(sweep_file: str, index: int, count: int, jobs: int = 1) -> Tuple[int, bytes, bytes]:
    """Run shard ``index`` of ``count`` on this machine into a temporary folder.

    Returns ``(index, sweep.json bytes, results.jsonl bytes)``. This is the
    Dask task; it is a plain function, so it also runs without Dask.
    """
    with tempfile.TemporaryDirectory(prefix="eostab-shard-") as tmp:
        out = os.path.join(tmp, "shard")
        eostab.sweep(sweep_file, out=out, jobs=jobs, shard=(index, count), figures=False)
        with open(os.path.join(out, "sweep.json"), "rb") as f:
            manifest = f.read()
        with open(os.path.join(out, "results.jsonl"), "rb") as f:
            results = f.read()
    return index, manifest, results


def _write_atomic(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + f".tmp.{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _complete(folder: Path, manifest: Dict[str, Any]) -> bool:
    """Whether ``folder`` already holds this shard, complete (for resume)."""
    try:
        with open(folder / "sweep.json", "rb") as f:
            have = json.loads(f.read())
        with open(folder / "results.jsonl", "rb") as f:
            lines = f.read().split(b"\n")
    except (OSError, ValueError):
        return False
    if have.get("hash") != manifest["hash"] or have.get("shard") != manifest["shard"]:
        return False
    expect = manifest["shard"]["end"] - manifest["shard"]["begin"]
    return lines[-1] == b"" and len(lines) - 1 == expect


def sweep(
    sweep_file: Union[str, os.PathLike],
    client: Any,
    *,
    shards: Optional[int] = None,
    out: Union[None, str, os.PathLike] = None,
    jobs: int = 1,
    figures: bool = False,
    resume: bool = False,
    on_shard: Optional[Callable[[int, int], None]] = None,
) -> Dict[str, Any]:
    """Run a sweep as ``shards`` Dask tasks on ``client``'s cluster and merge it into ``out``.

    sweep_file: the sweep (TOML), validated here before anything is submitted.
    client: a ``dask.distributed.Client``.
    shards: number of tasks (default: the cluster's total worker threads; at
        most the number of runs).
    out: the merged folder (default ``results/sweeps/NAME``, as ``eostab sweep``);
        the shards are kept in ``OUT/shards/I``.
    jobs: engine threads per task (1 suits one task per worker thread).
    resume: skip shards already complete in ``OUT/shards``.
    on_shard(index, done): called on the client as each shard arrives.

    Returns ``{"out_dir", "shards", "runs", "submitted", "summary"}``.
    """
    path = os.fspath(sweep_file)
    spec = eostab.Sweep(path)  # a bad sweep file fails here, before any task
    if shards is None:
        shards = sum(client.nthreads().values()) or 1
    if not isinstance(shards, int) or isinstance(shards, bool) or shards < 1:
        raise ValueError(f"shards: expected a positive number of shards (got {shards!r})")
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 0:
        raise ValueError(f"jobs: expected 0 (one thread per core) or a positive count (got {jobs!r})")
    shards = max(1, min(shards, spec.runs))
    out_dir = Path(out) if out is not None else Path("results") / "sweeps" / spec.name
    if out_dir.exists() and not out_dir.is_dir():
        raise eostab.OutputError(f"{out_dir}: output path exists and is not a directory")
    root = out_dir / "shards"
    folders: List[Path] = [root / str(i) for i in range(shards)]
    todo = [i for i in range(shards) if not (resume and _complete(folders[i], spec.manifest((i, shards))))]

    from dask.distributed import as_completed  # imported here: `import eostab` needs no Dask

    futures = [
        client.submit(run_shard, path, i, shards, jobs, key=f"eostab-shard-{spec.hash}-{i}-of-{shards}", pure=False)
        for i in todo
    ]
    done = 0
    try:
        for future in as_completed(futures):
            index, manifest, results = future.result()
            folders[index].mkdir(parents=True, exist_ok=True)
            _write_atomic(folders[index] / "results.jsonl", results)
            _write_atomic(folders[index] / "sweep.json", manifest)
            done += 1
            if on_shard is not None:
                on_shard(index, done)
    except BaseException:
        for f in futures:
            f.cancel()
        raise
    summary = eostab.merge([str(f) for f in folders], str(out_dir), figures=figures)
    return {"out_dir": str(out_dir), "shards": shards, "runs": spec.runs, "submitted": len(todo), "summary": summary}
