#!/usr/bin/env bash
# The whole test suite: install what is missing, build everything (warnings are
# errors), run the GoogleTest suite under CTest, then the same suite under
# AddressSanitizer + UndefinedBehaviorSanitizer, the scenario-loader fuzzer for
# 60 s, and the Cortex-M4F firmware image under QEMU.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=$(nproc)
scripts/deps.sh
echo "== build and unit/integration tests (Release)"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build build -j"$jobs"
ctest --test-dir build --output-on-failure -j"$jobs"
for stage in .ci/sanitize.sh .ci/fuzz.sh .ci/firmware.sh .ci/browser.sh; do
  echo "== $stage"
  bash "$stage"
done
echo "== all test stages passed"
