#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds slitmap (Release) and runs the main job on the
# bundled face-like sample: the parallel slit map with its JSON report, and the single-chart
# atlas with colour, normal and checker bakes, in out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2 --target slitmap
mkdir -p out
./build/slitmap map samples/face_shell.obj -o out/face_shell_slitmap.obj --json out/face_shell_slitmap.json
./build/slitmap atlas samples/face_shell.obj -o out/face_shell_atlas --bake color,normal,checker \
  --json out/face_shell_atlas.json
echo "wrote out/face_shell_slitmap.obj (UVs = slit domain) + .json, and out/face_shell_atlas/ (atlas.obj, color.png, normal.png, checker.png) + out/face_shell_atlas.json"
