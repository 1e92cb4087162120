#!/usr/bin/env bash
# Installs every build and run dependency of wovenform from Debian 12 packages.
# Non-interactive and idempotent: packages already present are not touched.
# Needs root (or sudo). Usage: scripts/install-deps.sh [--optional]
#   --optional  also installs hdf5-tools (h5dump, to read tables.h5 by hand). CalculiX (ccx) is
#               core: the suite's peer test runs it.
set -euo pipefail

core=(build-essential cmake pkg-config
      libeigen3-dev libsuitesparse-dev libopenblas-dev
      libgmsh-dev gmsh libhdf5-dev nlohmann-json3-dev
      libgtest-dev libbenchmark-dev libcli11-dev zlib1g-dev calculix-ccx libnlopt-cxx-dev
      libopenmpi-dev openmpi-bin libcairo2-dev fonts-dejavu-core)
optional=(hdf5-tools)

want=("${core[@]}")
[[ "${1:-}" == "--optional" ]] && want+=("${optional[@]}")

missing=()
for p in "${want[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#want[@]} packages present"
  exit 0
fi

SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
