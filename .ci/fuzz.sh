#!/usr/bin/env bash
# Build the scenario-loader fuzzer with clang (libFuzzer + ASan + UBSan) in its
# own build directory and run it for 60 s on a seed corpus of the shipped
# scenarios. Fails on a crash, a sanitizer report, a timeout (hang), an
# uncaught exception or an accepted scenario that breaks a validation
# invariant (see fuzz/fuzz_scenario.cpp). Installs what it needs (idempotent).
#
#   bash .ci/fuzz.sh                       # from anywhere
#   EOSTAB_FUZZ_SECONDS=600 bash .ci/fuzz.sh
#   EOSTAB_FUZZ_BUILD=/tmp/bf bash .ci/fuzz.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOSTAB_FUZZ_BUILD:-$root/build-fuzz}"
jobs="${EOSTAB_JOBS:-2}"
seconds="${EOSTAB_FUZZ_SECONDS:-60}"

need=()
for pkg in clang libclang-rt-14-dev cmake make pkg-config libtomlplusplus-dev libcli11-dev nlohmann-json3-dev libcpp-httplib-dev; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if ((${#need[@]})); then
  echo "fuzz.sh: installing ${need[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DEOSTAB_FUZZ=ON -DEOSTAB_BUILD_TESTS=OFF -DEOSTAB_BUILD_BENCH=OFF
cmake --build "$build" -j "$jobs" --target fuzz_scenario

# A fresh working corpus each run, seeded from the shipped scenarios and the
# hand-written seeds, so the source tree never collects fuzzer output.
corpus="$build/fuzz-corpus"
artifacts="$build/fuzz-artifacts"
rm -rf "$corpus" "$artifacts"
mkdir -p "$corpus" "$artifacts"
cp "$root"/scenarios/*.toml "$root"/fuzz/seeds/*.toml "$corpus"/

# Dictionary: every key, type and choice of the key table (via the generated
# docs/scenario-format.md) plus TOML punctuation.
dict="$build/scenario.dict"
{
  for tok in '[' ']' '[[' ']]' '=' '"' '.' '#set ' 'true' 'false' 'inf' 'nan' '-inf' '1e-4' '0x1' '1_000'; do
    printf '"%s"\n' "${tok//\"/\\\"}"
  done
  echo '"\x0A"'
  {
    grep -o '`[^`]*`' "$root/docs/scenario-format.md" | tr -d '`'
    grep -o 'one of: [^|]*' "$root/docs/scenario-format.md" | sed 's/one of: //' | tr ',' '\n' | sed 's/^ *//;s/ *$//'
  } | LC_ALL=C grep -v '[^ -~]' | grep -v '^$' | sort -u | sed 's/\\/\\\\/g; s/"/\\"/g; s/.*/"&"/'
} > "$dict"

log="$build/fuzz.log"
set +e
(cd "$build" && ./fuzz/fuzz_scenario -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
  -dict="$dict" -artifact_prefix="$artifacts/" -print_final_stats=1 "$corpus") >"$log" 2>&1
rc=$?
set -e

execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)"
crashes="$(find "$artifacts" -type f | wc -l)"
echo "fuzz.sh: ${seconds} s, ${execs:-?} executions, ${crashes} crash/timeout/leak artifacts, exit ${rc}"
if ((rc != 0 || crashes != 0)); then
  tail -n 60 "$log"
  echo "fuzz.sh: FAILED; reproduce with: $build/fuzz/fuzz_scenario $artifacts/<file>"
  exit 1
fi
grep -E '^#[0-9]+ +DONE|stat::' "$log" || true
