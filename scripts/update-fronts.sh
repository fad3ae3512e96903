#!/usr/bin/env bash
# Regenerates the shipped fronts and the page that quotes them (issue 22 item 10):
#   1. runs the default `eostab pareto scenarios/step-disturbed.toml` (both
#      cores, a few minutes) and copies its pareto.json to
#      scenarios/fronts/step-disturbed.json (which the E rows of
#      scenarios/paper.toml read);
#   2. splices pareto_markdown() of that file into docs/pareto.md, between the
#      markers the test ParetoDocs.ThePageQuotesTheShippedFrontsVerbatim checks.
# Usage: scripts/update-fronts.sh [--docs-only]   (--docs-only: step 2 alone, from the shipped file)
# Needs a configured build with the tests (EOSTAB_BUILD, default build/).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${EOSTAB_BUILD:-build}"
cmake --build "$build" -j"$(nproc)" --target eostab_cli eostab_tests > /dev/null
if [[ "${1:-}" != "--docs-only" ]]; then
  out="$(mktemp -d /tmp/eostab-fronts.XXXXXX)"
  trap 'rm -rf "$out"' EXIT
  /usr/bin/time -f "update-fronts: the default pareto run took %e s wall, %U s user CPU" \
    "$build/eostab" pareto scenarios/step-disturbed.toml --out "$out/run" > /dev/null
  mkdir -p scenarios/fronts
  cp "$out/run/pareto.json" scenarios/fronts/step-disturbed.json
fi
block=/tmp/eostab-pareto-docs-block.md
rm -f "$block"
"$build/tests/eostab_tests" --gtest_filter=ParetoDocs.ThePageQuotesTheShippedFrontsVerbatim > /dev/null || true
if [[ -f "$block" ]]; then
  /usr/bin/python3 - "$block" docs/pareto.md <<'EOF'
import sys
block, page = sys.argv[1], sys.argv[2]
begin = "<!-- begin: pareto_markdown(scenarios/fronts/step-disturbed.json) -->\n"
end = "<!-- end: pareto_markdown(scenarios/fronts/step-disturbed.json) -->\n"
text = open(page, encoding="utf-8").read()
b, e = text.index(begin) + len(begin), text.index(end)
open(page, "w", encoding="utf-8").write(text[:b] + open(block, encoding="utf-8").read() + text[e:])
EOF
  echo "update-fronts: docs/pareto.md's quoted fronts rewritten"
else
  echo "update-fronts: docs/pareto.md already quotes the shipped fronts"
fi
"$build/tests/eostab_tests" --gtest_filter='ParetoDocs.*'
