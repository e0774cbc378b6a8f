#!/usr/bin/env bash
# Writes every command's outputs for the samples and five corpus scans into OUT_DIR, with the
# run-dependent report keys (timing_s, peak_memory_mb) removed, so that two builds can be
# compared byte for byte:
#
#   bash tools/check_outputs.sh /tmp/before build/slitmap     # before a refactoring
#   bash tools/check_outputs.sh /tmp/after build/slitmap      # after it
#   diff -r /tmp/before /tmp/after && echo identical
#
# The corpus scans are skipped (with a message) when ../shared/meshes is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: check_outputs.sh OUT_DIR [SLITMAP]}
bin=$(realpath "${2:-build/slitmap}")
rm -rf "$out"
mkdir -p "$out"
inputs=(samples/face_shell.obj samples/planar_three_holes.obj)
corpus=../shared/meshes
if [ -d "$corpus" ]; then
  inputs+=("$corpus/stanford_bun_zipper.ply" "$corpus/ict_face_head_derived.obj" "$corpus/camelhead.off"
           "$corpus/nefertiti_textured.glb" "$corpus/ycb_banana/textured_simple_reoriented.obj")
else
  echo "check_outputs: $corpus absent, corpus scans skipped"
fi
for f in "${inputs[@]}"; do
  [ -f "$f" ] || { echo "check_outputs: missing $f" >&2; exit 1; }
  n=$(basename "$(dirname "$f")")_$(basename "${f%.*}")
  d="$out/$n"
  mkdir -p "$d"
  q=--quiet
  "$bin" info "$f" --json "$d/info.json" $q >"$d/info.txt"
  "$bin" map "$f" -o "$d/map.obj" --json "$d/map.json" $q >"$d/map.txt"
  "$bin" map "$f" -o "$d/map.ply" $q >/dev/null
  "$bin" map "$f" -o "$d/circular.obj" --domain circular $q >/dev/null
  "$bin" quad "$f" -o "$d/quad.obj" --quads 2000 --json "$d/quad.json" $q >/dev/null
  "$bin" cage "$f" -o "$d/cage.obj" --quads 500 --limit "$d/limit.obj" --json "$d/cage.json" $q >/dev/null
  "$bin" atlas "$f" -o "$d/atlas" --size 256 --bake color,normal,checker --json "$d/atlas.json" $q >/dev/null
  "$bin" atlas "$f" -o "$d/atlas_conformal" --size 256 --layout conformal $q >/dev/null
  "$bin" export "$f" -o "$d/model.glb" --size 256 $q >/dev/null
done
# Run-dependent keys out of every report.
python3 - "$out" <<'PY'
import json, pathlib, sys
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k not in ("timing_s", "peak_memory_mb")}
    if isinstance(x, list):
        return [strip(v) for v in x]
    return x
root = str(pathlib.Path(sys.argv[1]).resolve())
for p in pathlib.Path(sys.argv[1]).rglob("*.json"):
    text = p.read_text().replace(root, "OUT").replace(sys.argv[1].rstrip("/"), "OUT")
    p.write_text(json.dumps(strip(json.loads(text)), indent=1, sort_keys=True) + "\n")
PY
echo "check_outputs: $(find "$out" -type f | wc -l) files in $out"
