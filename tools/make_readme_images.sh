#!/usr/bin/env bash
# Regenerates the README's picture docs/images/checker_conformal_vs_even.png: the bunny and
# igea (closed) rendered by three.js with the atlas's checker bake as their colour, conformal
# layout (top row) against the even layout (bottom row). Squares of one size on the surface
# mean texels spread evenly. Needs ../shared/meshes, tools/setup.sh's npm clients and
# oiiotool (openimageio-tools).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-build/slitmap}
MESHES=${MESHES:-../shared/meshes}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
row() {
  local layout=$1 out=()
  for m in stanford_bun_zipper.ply igea.ply; do
    local d="$tmp/$layout-${m%%.*}"
    "$BIN" atlas "$MESHES/$m" -o "$d" --layout "$layout" --size 1024 --bake checker --slit-gap 0 --quiet > /dev/null
    # the checker image as the base colour, through the atlas UVs it was baked in
    "$BIN" export "$d/atlas.obj" -o "$d/model.glb" --texture "$d/checker.png" --size 1024 --quiet > /dev/null
    node tools/clients/render.mjs "$d/model.glb" "$d/render.png" 384
    out+=("$d/render.png")
  done
  oiiotool "${out[@]}" --mosaic 2x1 -o "$tmp/$layout.png"
}
row conformal
row even
oiiotool "$tmp/conformal.png" "$tmp/even.png" --mosaic 1x2 -o docs/images/checker_conformal_vs_even.png
echo "wrote docs/images/checker_conformal_vs_even.png"
