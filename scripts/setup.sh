#!/usr/bin/env bash
# Installs what granshock needs from Debian's packages, and nothing else. Idempotent: when everything is
# present it only asks dpkg (well under a second) and installs nothing.
set -euo pipefail
packages=(
  cmake g++ make pkg-config clang libclang-rt-14-dev
  petsc-dev libpetsc3.18-dev-examples libsundials-dev
  libhdf5-dev libhdf5-openmpi-dev openmpi-bin libopenmpi-dev
  libcli11-dev libfmt-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-matplotlib python3-h5py python3-numpy procps python3-xarray python3-pytest
  snakemake
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "granshock setup: installing ${missing[*]}" >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
