#!/usr/bin/env bash
# Installs the slitmap Python module for Debian's python3 (and so for Debian's Blender 3.4,
# which runs on it): builds it if needed, then `cmake --install build --component python`
# into /usr/local/lib/python3.11/dist-packages (set SLITMAP_PYTHON_SITE to change). Run after
# tools/setup.sh, as root or with sudo.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f build/CMakeCache.txt ] || cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
if [ -n "${SLITMAP_PYTHON_SITE:-}" ]; then cmake -S . -B build -DSLITMAP_PYTHON_SITE="$SLITMAP_PYTHON_SITE" >/dev/null; fi
cmake --build build -j2 --target slitmap_python >/dev/null
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
$SUDO cmake --install build --component python
cd /
/usr/bin/python3 -c "import slitmap; print('install_python: slitmap', slitmap.__version__, 'from', slitmap.__file__)"
