#!/usr/bin/env bash
# The Python stage: the module (-DEOSTAB_PYTHON=ON) and the eostab CLI of the
# Release stage's build folder (configured with the module; only what is out of
# date is built), or of a folder of its own (build-python) when that build
# lacks the module; checks `cmake --install` of the package, and runs the pytest suite
# tests/python with Debian's /usr/bin/python3: the CLI comparisons, the Dask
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
  python3-pytest python3-numpy python3-pandas python3-matplotlib python3-distributed python3-nbclient \
  python3-nbconvert python3-ipykernel mypy parallel; do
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

# The installed package: into a scratch prefix, imported from there alone.
prefix="$(mktemp -d /tmp/eostab-pyinstall.XXXXXX)"
trap 'rm -rf "$prefix"' EXIT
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
ls "$prefix/$pydir/eostab"

cd "$root"
EOSTAB_BUILD="$build" "$python" -m pytest tests/python -q -rs "$@"
