"""Build of the Python package eostab (docs/python.md#install): setuptools drives CMake.

    /usr/bin/python3 -m venv --system-site-packages .venv && .venv/bin/python -m pip install --no-build-isolation .

pyproject.toml declares the project; this file only adds what setuptools cannot
say in it: the version, read from the project's single source (CMakeLists.txt,
``project(eostab VERSION X.Y.Z)``), and the extension ``eostab._eostab``, built
by the project's own CMake (target ``_eostab``, -DEOSTAB_PYTHON=ON) rather than
by setuptools' compiler, so it is the same module ``cmake --build`` makes.

Environment:
  EOSTAB_CMAKE_BUILD_DIR  the CMake build folder (default: build-pip/ in the source
                          tree, kept, so a second install compiles only what
                          changed). An existing folder configured with
                          -DEOSTAB_PYTHON=ON is used as it is (only the target
                          _eostab is built: CI reuses the Release build); an empty
                          or missing one is configured for the module alone. At
                          the depth of build/, so that with CCACHE_BASEDIR set
                          ccache finds build/'s objects (the same relative paths).
  EOSTAB_CCACHE           "0" to compile without ccache (default: ccache when found).
  EOSTAB_JOBS             parallel compile jobs (default: the CPU count).
  EOSTAB_CMAKE_ARGS       extra arguments of the configure step (split on spaces).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build import build
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

ROOT = Path(__file__).resolve().parent
# What eostab.paper() and the log formats read, shipped inside the package
# (eostab/data/...; python/src/report.cpp looks there before the cmake --install layout).
DATA_FOLDERS = ("scenarios", "log-formats")


def project_version() -> str:
    """The version of `project(eostab VERSION X.Y.Z ...)` in CMakeLists.txt (the one source)."""
    text = (ROOT / "CMakeLists.txt").read_text(encoding="utf-8")
    m = re.search(r"^project\(\s*eostab\s+VERSION\s+(\d+\.\d+\.\d+)\b", text, re.MULTILINE)
    if not m:
        raise RuntimeError("CMakeLists.txt: no `project(eostab VERSION X.Y.Z` line to take the version from")
    return m.group(1)


def cache_value(build_dir: Path, name: str) -> str | None:
    cache = build_dir / "CMakeCache.txt"
    if not cache.is_file():
        return None
    for line in cache.read_text(encoding="utf-8", errors="replace").splitlines():
        key, _, value = line.partition("=")
        if key.split(":", 1)[0] == name:
            return value
    return None


# The CMake build folder of `pip install .`, and setuptools' scratch folder inside it (not build/,
# the CMake build folder of the docs).
PIP_BUILD = ROOT / "build-pip"


class BuildFolder(build):
    def initialize_options(self) -> None:
        super().initialize_options()
        self.build_base = str(PIP_BUILD / "setuptools")


class CMakeExtension(Extension):
    def __init__(self, name: str, target: str) -> None:
        super().__init__(name, sources=[])
        self.target = target


class CMakeBuild(build_ext):
    """Configure (when needed) and build the CMake target, then copy the module where setuptools wants it."""

    def build_extension(self, ext: Extension) -> None:
        assert isinstance(ext, CMakeExtension)
        env_dir = os.environ.get("EOSTAB_CMAKE_BUILD_DIR")
        build_dir = Path(env_dir).resolve() if env_dir else PIP_BUILD
        build_dir.mkdir(parents=True, exist_ok=True)
        cmake = shutil.which("cmake")
        if cmake is None:
            raise RuntimeError("eostab: building the module needs CMake >= 3.25 (Debian: apt-get install cmake)")
        jobs = os.environ.get("EOSTAB_JOBS") or str(os.cpu_count() or 1)

        python_on = cache_value(build_dir, "EOSTAB_PYTHON")
        if python_on is None:  # a new folder: the module alone
            args = [
                cmake, "-S", str(ROOT), "-B", str(build_dir),
                "-DCMAKE_BUILD_TYPE=Release",
                "-DEOSTAB_PYTHON=ON",
                "-DEOSTAB_BUILD_TESTS=OFF",
                "-DEOSTAB_BUILD_BENCH=OFF",
                f"-DPython_EXECUTABLE={sys.executable}",
            ]
            if os.environ.get("EOSTAB_CCACHE", "1") != "0" and shutil.which("ccache"):
                args += ["-DCMAKE_CXX_COMPILER_LAUNCHER=ccache", "-DCMAKE_C_COMPILER_LAUNCHER=ccache"]
            args += os.environ.get("EOSTAB_CMAKE_ARGS", "").split()
            self.announce("eostab: " + " ".join(args), level=2)
            subprocess.run(args, check=True)
        elif python_on.upper() not in ("ON", "1", "TRUE", "YES"):
            raise RuntimeError(f"eostab: {build_dir} is configured without the module; "
                               f"configure it with -DEOSTAB_PYTHON=ON or use another EOSTAB_CMAKE_BUILD_DIR")
        subprocess.run([cmake, "--build", str(build_dir), "--target", ext.target, "-j", jobs], check=True)

        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        built = build_dir / "python" / "eostab" / ("_eostab" + suffix)
        if not built.is_file():
            found = sorted(p.name for p in (build_dir / "python" / "eostab").glob("_eostab*"))
            raise RuntimeError(f"eostab: {built} not found (the build folder has {found or 'no module'}): "
                               f"it was configured for another interpreter than {sys.executable}")
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, dest)


class BuildPy(build_py):
    """The pure-Python files, and the data folders copied to eostab/data/."""

    def run(self) -> None:
        super().run()
        for folder in DATA_FOLDERS:
            src = ROOT / folder
            dst = Path(self.build_lib) / "eostab" / "data" / folder
            if dst.exists():
                shutil.rmtree(dst)
            shutil.copytree(src, dst, ignore=shutil.ignore_patterns("*~", "*.swp", ".*"))


setup(
    version=project_version(),
    ext_modules=[CMakeExtension("eostab._eostab", target="_eostab")],
    cmdclass={"build": BuildFolder, "build_ext": CMakeBuild, "build_py": BuildPy},
)
