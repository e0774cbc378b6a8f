#!/usr/bin/env bash
# Benchmark of issue 23's photogrammetry case: a generated textured scan (slitmap generate
# scan: a height field with an analytic colour, Meshroom's one material per UDIM tile) baked
# into one atlas. Prints a table: per run the time of each stage (the report's timing_s),
# total wall time, peak memory (the report's peak_memory_mb) and the PSNR of the written
# colour atlas against the analytic colour; then slitmap's texture lookups beside
# OpenImageIO's TextureSystem on one tile. Medians of REPEATS runs. Not a test.
#
# usage: tools/bench_textures.sh [FACES] [TILES] [TILE_SIZE] [ATLAS_SIZE] [REPEATS]
#        defaults 4000000 16 8192 8192 1 (the issue's case: 4M triangles, 16 tiles of 8K, an
#        8K atlas with colour and normal, and `run` at the same size)
# env:   WORK=DIR keeps the generated scan between runs (default /tmp/slitmap_bench_textures)
#        LAYOUT=even|conformal (default even), JOBS="atlas run" (which jobs to time)
set -euo pipefail
cd "$(dirname "$0")/.."
FACES=${1:-4000000}; TILES=${2:-16}; TILE=${3:-8192}; SIZE=${4:-8192}; REPEATS=${5:-1}
BIN=build/slitmap
WORK=${WORK:-/tmp/slitmap_bench_textures}
scan="$WORK/scan_${FACES}_${TILES}_${TILE}"
mkdir -p "$scan"
if [ ! -f "$scan/scan.obj" ]; then
  echo "generating $scan/scan.obj ($FACES faces, $TILES tiles of $TILE)" >&2
  /usr/bin/time -f "generate: %e s, %M KB" "$BIN" generate scan -o "$scan/scan.obj" --faces "$FACES" --tiles "$TILES" --tile-size "$TILE" >&2
fi
median() { sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}'; }
printf '| job | stages (s) | total s | peak GB | PSNR dB |\n|---|---|---|---|---|\n'
LAYOUT=${LAYOUT:-even}
for job in ${JOBS:-atlas run}; do
  totals=(); peaks=(); line=""
  for r in $(seq "$REPEATS"); do
    out="$WORK/out_$job"
    rm -rf "$out"
    start=$(date +%s.%N)
    if [ "$job" = atlas ]; then
      "$BIN" atlas "$scan/scan.obj" -o "$out" --size "$SIZE" --bake color,normal --layout "$LAYOUT" --quiet --json "$WORK/$job.json" > /dev/null
      adir="$out"
    else
      "$BIN" run "$scan/scan.obj" -o "$out" --size "$SIZE" --layout "$LAYOUT" --quiet --json "$WORK/$job.json" > /dev/null
      adir="$out/atlas"
    fi
    end=$(date +%s.%N)
    totals+=("$(echo "$end - $start" | bc)")
    peaks+=("$(python3 -c "import json; print(json.load(open('$WORK/$job.json'))['peak_memory_mb'] / 1024)")")
    line=$(python3 -c "
import json; t = json.load(open('$WORK/$job.json'))['timing_s']
print(', '.join('%s %.1f' % (k, v) for k, v in t.items() if k != 'total' and v >= 0.5))")
  done
  psnr=$(build/slitmap_bench_textures psnr "$adir" | python3 -c "import json, sys; print('%.2f' % json.load(sys.stdin)['psnr_db'])")
  printf '| %s, %s layout (%s faces, %s tiles of %s, atlas %s) | %s | %.1f | %.2f | %s |\n' "$job" "$LAYOUT" "$FACES" "$TILES" "$TILE" "$SIZE" "$line" \
    "$(printf '%s\n' "${totals[@]}" | median)" "$(printf '%s\n' "${peaks[@]}" | median)" "$psnr"
done
echo
build/slitmap_bench_textures lookups "$scan/texture_1001.png" 4000000
