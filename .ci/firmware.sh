#!/usr/bin/env bash
# Build the Cortex-M4F image and run the QEMU replay (and the 1 kHz example).
# Exits non-zero when anything fails, including a single replay mismatch.
# Installs its own Debian packages when missing (idempotent).
#
#   bash .ci/firmware.sh            # from the repository root
#   EOSTAB_FW_BUILD=/tmp/b bash .ci/firmware.sh
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${EOSTAB_FW_BUILD:-$root/build-fw}"
jobs="${EOSTAB_JOBS:-2}"

need=()
for pkg in gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || need+=("$pkg")
done
if ((${#need[@]})); then
  echo "firmware.sh: installing ${need[*]}"
  sudo_cmd=()
  [[ $(id -u) -eq 0 ]] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update -qq
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${need[@]}"
fi

# The recorder runs on the host: firmware/CMakeLists.txt builds it with the host
# compiler through ExternalProject (in $build/host-tools) unless
# EOSTAB_REPLAY_RECORDER points at an already built one. In CI the Release stage
# has built it already (build/firmware-tools/eostab_record_replay): reused, so
# the host library is not compiled a second time.
host_recorder="${EOSTAB_BUILD:-$root/build}/firmware-tools/eostab_record_replay"
if [[ -z "${EOSTAB_REPLAY_RECORDER:-}" && -x "$host_recorder" ]]; then
  EOSTAB_REPLAY_RECORDER="$host_recorder"
  echo "firmware.sh: reusing the Release build's recorder $host_recorder"
fi
cfg=(-S "$root/firmware" -B "$build" --toolchain "$root/cmake/arm-none-eabi.cmake"
     -DCMAKE_BUILD_TYPE=Release)
if command -v ccache > /dev/null; then
  cfg+=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
[[ -n "${EOSTAB_REPLAY_RECORDER:-}" ]] && cfg+=("-DEOSTAB_REPLAY_RECORDER=$EOSTAB_REPLAY_RECORDER")
cmake "${cfg[@]}"
cmake --build "$build" -j "$jobs"

echo "== arm-none-eabi-size =="
arm-none-eabi-size -t "$build/libeostab_ctrl_fw.a"
arm-none-eabi-size "$build/eostab_example.elf" "$build/eostab_replay.elf"

echo "== QEMU mps2-an386 =="
ctest --test-dir "$build" --output-on-failure -V
