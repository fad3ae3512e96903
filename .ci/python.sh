#!/usr/bin/env bash
# The Python stage: builds the module (-DEOSTAB_PYTHON=ON) and the eostab CLI in
# their own build folder (the module needs the library as position-independent
# code, which the Release stage's build does not use; ccache shares the compile
# work), checks `cmake --install` of the package, and runs the pytest suite
# tests/python with Debian's /usr/bin/python3: the CLI comparisons, the Dask
# LocalCluster, the GNU parallel recipe and the notebook examples/python/paper.ipynb.
# Installs its Debian packages when missing (idempotent).
#
#   bash .ci/python.sh
#   EOSTAB_PY_BUILD=/tmp/bp bash .ci/python.sh -k dask     # extra arguments go to pytest
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOSTAB_PY_BUILD:-$root/build-python}"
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

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DEOSTAB_PYTHON=ON -DPython_EXECUTABLE="$python" \
  -DEOSTAB_BUILD_TESTS=OFF -DEOSTAB_BUILD_BENCH=OFF \
  -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache > /dev/null
cmake --build "$build" -j "$jobs" --target _eostab eostab_cli

# The installed package: into a scratch prefix, imported from there alone.
prefix="$(mktemp -d /tmp/eostab-pyinstall.XXXXXX)"
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" --component python > /dev/null
pydir="$(sed -n 's/^EOSTAB_PYTHON_INSTALL_DIR:STRING=//p' "$build/CMakeCache.txt")"
(cd / && PYTHONPATH="$prefix/$pydir" "$python" -c '
import sys, eostab, eostab.dask
assert eostab.__file__.startswith(sys.argv[1]), eostab.__file__
run = eostab.simulate(sys.argv[2], jobs=1)
print("python.sh: installed package", eostab.__file__, "runs:", run)' "$prefix" "$root/scenarios/step.toml")
ls "$prefix/$pydir/eostab"

cd "$root"
EOSTAB_BUILD="$build" "$python" -m pytest tests/python -q -rs "$@"
