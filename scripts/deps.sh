#!/usr/bin/env bash
# Installs the Debian 12 packages eostab needs; idempotent (skips what is present).
# Usage: scripts/deps.sh [extra-package ...]
set -euo pipefail
pkgs=(build-essential cmake pkg-config libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
      libgtest-dev libgmock-dev libbenchmark-dev libeigen3-dev gnuplot-nox ccache libceres-dev libnlopt-cxx-dev
      libfmt-dev python3-jsonschema pybind11-dev python3-dev python3-pytest python3-numpy python3-pandas
      python3-matplotlib python3-scipy python3-distributed python3-nbclient python3-nbconvert python3-ipykernel mypy parallel
      slurm-wlm munge libcpp-httplib-dev python3-pip python3-setuptools python3-wheel python3-venv "$@")
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "deps: installing ${missing[*]}" >&2
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
