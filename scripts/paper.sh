#!/usr/bin/env bash
# The main job: install what is missing, build, and reproduce the paper.
# Usage: scripts/paper.sh [eostab paper options, e.g. --out DIR]
# Every option that matters is given explicitly (the cache of build/ keeps
# whatever the last configure set; scripts/test.sh sets its own, explicitly too).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${EOSTAB_BUILD:-build}"
scripts/deps.sh
launcher=()
if command -v ccache > /dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DEOSTAB_BUILD_TESTS=OFF -DEOSTAB_BUILD_BENCH=OFF -DEOSTAB_UNITY_BUILD=ON \
  -DEOSTAB_SANITIZE=OFF -DEOSTAB_FUZZ=OFF "${launcher[@]}" > /dev/null
cmake --build "$build" -j"$(nproc)" --target eostab_cli
case "$build" in
  /*) exe="$build/eostab" ;;
  *) exe="./$build/eostab" ;;
esac
exec "$exe" paper "$@"
