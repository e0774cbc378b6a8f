#!/usr/bin/env bash
# Installs every system package slitmap needs on Debian 12 (bookworm). Idempotent: a second
# run installs nothing new. Run as root (or through sudo).
set -euo pipefail

PKGS=(
  build-essential cmake pkg-config
  libeigen3-dev libopenmesh-dev libosd-dev libtinygltf-dev libopenimageio-dev
  libsuitesparse-dev libopenblas0-pthread nlohmann-json3-dev openimageio-tools
  libhypre-dev   # the AMG-PCG solver path (--solver amg; pulls Open MPI)
  gnuplot-nox    # slitmap_bench's plot of time and memory against size
  chromium
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev python3   # tools/sanitize.sh and tools/fuzz.sh (libFuzzer, ASan, UBSan)
  pybind11-dev python3-dev python3-numpy python3-pytest   # the Python module and its tests
  blender zip   # the Blender add-on's headless test (Blender 3.4 runs on the same python3)
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PKGS[@]} packages already installed"
else
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# glTF test clients (npm registry, pinned in package-lock.json): the Khronos glTF-Validator,
# and three.js + playwright-core driving Debian's chromium for the render check.
cd "$(dirname "$0")/clients"
if [ ! -d node_modules/gltf-validator ] || [ ! -d node_modules/three ] || [ ! -d node_modules/playwright-core ]; then
  echo "setup: npm ci in tools/clients"
  npm ci --no-audit --no-fund --loglevel=error
fi
echo "setup: done"
