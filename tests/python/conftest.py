"""pytest set-up for the eostab Python suite (docs/python.md).

Run from the repository root with Debian's interpreter, against a build made
with -DEOSTAB_PYTHON=ON (.ci/python.sh does both):

    EOSTAB_BUILD=build /usr/bin/python3 -m pytest tests/python

EOSTAB_BUILD (default: build) is the CMake build folder; its python/ folder
holds the package and its eostab binary is the CLI the tests compare with.

With EOSTAB_TEST_INSTALLED=1 the suite tests the package the interpreter has
installed (a wheel pip installed into a venv, .ci/python.sh) instead: nothing
of the checkout or the build folder is put on sys.path, and the import is
checked to come from outside both. The CLI is still EOSTAB_BUILD's.
"""

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BUILD = Path(os.environ.get("EOSTAB_BUILD", ROOT / "build")).resolve()
PACKAGE_DIR = BUILD / "python"
CLI = BUILD / "eostab"
SCENARIOS = ROOT / "scenarios"
DATA = Path(__file__).resolve().parent / "data"
PAPER_SCENARIOS = ["step", "step-disturbed", "sine-disturbed"]

INSTALLED = os.environ.get("EOSTAB_TEST_INSTALLED") == "1"

if INSTALLED:
    # The installed package: neither the sources (python/) nor the build's package may be importable.
    for entry in [os.getcwd()] + sys.path + os.environ.get("PYTHONPATH", "").split(os.pathsep):
        if entry and (Path(entry).resolve() in (ROOT, ROOT / "python", PACKAGE_DIR)):
            raise RuntimeError(f"EOSTAB_TEST_INSTALLED=1, but {entry} is on sys.path or is the working folder")
else:
    if not (PACKAGE_DIR / "eostab" / "__init__.py").exists():
        raise RuntimeError(f"{PACKAGE_DIR}/eostab not found: configure with -DEOSTAB_PYTHON=ON and build _eostab "
                           f"(or set EOSTAB_BUILD to such a build folder)")
    sys.path.insert(0, str(PACKAGE_DIR))
    # Subprocesses (Dask workers, notebook kernels, the examples) find the same package.
    os.environ["PYTHONPATH"] = os.pathsep.join([str(PACKAGE_DIR)] + [p for p in [os.environ.get("PYTHONPATH")] if p])
os.environ["PATH"] = os.pathsep.join([str(BUILD), os.environ.get("PATH", "")])


def run_cli(*args, check=True, cwd=None):
    """Run the built `eostab` binary; returns the CompletedProcess (text)."""
    p = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True, cwd=cwd)
    if check and p.returncode != 0:
        raise AssertionError(f"eostab {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
    return p


@pytest.fixture(scope="session")
def cli():
    if not CLI.exists():
        pytest.fail(f"{CLI} not built (target eostab_cli)")
    return run_cli


@pytest.fixture(scope="session")
def cli_runs(tmp_path_factory):
    """`eostab run` of each paper scenario: {name: output folder}."""
    out = {}
    for name in PAPER_SCENARIOS:
        d = tmp_path_factory.mktemp(f"cli-{name}")
        run_cli("run", SCENARIOS / f"{name}.toml", "--out", d, "--jobs", "2")
        out[name] = d
    return out
