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

# docs/images/blender_addon.png: the Blender add-on (needs blender, xvfb and the module
# installed for Debian's python3: tools/install_python.sh; the add-on from its zip).
if command -v blender >/dev/null 2>&1 && command -v xvfb-run >/dev/null 2>&1; then
  shot="$(mktemp -d)"
  bash "$PWD/tools/blender/make_addon_zip.sh" "$shot/addon.zip" >/dev/null
  HOME="$shot" blender -b --factory-startup --python-expr \
    "import bpy; bpy.ops.preferences.addon_install(filepath='$shot/addon.zip')" >/dev/null 2>&1
  HOME="$shot" timeout 300 xvfb-run -s "-screen 0 1600x900x24" blender --factory-startup \
    --python "$PWD/tools/blender/screenshot.py" -- "$shot/panel.png" "$PWD/samples/face_shell.obj" >/dev/null 2>&1
  oiiotool "$shot/panel.png" --resize 1200x675 -o "$PWD/docs/images/blender_addon.png"
  rm -rf "$shot"
  echo "make_readme_images: docs/images/blender_addon.png"
else
  echo "make_readme_images: blender or xvfb-run missing: docs/images/blender_addon.png not regenerated" >&2
fi
