#!/usr/bin/env bash
# The main job: install what is missing, build, and reproduce the paper.
# Usage: scripts/paper.sh [eostab paper options, e.g. --out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DEOSTAB_BUILD_TESTS=OFF -DEOSTAB_BUILD_BENCH=OFF > /dev/null
cmake --build build -j"$(nproc)" --target eostab_cli
exec ./build/eostab paper "$@"
