"""The cluster recipes of docs/sweeps.md are the tested files, and the GNU parallel one runs."""

import hashlib
import re
import shutil
import subprocess

import pytest

from conftest import DATA, ROOT, run_cli

DOC = ROOT / "docs" / "sweeps.md"
SBATCH = ROOT / "examples" / "cluster" / "sweep.sbatch"
PARALLEL = ROOT / "examples" / "cluster" / "sweep-parallel.sh"
SWEEP = DATA / "mini-sweep.toml"


def bash_blocks(text):
    return re.findall(r"```bash\n(.*?)```", text, flags=re.S)


def test_the_docs_show_the_scripts_verbatim():
    blocks = bash_blocks(DOC.read_text())
    assert SBATCH.read_text() in blocks
    assert PARALLEL.read_text() in blocks
    docs = DOC.read_text()
    assert "sbatch --array=0-15 --wait examples/cluster/sweep.sbatch scenarios/robustness.toml shards" in docs
    # the Slurm stage submits the same file the same way
    stage = (ROOT / ".ci" / "slurm.sh").read_text()
    assert 'sbatch --array=0-$((shards - 1)) --cpus-per-task=1 --wait "$root/examples/cluster/sweep.sbatch"' in stage


@pytest.mark.skipif(shutil.which("parallel") is None, reason="GNU parallel is not installed (apt-get install parallel)")
def test_gnu_parallel_recipe_equals_one_machine(tmp_path):
    single = tmp_path / "single"
    run_cli("sweep", SWEEP, "--jobs", "2", "--out", single, "--no-figures")
    out = tmp_path / "par"
    p = subprocess.run(["bash", str(PARALLEL), str(SWEEP), str(out), "5", "2"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert sorted(d.name for d in (out / "shards").iterdir()) == ["0", "1", "2", "3", "4"]
    for f in ("results.jsonl", "sweep.json", "summary.json"):
        assert (out / f).read_bytes() == (single / f).read_bytes(), f
    print(f"\nGNU parallel: 5 shards, results.jsonl sha256 "
          f"{hashlib.sha256((out / 'results.jsonl').read_bytes()).hexdigest()}")
    # A second run resumes every shard: nothing is recomputed, the same result.
    p = subprocess.run(["bash", str(PARALLEL), str(SWEEP), str(out), "5", "2"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.count("0 computed") == 5
    assert (out / "results.jsonl").read_bytes() == (single / "results.jsonl").read_bytes()


def test_the_parallel_recipe_refuses_missing_arguments():
    p = subprocess.run(["bash", str(PARALLEL)], capture_output=True, text=True)
    assert p.returncode != 0 and "usage: sweep-parallel.sh SWEEP.toml OUT" in p.stderr
