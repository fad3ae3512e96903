#!/usr/bin/env bash
# The whole test suite, and exactly what CI runs (.ci/run): install what is
# missing, then every stage of .ci/stages in order (Release build and tests,
# ASan+UBSan, the fuzzers, the firmware under QEMU), each timed; the table of
# stage wall times is printed at the end, also when a stage fails (the run
# stops there and exits with its status).
#
#   scripts/test.sh
#   EOSTAB_CI_STAGES=my-stages.txt scripts/test.sh   # another stage list (same format)
set -euo pipefail
cd "$(dirname "$0")/.."
stages_file="${EOSTAB_CI_STAGES:-.ci/stages}"
scripts/deps.sh

stages=()
while IFS= read -r line || [[ -n "$line" ]]; do
  line="${line%%#*}"
  read -r stage _ <<< "$line" || true
  [[ -n "${stage:-}" ]] && stages+=("$stage")
done < "$stages_file"

names=()
times=()
results=()
status=0
fmt() { printf '%d min %02d s' $(($1 / 60)) $(($1 % 60)); }
start_all=$(date +%s)
for stage in "${stages[@]}"; do
  echo "== $stage"
  t0=$(date +%s)
  set +e
  bash "$stage"
  rc=$?
  set -e
  names+=("$stage")
  times+=($(($(date +%s) - t0)))
  if ((rc == 0)); then
    results+=("ok")
  else
    results+=("FAILED (exit $rc)")
    status=$rc
    break
  fi
done
total=$(($(date +%s) - start_all))

echo
echo "== stage wall times"
width=5
for n in "${stages[@]}"; do ((${#n} > width)) && width=${#n}; done
for i in "${!names[@]}"; do
  printf '  %-*s  %12s  %s\n' "$width" "${names[$i]}" "$(fmt "${times[$i]}")" "${results[$i]}"
done
for ((i = ${#names[@]}; i < ${#stages[@]}; ++i)); do
  printf '  %-*s  %12s  %s\n' "$width" "${stages[$i]}" "-" "not run"
done
printf '  %-*s  %12s\n' "$width" "total" "$(fmt "$total")"
if ((status == 0)); then
  echo "== all test stages passed"
else
  echo "== a test stage failed"
fi
exit "$status"
