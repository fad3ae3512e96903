"""The package as pip installs it (pyproject.toml, setup.py): one version, numpy required and said so,
the installed files (docs/python.md#install). .ci/python.sh runs the suite against a wheel installed
into a fresh venv with EOSTAB_TEST_INSTALLED=1; the tests marked so run only there."""

import importlib.metadata
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import eostab
from conftest import INSTALLED, ROOT, SCENARIOS, run_cli

installed_only = pytest.mark.skipif(not INSTALLED, reason="the installed wheel (EOSTAB_TEST_INSTALLED=1, .ci/python.sh)")


def cmake_version():
    m = re.search(r"^project\(\s*eostab\s+VERSION\s+(\d+\.\d+\.\d+)\b", (ROOT / "CMakeLists.txt").read_text(),
                  re.MULTILINE)
    assert m, "CMakeLists.txt: project(eostab VERSION ...)"
    return m.group(1)


def test_one_version_everywhere():
    """CMakeLists.txt's project() is the one source: the module's __version__ (version.hpp's version()),
    the CLI's --version and the wheel's metadata (setup.py reads the same line) all say it."""
    v = cmake_version()
    assert eostab.__version__ == v
    assert run_cli("--version").stdout.startswith(f"eostab {v} (git ")
    if INSTALLED:
        assert importlib.metadata.version("eostab") == v


BLOCK_NUMPY = """
import importlib.abc, sys

class NoNumpy(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "numpy" or name.startswith("numpy."):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
        return None

sys.meta_path.insert(0, NoNumpy())
try:
    import eostab
except ImportError as e:
    print(type(e).__name__)
    print(e)
    print(type(e.__cause__).__name__)
else:
    print("imported")
"""


def test_import_without_numpy_says_what_to_install():
    p = subprocess.run([sys.executable, "-c", BLOCK_NUMPY], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    kind, message, cause = p.stdout.splitlines()
    assert kind == "ImportError" and cause == "ModuleNotFoundError"
    exe = sys.executable
    assert message == (f"eostab requires numpy, which this interpreter ({exe}) cannot import: install it with "
                       f"`{exe} -m pip install numpy` (Debian's python3: `apt-get install python3-numpy`)")


@installed_only
def test_the_installed_package_is_the_venvs():
    here = Path(eostab.__file__).resolve()
    assert sys.prefix != sys.base_prefix, "not a venv"
    assert here.is_relative_to(Path(sys.prefix).resolve()), here
    assert not here.is_relative_to(ROOT), here
    assert here.parent.name == "eostab" and here.parent.parent.name == "site-packages"
    assert Path(os.getcwd()).resolve() != ROOT and not Path(os.getcwd()).resolve().is_relative_to(ROOT)
    # numpy is required; pandas and Dask are extras (to_pandas, eostab.dask).
    assert importlib.metadata.requires("eostab") == ["numpy", "distributed ; extra == 'dask'",
                                                    "pandas ; extra == 'pandas'", "matplotlib ; extra == 'plot'",
                                                    "scipy ; extra == 'scipy'"]
    # Nothing of the build tree: no locator naming the checkout.
    assert not (here.parent / "eostab-data-dir.txt").exists()
    files = {Path(f).as_posix() for f in importlib.metadata.files("eostab")}
    for f in ("eostab/__init__.py", "eostab/_pythonic.py", "eostab/_results.py", "eostab/dask.py", "eostab/plot.py",
              "eostab/_eostab.pyi",
              "eostab/py.typed"):
        assert f in files, f
    assert any(re.fullmatch(r"eostab/_eostab\.cpython-\d+-.*\.so", f) for f in files)


@installed_only
def test_the_wheel_carries_the_scenarios_paper_reads():
    data = Path(eostab.__file__).parent / "data" / "scenarios"
    shipped = sorted(p.relative_to(data).as_posix() for p in data.rglob("*") if p.is_file())
    source = sorted(p.relative_to(SCENARIOS).as_posix() for p in SCENARIOS.rglob("*") if p.is_file())
    assert shipped == source and "paper.toml" in shipped and "profiles/uav-vibration.csv" in shipped
    for rel in shipped:
        assert (data / rel).read_bytes() == (SCENARIOS / rel).read_bytes(), rel
    logs = Path(eostab.__file__).parent / "data" / "log-formats"
    assert sorted(p.name for p in logs.glob("*.toml")) == sorted(p.name for p in (ROOT / "log-formats").glob("*.toml"))
