#!/usr/bin/env bash
# Deliberately regenerates the golden images of tests/golden/ (never run by the tests).
# Run after a change that is meant to alter baked atlases, look at the images, commit them.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${1:-build/slitmap}
tmp=$(mktemp -d)
"$BIN" atlas samples/face_shell.obj -o "$tmp/face" --size 256 --bake color,normal,checker --quiet
"$BIN" atlas samples/planar_three_holes.obj -o "$tmp/planar" --size 256 --bake normal_object --slit-gap 0 --quiet
mkdir -p tests/golden
cp "$tmp/face/color.png" tests/golden/face_shell_color_256.png
cp "$tmp/face/normal.png" tests/golden/face_shell_normal_256.png
cp "$tmp/face/checker.png" tests/golden/face_shell_checker_256.png
cp "$tmp/planar/normal_object.png" tests/golden/planar_three_holes_normal_object_256.png
# The render golden: three.js in headless Chromium (tools/clients/render.mjs).
"$BIN" export samples/face_shell.obj -o "$tmp/face.glb" --size 1024 --quiet
node tools/clients/render.mjs "$tmp/face.glb" tests/golden/render_face_shell_512.png 512
rm -rf "$tmp"
echo "goldens written to tests/golden/"
