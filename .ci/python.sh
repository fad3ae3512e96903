#!/usr/bin/env bash
# The Python stage: the module (-DEOSTAB_PYTHON=ON) and the eostab CLI of the
# Release stage's build folder (configured with the module; only what is out of
# date is built), or of a folder of its own (build-python) when that build
# lacks the module. Then the package as a Python user installs it: a wheel
# (pip wheel over pyproject.toml + setup.py, which builds the target _eostab in
# that same folder: no second compile), installed into a fresh venv
# (--system-site-packages, for Debian's numpy, pandas and dask), and the pytest
# suite tests/python run with the venv's interpreter against the INSTALLED
# package from a folder outside the checkout (EOSTAB_TEST_INSTALLED=1: nothing
# of the sources or the build on sys.path): the CLI comparisons, the Dask
# LocalCluster, the GNU parallel recipe and the notebook examples/python/paper.ipynb.
# Installs its Debian packages when missing (idempotent).
#
#   bash .ci/python.sh
#   EOSTAB_PY_BUILD=/tmp/bp bash .ci/python.sh -k dask     # extra arguments go to pytest
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
release_build="${EOSTAB_BUILD:-$root/build}"
if [[ -n "${EOSTAB_PY_BUILD:-}" ]]; then
  build="$EOSTAB_PY_BUILD"
elif grep -qx 'EOSTAB_PYTHON:BOOL=ON' "$release_build/CMakeCache.txt" 2> /dev/null; then
  build="$release_build"
else
  build="$root/build-python"
fi
jobs="${EOSTAB_JOBS:-2}"
python=/usr/bin/python3

need=()
for pkg in g++ cmake make ccache libtomlplusplus-dev libcli11-dev nlohmann-json3-dev pybind11-dev python3-dev \
  python3-pytest python3-numpy python3-pandas python3-matplotlib python3-scipy python3-distributed python3-nbclient \
  python3-nbconvert python3-ipykernel mypy parallel python3-pip python3-setuptools python3-wheel python3-venv; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if ((${#need[@]})); then
  echo "python.sh: installing ${need[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

if ! grep -qx 'EOSTAB_PYTHON:BOOL=ON' "$build/CMakeCache.txt" 2> /dev/null; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DEOSTAB_PYTHON=ON -DPython_EXECUTABLE="$python" \
    -DEOSTAB_BUILD_TESTS=OFF -DEOSTAB_BUILD_BENCH=OFF \
    -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache > /dev/null
fi
echo "python.sh: build folder $build"
cmake --build "$build" -j "$jobs" --target _eostab eostab_cli

scratch="$(mktemp -d /tmp/eostab-wheel.XXXXXX)"
trap 'rm -rf "$scratch"' EXIT

# `cmake --install` of the package (the other documented way in), into a
# scratch prefix, imported from there alone.
prefix="$scratch/prefix"
# The package and the program's data (the scenarios): paper() finds them from
# the module's installed folder, never from this source tree.
cmake --install "$build" --prefix "$prefix" --component python > /dev/null
cmake --install "$build" --prefix "$prefix" --component eostab_runtime > /dev/null
pydir="$(sed -n 's/^EOSTAB_PYTHON_INSTALL_DIR:STRING=//p' "$build/CMakeCache.txt")"
if grep -rlaF "$root" "$prefix/$pydir" > /dev/null; then
  grep -rlaF "$root" "$prefix/$pydir" >&2
  echo "python.sh: the installed package names the source folder" >&2
  exit 1
fi
(cd / && PYTHONPATH="$prefix/$pydir" "$python" -c '
import sys, eostab, eostab.dask
assert eostab.__file__.startswith(sys.argv[1]), eostab.__file__
run = eostab.simulate(sys.argv[2], jobs=1)
print("python.sh: installed package", eostab.__file__, "runs:", run)
p = eostab.paper(jobs=2)
print("python.sh: installed paper():", p["held"], "of", p["total"], "claims held")
assert p["total"] > 0' "$prefix" "$root/scenarios/step.toml")

# The wheel, from the build folder's module (setup.py builds the target _eostab
# there, which is up to date: it only copies it), installed into a fresh venv.
# The venv has no pip of its own (--without-pip: Debian's pip, seen through
# --system-site-packages, installs into the venv), offline (--no-index).
start=$SECONDS
EOSTAB_CMAKE_BUILD_DIR="$build" EOSTAB_JOBS="$jobs" "$python" -m pip wheel --no-build-isolation --no-deps --no-index \
  --quiet --wheel-dir "$scratch/dist" "$root"
wheel=("$scratch"/dist/eostab-*.whl)
"$python" -m venv --system-site-packages --without-pip "$scratch/venv"
venv_python="$scratch/venv/bin/python"
"$venv_python" -m pip install --no-deps --no-index --quiet "${wheel[0]}"
# The notebook's "python3" kernel is the venv's interpreter (Debian's kernelspec runs /usr/bin/python3).
"$venv_python" -m ipykernel install --sys-prefix > /dev/null
echo "python.sh: $(basename "${wheel[0]}") built and installed into a fresh venv in $((SECONDS - start)) s"
site="$("$venv_python" -c 'import sysconfig; print(sysconfig.get_path("platlib"))')"
if grep -rlaF "$root" "$site/eostab" > /dev/null; then
  grep -rlaF "$root" "$site/eostab" >&2
  echo "python.sh: the installed package names the source folder" >&2
  exit 1
fi

# The suite, from outside the checkout, against the installed package.
mkdir "$scratch/work"
cd "$scratch/work"
EOSTAB_BUILD="$build" EOSTAB_TEST_INSTALLED=1 "$venv_python" -m pytest "$root/tests/python" -c "$root/tests/python/pytest.ini" \
  -q -rs "$@"
