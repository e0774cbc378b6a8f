#!/usr/bin/env bash
# bench_displacement.sh [MESH...]: displacement maps on the fitted cage's limit surface.
#
# Per mesh (default: the issue's four scans of ../shared/meshes: ICT face, igea, bunny,
# camelhead), one run of
#   build/slitmap cage MESH -o cage.obj --quads $QUADS --displacement d.exr --size $SIZE
#                 --displacement-mode M [--layout L] --json r.json --quiet
# for each (mode, layout) in: vector/even (the default), normal/even, vector/conformal.
# The table gives, from each report, relative to the scan's bounding-box diagonal:
#   limit RMS / Hausdorff  - the fitted limit surface alone, tessellated at --level 3, as
#                            vertices' nearest-point distances (area-weighted RMS; Hausdorff =
#                            the larger one-sided max, limit->scan and scan->limit)
#   rebuilt RMS / Hausdorff - limit + map sampled bilinearly at the same tessellation
#   gain                   - limit RMS / rebuilt RMS
#   time                   - wall clock of the whole command (map, cage fit, layout, bake, check)
# Output: a markdown table on stdout; progress on stderr.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
SLITMAP="${SLITMAP:-$ROOT/build/slitmap}"
MESHDIR="${MESHDIR:-$ROOT/../shared/meshes}"
QUADS="${QUADS:-2000}"
SIZE="${SIZE:-2048}"
[ -x "$SLITMAP" ] || { echo "bench_displacement: $SLITMAP not found (build first)" >&2; exit 2; }
if [ $# -gt 0 ]; then MESHES=("$@"); else
  [ -d "$MESHDIR" ] || { echo "bench_displacement: $MESHDIR not found" >&2; exit 2; }
  MESHES=("$MESHDIR/ict_face_head_derived.obj" "$MESHDIR/igea.ply" "$MESHDIR/stanford_bun_zipper.ply" "$MESHDIR/camelhead.off")
fi
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
echo "machine: $(nproc) cores, $(awk '/MemTotal/ {printf "%.0f GiB", $2/1048576}' /proc/meminfo); $QUADS cage faces, $SIZE map"
echo
echo "| mesh | mode | layout | map | limit RMS | limit Hausdorff | rebuilt RMS | rebuilt Hausdorff | gain | time s |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for mesh in "${MESHES[@]}"; do
  for ml in vector:even normal:even vector:conformal; do
    mode="${ml%%:*}"; layout="${ml##*:}"
    echo "bench_displacement: $(basename "$mesh") $mode $layout" >&2
    start=$(date +%s.%N)
    "$SLITMAP" cage "$mesh" -o "$TMP/cage.obj" --quads "$QUADS" --displacement "$TMP/d.exr" --size "$SIZE" \
      --displacement-mode "$mode" --layout "$layout" --json "$TMP/r.json" --quiet >/dev/null
    end=$(date +%s.%N)
    python3 - "$TMP/r.json" "$(basename "$mesh")" "$mode" "$layout" "$start" "$end" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))["cage"]["displacement"]
d, l = j["displaced"], j["limit_only"]
print(f"| {sys.argv[2]} | {sys.argv[3]} | {sys.argv[4]} | {j['width']}x{j['height']} | {l['rms']:.2e} | {l['hausdorff']:.2e} | "
      f"{d['rms']:.2e} | {d['hausdorff']:.2e} | {l['rms'] / d['rms']:.0f}x | {float(sys.argv[6]) - float(sys.argv[5]):.1f} |")
PY
  done
done
