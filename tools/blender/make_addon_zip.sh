#!/usr/bin/env bash
# make_addon_zip.sh OUT.zip [--with-module]: the Slit Map add-on as a zip for Blender's
# Preferences › Add-ons › Install. With --with-module the slitmap Python module goes inside
# (staged by `cmake --install build --component python`), with the shared libraries it needs
# that Debian's Blender does not already load (OpenMesh, CHOLMOD and SuiteSparse, ...), so a
# machine with only Blender can use it; the add-on preloads them before importing the module.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
out="$(realpath -m "$1")"
stage="$(mktemp -d)"
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/slitmap_addon"
cp "$ROOT/tools/blender/slitmap_addon/__init__.py" "$stage/slitmap_addon/"
if [ "${2:-}" = "--with-module" ]; then
  DESTDIR="$stage/root" cmake --install "$ROOT/build" --component python >/dev/null
  site="$(find "$stage/root" -name 'slitmap*.so' -printf '%h\n' | head -1)"
  cp "$site"/slitmap*.so "$site"/libslitmap_image.so "$site"/slitmap.pyi "$stage/slitmap_addon/"
  # Libraries the module needs beyond Blender's own dependency closure, in load order.
  comm -23 <(ldd "$site"/slitmap*.so "$site"/libslitmap_image.so | awk '/=> \// {print $3}' | sort -u) \
           <(ldd "$(command -v blender)" | awk '/=> \// {print $3}' | sort -u) |
    grep -v libslitmap_image > "$stage/libs.txt" || true
  mkdir -p "$stage/slitmap_addon/libs"
  while read -r lib; do cp -L "$lib" "$stage/slitmap_addon/libs/"; done < "$stage/libs.txt"
fi
rm -f "$out"
(cd "$stage" && zip -qr "$out" slitmap_addon)
echo "make_addon_zip: $out ($(du -h "$out" | cut -f1))"
