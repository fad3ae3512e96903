#!/bin/bash
# An eostab sweep as N shards run by GNU parallel, then merged (docs/sweeps.md):
#   examples/cluster/sweep-parallel.sh SWEEP.toml OUT [SHARDS [JOBS [PARALLEL_OPTION...]]]
# SHARDS (default 8) processes of one thread each, JOBS (default 4) at a time;
# the shards go to OUT/shards/I, the merged sweep to OUT. Across hosts, add
# parallel's options, e.g.  ... 8 4 -S host1,host2 --workdir .  (the same
# checkout and eostab on every host; copy OUT/shards back before the merge).
set -euo pipefail
usage="usage: sweep-parallel.sh SWEEP.toml OUT [SHARDS [JOBS [PARALLEL_OPTION...]]]"
sweep=${1:?$usage}
out=${2:?$usage}
n=${3:-8}
jobs=${4:-4}
shift $(($# < 4 ? $# : 4))
seq 0 $((n - 1)) | parallel --will-cite --halt now,fail=1 -q -j "$jobs" "$@" \
  eostab sweep "$sweep" --jobs 1 --shard "{}/$n" --out "$out/shards/{}" --no-figures --resume
eostab merge "$out"/shards/* --out "$out" --no-figures   # drop --no-figures for the plots (gnuplot)
