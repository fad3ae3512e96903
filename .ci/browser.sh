#!/usr/bin/env bash
# The page of `eostab serve` in a real browser (docs/serve.md, "Tests"):
# Debian's Chromium, headless, driven by Playwright (playwright-core from npm,
# never a downloaded browser). Installs what it needs (idempotent): chromium
# from Debian, the page's npm packages from web/package-lock.json (`npm ci`,
# only when the lock changed). Then:
#   1. web/dist (committed, embedded in the binary) is what web/src builds to
#   2. the browser test (web/test/browser.test.mjs): screenshots and
#      results.json in $build/browser-artifacts, and the latency table (the
#      targets measured and reported, not asserted: EOSTAB_LATENCY_ASSERT=idle
#      asserts them on an idle machine, =strict always; docs/serve.md "Latency")
#   3. a short bounded load test (4 clients, 5 s; the 30 s figures are in
#      docs/performance.md)
#
#   bash .ci/browser.sh
#   EOSTAB_BUILD=/tmp/b EOSTAB_LOAD_SECONDS=30 bash .ci/browser.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOSTAB_BUILD:-$root/build}"
artifacts="$build/browser-artifacts"
load_seconds="${EOSTAB_LOAD_SECONDS:-5}"

need=()
for pkg in chromium; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if ((${#need[@]})); then
  echo "browser.sh: installing ${need[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}"
fi
node_major="$(node -p 'process.versions.node.split(".")[0]' 2>/dev/null || echo 0)"
if ((node_major < 20)); then
  echo "browser.sh: needs Node.js >= 20 with npm (playwright-core 1.66 does); found '$(node --version 2>&1 || true)'" >&2
  exit 1
fi

# npm packages exactly as locked; again only when the lock file changed.
lock_sum="$(sha256sum "$root/web/package-lock.json" | cut -d' ' -f1)"
stamp="$root/web/node_modules/.eostab-lock-sha256"
if [[ ! -f "$stamp" || "$(cat "$stamp")" != "$lock_sum" ]]; then
  echo "browser.sh: npm ci (web/package-lock.json)"
  (cd "$root/web" && npm ci --no-audit --no-fund --loglevel=error)
  echo "$lock_sum" > "$stamp"
fi

echo "browser.sh: web/dist is what web/src builds to"
node "$root/web/build.mjs" --check

if [[ ! -x "$build/eostab" ]]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release > /dev/null
  cmake --build "$build" -j "${EOSTAB_JOBS:-2}" --target eostab_cli
fi

rm -rf "$artifacts"
mkdir -p "$artifacts"
EOSTAB_BIN="$build/eostab" EOSTAB_ARTIFACTS="$artifacts" node "$root/web/test/browser.test.mjs"
EOSTAB_BIN="$build/eostab" node "$root/web/test/load.mjs" --clients 4 --seconds "$load_seconds" --json "$artifacts/load.json"
