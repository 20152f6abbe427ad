#!/usr/bin/env bash
# Dependencies of bafflebench, all from Debian 12 packages.
#   scripts/deps.sh check    exit 0 if everything is installed, 1 (listing what is missing) if not
#   scripts/deps.sh install  apt-get install what is missing (needs root, or sudo)
set -euo pipefail
PACKAGES=(
  build-essential cmake pkg-config
  libeigen3-dev libceres-dev libhdf5-dev hdf5-tools libcli11-dev libgtest-dev libgmock-dev
  nlohmann-json3-dev libfmt-dev libboost-math-dev
  python3 python3-matplotlib python3-h5py python3-numpy
  chromium slurm-wlm munge
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
case "${1:-check}" in
  check)
    if [ ${#missing[@]} -gt 0 ]; then echo "missing packages: ${missing[*]}"; exit 1; fi
    exit 0 ;;
  install)
    if [ ${#missing[@]} -eq 0 ]; then echo "dependencies: all installed"; exit 0; fi
    echo "installing: ${missing[*]}"
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
    export DEBIAN_FRONTEND=noninteractive
    $SUDO apt-get update -qq
    $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
    ;;
  *) echo "usage: $0 check|install" >&2; exit 2 ;;
esac
