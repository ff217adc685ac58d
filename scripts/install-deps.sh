#!/usr/bin/env bash
# Installs the Debian 12 packages relief needs to build, test and chart.
# Idempotent and non-interactive: packages already present are skipped by apt.
# Run as root (or with sudo available). See README "Dependencies" for why each is here.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libopenimageio-dev openimageio-tools libopenexr-dev libimath-dev
  libopencolorio-dev
  libopenmesh-dev libglm-dev libembree-dev libtbb-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev zlib1g-dev libtinygltf-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox fonts-dejavu-core parallel
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

echo "install-deps: installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get -o DPkg::Lock::Timeout=600 install -y -q --no-install-recommends "${missing[@]}"
