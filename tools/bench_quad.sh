#!/usr/bin/env bash
# bench_quad.sh [MESH...]: quad remesh quality of slitmap beside Blender's QuadriFlow, all
# measured from the OBJ files the methods write by build/slitmap_quad_stats against the scan
# itself (default meshes: the bunny, the ICT face and the beetle of ../shared/meshes).
#
# Per mesh, at QUADS (default 8000) quads:
#   1. slitmap quad MESH -o q.obj --quads QUADS            (defaults: --adapt auto, --grade auto)
#   2. slitmap quad MESH -o q.obj --quads QUADS --adapt none  (the tensor grid of iso-lines)
#   3. slitmap quad MESH -o q.obj --quads QUADS --adapt none --grade 1  (the graded tensor grid)
#   4. Blender QuadriFlow (tools/blender/quadriflow.py, target_faces QUADS, boundaries
#      preserved) on the scan (OBJ/PLY directly; OFF converted to OBJ first), if `blender` is on
#      PATH (else skipped with a message; BLENDER=0 skips it too).
# Columns (slitmap_quad_stats): faces, irregular vertices (interior valence != 4, boundary
# vertices not in two faces), corner angles min/mean, mean aspect, distance to the scan relative
# to its bounding-box diagonal: RMS and max over 25 bilinear samples per quad (quad -> scan,
# nearest point), Hausdorff (two-sided: also the scan's vertices -> quads), holes kept (boundary
# loops of the result / of the scan), time (slitmap: the whole command including the map;
# QuadriFlow: the operator alone, import and export excluded).
# Output: a markdown table on stdout, progress on stderr.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
SLITMAP="${SLITMAP:-$ROOT/build/slitmap}"
STATS="${STATS:-$ROOT/build/slitmap_quad_stats}"
MESHDIR="${MESHDIR:-$ROOT/../shared/meshes}"
QUADS="${QUADS:-8000}"
BLENDER="${BLENDER:-1}"

[ -x "$SLITMAP" ] || { echo "bench_quad: $SLITMAP not found (build first)" >&2; exit 2; }
[ -x "$STATS" ] || { echo "bench_quad: $STATS not found (build first)" >&2; exit 2; }
if [ "$BLENDER" = 1 ] && ! command -v blender >/dev/null 2>&1; then
  echo "bench_quad: blender not on PATH: QuadriFlow skipped" >&2
  BLENDER=0
fi
if [ $# -gt 0 ]; then
  MESHES=("$@")
else
  MESHES=("$MESHDIR/stanford_bun_zipper.ply" "$MESHDIR/ict_face_head_derived.obj" "$MESHDIR/beetle.off")
fi
for m in "${MESHES[@]}"; do [ -f "$m" ] || { echo "bench_quad: $m not found" >&2; exit 2; }; done

TMP="$(mktemp -d "${TMPDIR:-/tmp}/bench_quad.XXXXXX")"
trap 'rm -rf "$TMP"' EXIT
RESULTS="$TMP/results.jsonl"
: > "$RESULTS"
now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }

# record MESH METHOD TIME OBJ HOLES
record() {
  local line
  line="$("$STATS" "$4" "$5" --label "$2")"
  MESH="$1" METHOD="$2" TIME="$3" HOLES="$6" LINE="$line" python3 -c '
import json, os
r = json.loads(os.environ["LINE"])
r.update(mesh=os.environ["MESH"], method=os.environ["METHOD"], time=float(os.environ["TIME"]), holes=int(os.environ["HOLES"]))
print(json.dumps(r))' >> "$RESULTS"
}

for mesh in "${MESHES[@]}"; do
  name="$(basename "$mesh")"
  "$SLITMAP" info "$mesh" --json "$TMP/info.json" --quiet > /dev/null
  holes="$(python3 -c 'import json, sys; print(len(json.load(open(sys.argv[1]))["boundaries"]))' "$TMP/info.json")"
  for variant in "auto" "none" "none --grade 1"; do
    method="slitmap --adapt $variant"
    echo "bench_quad: $name: $method" >&2
    read -r -a flags <<< "--adapt $variant"
    t0=$(now)
    "$SLITMAP" quad "$mesh" -o "$TMP/q.obj" --quads "$QUADS" --quiet "${flags[@]}" > /dev/null
    t1=$(now)
    record "$name" "$method" "$(elapsed "$t0" "$t1")" "$TMP/q.obj" "$mesh" "$holes"
  done
  if [ "$BLENDER" = 1 ]; then
    src="$mesh"
    case "$mesh" in
      *.off|*.OFF)  # Blender reads no OFF: the same vertices and faces as OBJ
        python3 - "$mesh" "$TMP/in.obj" <<'EOF'
import sys
tok = open(sys.argv[1]).read().split()
assert tok[0].upper().endswith("OFF")
nv, nf = int(tok[1]), int(tok[2])
pos, out = 4, []
for _ in range(nv):
    out.append("v %s %s %s" % tuple(tok[pos:pos + 3])); pos += 3
for _ in range(nf):
    k = int(tok[pos]); out.append("f " + " ".join(str(int(i) + 1) for i in tok[pos + 1:pos + 1 + k])); pos += 1 + k
open(sys.argv[2], "w").write("\n".join(out) + "\n")
EOF
        src="$TMP/in.obj" ;;
    esac
    echo "bench_quad: $name: QuadriFlow" >&2
    if out="$(blender -b --factory-startup --python-exit-code 1 --python "$ROOT/tools/blender/quadriflow.py" -- "$src" "$TMP/qf.obj" "$QUADS" 2> "$TMP/qf.log")"; then
      secs="$(echo "$out" | awk '/^quadriflow_seconds/ { print $2 }')"
      record "$name" "Blender QuadriFlow" "${secs:-0}" "$TMP/qf.obj" "$mesh" "$holes"
    else
      echo "bench_quad: $name: QuadriFlow failed: $(grep -i -E 'error|warning' "$TMP/qf.log" | tail -1)" >&2
    fi
  fi
done

python3 - "$RESULTS" "$QUADS" <<'EOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
print(f"Quad remesh at {sys.argv[2]} quads (distances relative to the scan's bounding-box diagonal; "
      "RMS/max: quad -> scan, Hausdorff: both ways)\n")
print("| mesh | method | faces | irregular | angle min / mean | aspect | RMS | max | Hausdorff | holes kept | time s |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['mesh']} | {r['method']} | {r['faces']}{'' if r['other_polygons'] == 0 else ' (' + str(r['other_polygons']) + ' non-quads)'} "
          f"| {r['irregular']} | {r['angle_min']:.1f} / {r['angle_mean']:.1f} | {r['aspect_mean']:.2f} | {r['rms']:.2e} "
          f"| {r['max']:.2e} | {r['hausdorff']:.2e} | {r['boundary_loops']} of {r['holes']} | {r['time']:.2f} |")
EOF
