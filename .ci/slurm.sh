#!/usr/bin/env bash
# The Slurm recipe of docs/sweeps.md on a real Slurm: a one-node cluster on this
# machine (munged with a generated key, slurmctld and slurmd with a generated
# slurm.conf, all in a temporary folder, no systemd), the job array submitted
# with the documented script examples/cluster/sweep.sbatch (`sbatch --array ...
# --wait`), the shards merged, and the merged results.jsonl, sweep.json and
# summary.json checked byte for byte against `eostab sweep` on one machine.
# The daemons are stopped on exit, whatever happens. Needs root (slurmd starts
# the jobs); installs slurm-wlm and munge when missing (idempotent).
#
#   bash .ci/slurm.sh
#   EOSTAB_PY_BUILD=/tmp/bp EOSTAB_SLURM_SWEEP=my-sweep.toml EOSTAB_SLURM_SHARDS=8 bash .ci/slurm.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOSTAB_PY_BUILD:-${EOSTAB_BUILD:-$root/build}}"
jobs="${EOSTAB_JOBS:-2}"
sweep="${EOSTAB_SLURM_SWEEP:-$root/tests/python/data/mini-sweep.toml}"
shards="${EOSTAB_SLURM_SHARDS:-4}"
t_start=$SECONDS

if [[ $(id -u) -ne 0 ]]; then
  echo "slurm.sh: must run as root (slurmd runs the jobs as the submitting user)" >&2
  exit 1
fi
need=()
for pkg in slurm-wlm slurmctld slurmd slurm-client munge cmake g++ libtomlplusplus-dev libcli11-dev nlohmann-json3-dev; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if ((${#need[@]})); then
  echo "slurm.sh: installing ${need[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

# The eostab binary: the Release stage's build folder (built here if missing).
if [[ ! -x "$build/eostab" ]]; then
  launcher=()
  command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DEOSTAB_BUILD_TESTS=OFF -DEOSTAB_BUILD_BENCH=OFF \
    "${launcher[@]}" > /dev/null
  cmake --build "$build" -j "$jobs" --target eostab_cli
fi
export PATH="$build:$PATH"

tmp="$(mktemp -d /tmp/eostab-slurm.XXXXXX)"
pids=()
stop_daemons() {
  local rc=$?
  for pid in "${pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2> /dev/null || true; done
  if ((rc != 0)); then
    for log in "$tmp"/*.log "$tmp"/slurm-*.out; do
      [[ -f $log ]] && { echo "== $log"; tail -n 30 "$log"; }
    done
  fi
  rm -rf "$tmp"
  exit "$rc"
}
trap stop_daemons EXIT
trap 'exit 130' INT TERM

# Two free TCP ports for slurmctld and slurmd.
read -r ctld_port slurmd_port < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
node="$(hostname -s)"
cpus="$(nproc)"

# munge: a generated key, its own socket.
mungekey --create --keyfile="$tmp/munge.key"
chmod 600 "$tmp/munge.key"
munged --foreground --force --key-file="$tmp/munge.key" --socket="$tmp/munge.socket" \
  --pid-file="$tmp/munged.pid" --log-file="$tmp/munged.log" --seed-file="$tmp/munged.seed" \
  > "$tmp/munged.out.log" 2>&1 &
pids+=($!)

mkdir -p "$tmp/state" "$tmp/spool"
cat > "$tmp/slurm.conf" << EOF
ClusterName=eostab-ci
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge.socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MinJobAge=10
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=ci Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$tmp/slurm.conf"

for _ in $(seq 50); do [[ -S "$tmp/munge.socket" ]] && break; sleep 0.1; done
slurmctld -D -i -f "$SLURM_CONF" > "$tmp/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -N "$node" -f "$SLURM_CONF" > "$tmp/slurmd.out.log" 2>&1 &
pids+=($!)
state=""
for _ in $(seq 100); do
  state="$(sinfo -h -N -o %t 2> /dev/null || true)"
  [[ $state == idle* ]] && break
  sleep 0.2
done
[[ $state == idle* ]] || { echo "slurm.sh: the node did not come up (state '$state')" >&2; exit 1; }
echo "slurm.sh: one-node cluster up: $(sinfo -h -N -o '%N %c CPUs %t') in $((SECONDS - t_start)) s"

# The documented submission (docs/sweeps.md), with this sweep's shard count and
# one CPU per task (the documented 8 do not exist on a 2-CPU node).
cd "$tmp"
t0=$SECONDS
sbatch --array=0-$((shards - 1)) --cpus-per-task=1 --wait "$root/examples/cluster/sweep.sbatch" "$sweep" "$tmp/shards"
echo "slurm.sh: array of $shards tasks done in $((SECONDS - t0)) s: $(cd "$tmp/shards" && echo *)"
eostab merge "$tmp"/shards/* --out "$tmp/merged" --no-figures

# The same sweep on one machine.
eostab sweep "$sweep" --jobs "$jobs" --out "$tmp/single" --no-figures > /dev/null
for f in results.jsonl sweep.json summary.json; do
  if ! cmp -s "$tmp/merged/$f" "$tmp/single/$f"; then
    echo "slurm.sh: FAIL: merged $f differs from the single-machine run" >&2
    exit 1
  fi
done
echo "slurm.sh: merged $shards shards = one machine, byte for byte:"
(cd "$tmp" && sha256sum merged/results.jsonl single/results.jsonl merged/summary.json single/summary.json)
echo "slurm.sh: passed in $((SECONDS - t_start)) s"
