#!/usr/bin/env bash
# bench_uv.sh [MESH...]: texture-atlas quality of slitmap's single-chart atlas against two peer
# unwrappers, all measured from the OBJ files they write by tools/clients/uv_stats.mjs.
#
# Per mesh (default: every mesh of ../shared/meshes that `slitmap map` accepts):
#   1. build/slitmap map MESH -o prepared.obj --quiet: the cleaned, prepared triangle mesh
#      (the exact surface the atlas uses); the peers get this same file.
#   2. build/slitmap atlas MESH -o DIR --size 2048 --bake checker --slit-gap 0 --quiet
#      [--layout X] for each X in $LAYOUTS (default: LAYOUTS="" = one run without the flag;
#      e.g. LAYOUTS="even conformal").
#   3. xatlas (tools/clients/xatlas_unwrap.mjs prepared.obj, xatlas defaults, xatlas chooses the
#      resolution; extra flags in $XATLAS_ARGS). Skipped with XATLAS=0.
#   4. Blender Smart UV Project (tools/blender/smart_uv.py, operator defaults) if `blender` is
#      on PATH. Skipped with BLENDER=0.
# Stretch, efficiency and anisotropy are measured in texel space of each method's own image
# (uv_stats --aspect W:H): slitmap's W x H from its --json report, xatlas's atlas size from
# its OBJ header, Blender's square UV space. A second table gives the values in the unit UV
# square (aspect 1) where that differs, and more columns.
# Time: wall clock of that method's command (slitmap atlas includes its map and the checker
# bake; xatlas includes Node start-up and OBJ I/O; Blender includes start-up, import, export).
# Output: markdown tables on stdout; progress on stderr. Needs build/slitmap and node; the
# npm packages of tools/clients (cd tools/clients && npm ci).
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
SLITMAP="${SLITMAP:-$ROOT/build/slitmap}"
CLIENTS="$ROOT/tools/clients"
MESHDIR="${MESHDIR:-$ROOT/../shared/meshes}"
LAYOUTS="${LAYOUTS:-}"
XATLAS="${XATLAS:-1}"
XATLAS_ARGS="${XATLAS_ARGS:-}"
BLENDER="${BLENDER:-1}"
RES="${RES:-1024}"

[ -x "$SLITMAP" ] || { echo "bench_uv: $SLITMAP not found (build first)" >&2; exit 2; }
if [ "$BLENDER" = 1 ] && ! command -v blender >/dev/null 2>&1; then
  echo "bench_uv: blender not on PATH: Blender Smart UV Project skipped" >&2
  BLENDER=0
fi
if [ "$XATLAS" = 1 ] && [ ! -d "$CLIENTS/node_modules/xatlasjs" ]; then
  echo "bench_uv: tools/clients/node_modules/xatlasjs missing (cd tools/clients && npm ci): xatlas skipped" >&2
  XATLAS=0
fi

if [ $# -gt 0 ]; then
  MESHES=("$@")
else
  mapfile -t MESHES < <(find "$MESHDIR" -type f \( -name '*.ply' -o -name '*.off' -o -name '*.obj' -o -name '*.glb' -o -name '*.gltf' -o -name '*.stl' \) | sort)
fi

TMP="$(mktemp -d "${TMPDIR:-/tmp}/bench_uv.XXXXXX")"
trap 'rm -rf "$TMP"' EXIT
# run a copy of the binary (and the image library it loads from its own folder), so a rebuild
# during the run cannot mix two versions in one table
mkdir -p "$TMP/bin"
cp "$SLITMAP" "$TMP/bin/slitmap"
for lib in libslitmap_image.so libslitmap_image_cli.so; do
  [ -f "$(dirname "$SLITMAP")/$lib" ] && cp "$(dirname "$SLITMAP")/$lib" "$TMP/bin/"
done
SLITMAP="$TMP/bin/slitmap"
MESHDIR_ABS="$(cd "$MESHDIR" 2>/dev/null && pwd || true)"
RESULTS="$TMP/results.jsonl"
: > "$RESULTS"

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }

# record MESH METHOD TIME OBJ ASPECT [NOTE]: uv_stats at the image aspect and at 1, one JSON line
record() {
  local mesh="$1" method="$2" time="$3" obj="$4" aspect="$5" note="${6:-}"
  node "$CLIENTS/uv_stats.mjs" "$obj" --json --res "$RES" --aspect "$aspect" > "$TMP/s.json"
  node "$CLIENTS/uv_stats.mjs" "$obj" --json --res 16 --aspect 1 > "$TMP/s1.json"
  MESH="$mesh" METHOD="$method" TIME="$time" NOTE="$note" node -e '
    const fs = require("fs");
    const a = JSON.parse(fs.readFileSync(process.argv[1]))[0];
    const b = JSON.parse(fs.readFileSync(process.argv[2]))[0];
    const r = { mesh: process.env.MESH, method: process.env.METHOD, time: +process.env.TIME, note: process.env.NOTE,
      ...a, square: { l2: b.l2, l2_95: b.l2_95, efficiency: b.efficiency, anisotropy: b.anisotropy } };
    fs.appendFileSync(process.argv[3], JSON.stringify(r) + "\n");' "$TMP/s.json" "$TMP/s1.json" "$RESULTS"
}

fail() { # fail MESH METHOD NOTE
  MESH="$1" METHOD="$2" NOTE="$3" node -e '
    require("fs").appendFileSync(process.argv[1], JSON.stringify({ mesh: process.env.MESH, method: process.env.METHOD, failed: true, note: process.env.NOTE }) + "\n");' "$RESULTS"
}

for mesh in "${MESHES[@]}"; do
  # label: the path inside MESHDIR when the mesh is there (ycb_banana/textured_simple_reoriented.obj), else the file name
  abs="$(cd "$(dirname "$mesh")" && pwd)/$(basename "$mesh")"
  if [ -n "$MESHDIR_ABS" ] && [ "${abs#"$MESHDIR_ABS"/}" != "$abs" ]; then name="${abs#"$MESHDIR_ABS"/}"; else name="$(basename "$mesh")"; fi
  d="$TMP/m"
  rm -rf "$d"; mkdir -p "$d"
  echo "bench_uv: $name: map" >&2
  t0=$(now)
  if ! "$SLITMAP" map "$mesh" -o "$d/prepared.obj" --quiet > "$d/map.log" 2>&1; then
    echo "bench_uv: $name: slitmap map failed ($(tail -1 "$d/map.log")): skipped" >&2
    continue
  fi
  t1=$(now)
  ntri=$(grep -c '^f ' "$d/prepared.obj")
  MESH="$name" TRI="$ntri" MAPT="$(elapsed "$t0" "$t1")" node -e '
    require("fs").appendFileSync(process.argv[1], JSON.stringify({ mesh: process.env.MESH, prepared: true, triangles: +process.env.TRI, map_time: +process.env.MAPT }) + "\n");' "$RESULTS"

  # slitmap atlas, once per layout
  read -r -a layouts <<< "$LAYOUTS"
  [ ${#layouts[@]} -eq 0 ] && layouts=("")
  for layout in "${layouts[@]}"; do
    method="slitmap${layout:+ $layout}"
    echo "bench_uv: $name: $method" >&2
    flags=()
    [ -n "$layout" ] && flags=(--layout "$layout")
    rm -rf "$d/atlas"
    t0=$(now)
    if "$SLITMAP" atlas "$mesh" -o "$d/atlas" --size 2048 --bake checker --slit-gap 0 --quiet "${flags[@]}" --json "$d/atlas.json" > "$d/atlas.log" 2>&1; then
      t1=$(now)
      aspect=$(node -e 'const a = JSON.parse(require("fs").readFileSync(process.argv[1])).atlas; console.log(`${a.width}:${a.height}`)' "$d/atlas.json")
      atri=$(grep -c '^f ' "$d/atlas/atlas.obj")
      note="image $aspect"
      [ "$atri" != "$ntri" ] && note="$note; atlas has $atri triangles, prepared $ntri"
      record "$name" "$method" "$(elapsed "$t0" "$t1")" "$d/atlas/atlas.obj" "$aspect" "$note"
    else
      fail "$name" "$method" "$(tail -1 "$d/atlas.log")"
    fi
  done

  if [ "$XATLAS" = 1 ]; then
    echo "bench_uv: $name: xatlas" >&2
    t0=$(now)
    # shellcheck disable=SC2086
    if node "$CLIENTS/xatlas_unwrap.mjs" "$d/prepared.obj" "$d/xatlas.obj" $XATLAS_ARGS > "$d/xatlas.log" 2>&1; then
      t1=$(now)
      aspect=$(head -1 "$d/xatlas.obj" | sed -n 's/.*: \([0-9]*\)x\([0-9]*\), .*/\1:\2/p')
      note="$(grep '^xatlas: ' "$d/xatlas.log" | sed 's/^xatlas: //; s/; read.*//')"
      record "$name" "xatlas" "$(elapsed "$t0" "$t1")" "$d/xatlas.obj" "${aspect:-1}" "$note"
    else
      fail "$name" "xatlas" "$(tail -1 "$d/xatlas.log")"
    fi
  fi

  if [ "$BLENDER" = 1 ]; then
    echo "bench_uv: $name: blender smart_project" >&2
    t0=$(now)
    if blender -b --factory-startup --python-exit-code 1 --python "$ROOT/tools/blender/smart_uv.py" -- "$d/prepared.obj" "$d/blender.obj" > "$d/blender.log" 2>&1; then
      t1=$(now)
      note="$(grep '^smart_uv: [0-9]' "$d/blender.log" | sed 's/^smart_uv: //')"
      record "$name" "blender" "$(elapsed "$t0" "$t1")" "$d/blender.obj" 1 "$note"
    else
      fail "$name" "blender" "$(grep -v '^WARN' "$d/blender.log" | tail -1)"
    fi
  fi
done

node - "$RESULTS" <<'EOF'
const fs = require('fs');
const rows = fs.readFileSync(process.argv[2], 'utf8').split('\n').filter(Boolean).map((l) => JSON.parse(l));
const meshes = [...new Set(rows.map((r) => r.mesh))];
const methods = [...new Set(rows.filter((r) => r.method).map((r) => r.method))];
const f = (x, d) => (x === 'Infinity' || x === Infinity ? 'inf' : typeof x === 'number' && Number.isFinite(x) ? x.toFixed(d) : String(x));
const num = (x) => (x === 'Infinity' ? Infinity : x);
const get = (m, k) => rows.find((r) => r.mesh === m && r.method === k);
const prep = (m) => rows.find((r) => r.mesh === m && r.prepared) || {};

const cols = ['L2', 'eff', 'aniso', 'charts', 'flipped', 'overlap', 'time s'];
let h = '| mesh | triangles |';
let sep = '|---|---|';
for (const k of methods) for (const c of cols) { h += ` ${k} ${c} |`; sep += '---|'; }
console.log(h);
console.log(sep);
for (const m of meshes) {
  let line = `| ${m} | ${prep(m).triangles ?? ''} |`;
  for (const k of methods) {
    const r = get(m, k);
    if (!r || r.failed) { line += ` failed |${' |'.repeat(cols.length - 1)}`; continue; }
    const flipped = `${r.flipped}${r.mirrored ? ' (mirrored)' : ''}${r.folds !== r.flipped ? ` (${r.folds} folds)` : ''}`;
    const l2 = r.degenerate_uv ? `inf (${r.degenerate_uv} degen; rest ${f(num(r.l2_finite), 3)})` : f(num(r.l2), 3);
    line += ` ${l2} | ${f(num(r.efficiency), 3)}${r.share_clipped ? '*' : ''} | ${f(num(r.anisotropy), 3)} | ${r.charts} | ${flipped} | ${f(r.overlap * 100, 3)}% | ${f(r.time, 1)} |`;
  }
  console.log(line);
}
console.log('');
console.log('Details: L2 95% = L2 over the best 95% of area; share = UV area / unit square; coverage of a ' +
  `${rows.find((r) => r.raster_res)?.raster_res ?? ''}² sample grid (U mod 1); seam = 3D seam length / sqrt(area) (periodic part in brackets); ` +
  '"square" = L2 / efficiency / anisotropy in the unit UV square (aspect 1) instead of the image\'s texel space.');
console.log('');
console.log('| mesh | method | L2 95% | share | coverage | seam/sqrt(A) | mirrored charts | square: L2 / eff / aniso | notes |');
console.log('|---|---|---|---|---|---|---|---|---|');
for (const m of meshes) for (const k of methods) {
  const r = get(m, k);
  if (!r) continue;
  if (r.failed) { console.log(`| ${m} | ${k} | failed: ${r.note} | | | | | | |`); continue; }
  const sq = r.square;
  console.log(`| ${m} | ${k} | ${f(num(r.l2_95), 3)} | ${f(r.share, 4)} | ${f(r.coverage, 4)} | ${f(r.seam_rel_sqrt_area, 2)}${r.seam_periodic > 0 ? ` (${f(r.seam_periodic / Math.sqrt(r.area_3d), 2)})` : ''} | ${r.mirrored_charts} | ${f(num(sq.l2), 3)} / ${f(num(sq.efficiency), 3)} / ${f(num(sq.anisotropy), 3)} | ${r.note || ''} |`);
}
console.log('');
console.log('* share > 1 (overlap) clipped to 1 in the efficiency. slitmap map time (the prepared mesh): ' +
  meshes.map((m) => `${m} ${f(prep(m).map_time, 2)} s`).join(', ') + '.');
EOF
