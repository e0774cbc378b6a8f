#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds slitmap (Release) and runs the main job,
# `slitmap run`, on the bundled face-like sample: slit map, single-chart atlas with colour
# and normal bakes, GLB with the baked textures, and one report, in out/face_shell/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2 --target slitmap
mkdir -p out
./build/slitmap run samples/face_shell.obj -o out/face_shell
echo "wrote out/face_shell/: map.obj (UVs = slit domain), atlas/ (atlas.obj, color.png, normal.png), model.glb, quad.obj, cage.obj, limit.obj, model_limit.glb, report.json"
