#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds slitmap (Release) and runs the main job on the
# bundled face-like sample: the parallel slit map with its JSON report, in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2 --target slitmap
mkdir -p out
./build/slitmap map samples/face_shell.obj -o out/face_shell_slitmap.obj --json out/face_shell_slitmap.json
echo "wrote out/face_shell_slitmap.obj (UVs = slit domain) and out/face_shell_slitmap.json"
