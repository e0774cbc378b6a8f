#!/usr/bin/env bash
# Installs every system package slitmap needs on Debian 12 (bookworm). Idempotent: a second
# run installs nothing new. Run as root (or through sudo).
set -euo pipefail

PKGS=(
  build-essential cmake pkg-config
  libeigen3-dev libopenmesh-dev libosd-dev libtinygltf-dev libopenimageio-dev
  libsuitesparse-dev libopenblas0-pthread nlohmann-json3-dev openimageio-tools
  libgtest-dev libgmock-dev libbenchmark-dev
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PKGS[@]} packages already installed"
  exit 0
fi

echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "setup: done"
