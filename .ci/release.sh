#!/usr/bin/env bash
# The Release stage: configure with every option that matters given explicitly
# (a build/ configured by scripts/paper.sh with the tests off must not make
# this stage test nothing), build everything (warnings are errors), run the
# whole suite. ctest fails when it finds no test (--no-tests=error). The
# Python module is part of "everything": .ci/python.sh and .ci/slurm.sh use
# this build folder.
#
#   bash .ci/release.sh
#   EOSTAB_BUILD=/tmp/b EOSTAB_JOBS=2 bash .ci/release.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOSTAB_BUILD:-$root/build}"
jobs="${EOSTAB_JOBS:-$(nproc)}"
launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
# The Python module too (-DEOSTAB_PYTHON=ON, Debian's /usr/bin/python3): the
# Python, Slurm and downstream stages reuse this one build instead of compiling
# the library again (issue 8: one build for the stages that can share it).
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DEOSTAB_BUILD_TESTS=ON -DEOSTAB_BUILD_BENCH=ON \
  -DEOSTAB_SANITIZE=OFF -DEOSTAB_FUZZ=OFF -DEOSTAB_PYTHON=ON -DPython_EXECUTABLE=/usr/bin/python3 -DEOSTAB_UNITY_BUILD=ON \
  -DEOSTAB_TESTS_OPT=-O1 "${launcher[@]}" > /dev/null
cmake --build "$build" -j"$jobs"
ctest --test-dir "$build" --output-on-failure --no-tests=error -j"$jobs"
