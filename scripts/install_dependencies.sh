#!/usr/bin/env bash
# Installs the Debian 12 packages sphfem needs, skipping those already installed (idempotent).
set -euo pipefail
packages=(g++ make cmake git pkg-config libdeal.ii-dev libeigen3-dev libhdf5-dev libopenmpi-dev
          openmpi-bin libgtest-dev libbenchmark-dev python3 python3-matplotlib)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "sphfem: all ${#packages[@]} Debian packages are installed"
  exit 0
fi
echo "sphfem: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
