#!/usr/bin/env bash
# Builds the libFuzzer targets (clang 14, ASan + UBSan, tests/fuzz) in build-fuzz and runs
# each for a fixed budget. Fails on any crash, sanitizer report or leak, and on a timeout (> 5 s
# per input) or out-of-memory (> 2 GB) that the kept input repeats when run alone (a loaded
# machine can slow one input down). The inputs are kept in build-fuzz/fuzz/findings/ and the
# reports, with the first bytes of each input, are printed after the table (findings.txt).
#
# usage: tools/fuzz.sh [SECONDS] [TARGET...]
#   SECONDS  budget per target (default 30)
#   TARGET   obj ply off stl gltf glb mtl texture info coarsen distance adaptive_grid (default: all)
# env: FUZZ_RUNS=N  also stop a target after N executions (the long run of docs/reliability.md: 1000000)
#      FUZZ_JOBS=J  parallel processes for the cmake build (default 2)
#      FUZZ_WORK=DIR  seeds, corpora, logs and findings (default build-fuzz/fuzz)
#      FUZZ_RSS_MB=M  libFuzzer's RSS limit during the run (default 2048)
#      FUZZ_SEED=S  libFuzzer's random seed (default 1: CI's short run explores the same inputs
#                   every time; vary it for long runs)
set -euo pipefail
cd "$(dirname "$0")/.."
secs=${1:-30}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(obj ply off stl gltf glb mtl texture info coarsen distance adaptive_grid)

if [ ! -f build-fuzz/CMakeCache.txt ]; then
  CXX=clang++ CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSLITMAP_FUZZ=ON >/dev/null
fi
cmake --build build-fuzz -j"${FUZZ_JOBS:-2}" --target $(printf 'fuzz_%s ' "${targets[@]}") >/dev/null

work=${FUZZ_WORK:-build-fuzz/fuzz}
rm -rf "$work/seeds"
python3 tests/fuzz/make_seeds.py "$work/seeds"
mkdir -p "$work/seeds/texture" "$work/seeds/info"
cp samples/face_shell_albedo.png "$work/seeds/texture/albedo.png"
if command -v oiiotool >/dev/null; then
  oiiotool --pattern checker:width=4:height=4 16x8 3 -d uint8 -o "$work/seeds/texture/checker.jpg" >/dev/null
  oiiotool --pattern fill:top=0,0,0,1:bottom=1,1,1,0 8x8 4 -d uint16 -o "$work/seeds/texture/rgba16.png" >/dev/null
  oiiotool --pattern constant:color=0.5 4x4 1 -d uint8 -o "$work/seeds/texture/grey.png" >/dev/null
fi

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
rm -f "$work/findings.txt"
printf '| target | executions | seconds | exec/s | corpus | result |\n|---|---|---|---|---|---|\n' >"$work/summary.md"
for t in "${targets[@]}"; do
  corpus="$work/corpus/$t"
  findings="$work/findings/$t"
  rm -rf "$findings"
  mkdir -p "$corpus" "$findings"
  args=(-max_total_time="$secs" -timeout=5 -rss_limit_mb="${FUZZ_RSS_MB:-2048}" -max_len=65536 -print_final_stats=1 -seed="${FUZZ_SEED:-1}"
        -artifact_prefix="$findings/")
  [ -z "${FUZZ_RUNS:-}" ] || args+=(-runs="$FUZZ_RUNS")
  log="$work/$t.log"
  status_before_target=$status
  start=$(date +%s)
  # The texture target runs without leak detection: OpenImageIO 2.4 leaks 31 bytes per
  # corrupt PNG (tests/fuzz/lsan.supp), and matching that suppression needs the slow unwinder,
  # which cut the target to 14 executions/s. Leaks in slitmap's texture code are still caught
  # by tools/sanitize.sh, which runs the texture tests with the suppression.
  unwind=""
  [ "$t" != texture ] || unwind=":detect_leaks=0"
  dirs=("$corpus" "$work/seeds/$t")
  [ ! -d tests/fuzz/regressions/"$t" ] || dirs+=(tests/fuzz/regressions/"$t")
  if ASAN_OPTIONS="$ASAN_OPTIONS$unwind" build-fuzz/tests/fuzz/fuzz_"$t" "${args[@]}" "${dirs[@]}" >"$log" 2>&1; then
    result=clean
  else
    why=$(grep -m1 -E 'ERROR: |runtime error|ALARM|out-of-memory|deadly signal' "$log" | cut -c1-160 || true)
    artifacts=$(ls "$findings" 2>/dev/null | head -5 | tr '\n' ' ')
    result="FINDING: ${why:-exit without a report} ${artifacts:+[$artifacts]}"
    status=1
    # A timeout or an RSS overrun can come from a loaded machine rather than from the input:
    # such a finding counts only if the kept input does it again when run alone.
    if [ -n "$artifacts" ] && grep -q -E 'libFuzzer: (timeout|out-of-memory \(used)' "$log"; then
      again=0
      for a in "$findings"/*; do
        ASAN_OPTIONS="$ASAN_OPTIONS$unwind" timeout 120 build-fuzz/tests/fuzz/fuzz_"$t" -timeout=5 -rss_limit_mb=2048 \
          "$a" >"$log.rerun" 2>&1 || again=1
      done
      if [ $again = 0 ]; then
        result="load-dependent, not reproduced alone: $why [$artifacts]"
        status=$((status_before_target))
      fi
    fi
    {
      echo "---- $t: $result"
      grep -m12 -E 'ERROR|SUMMARY|runtime error|ALARM|#[0-9]+ 0x|Test unit written|Base64' "$log" || tail -15 "$log"
      for a in "$findings"/*; do [ -f "$a" ] && { echo "input $a:"; head -c 512 "$a" | od -An -c | head -12; }; done
    } >>"$work/findings.txt"
  fi
  elapsed=$(( $(date +%s) - start ))
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  size=$(ls "$corpus" | wc -l)
  printf '| %s | %s | %s | %s | %s | %s |\n' "$t" "${runs:-?}" "$elapsed" "${rate:-?}" "$size" "$result" >>"$work/summary.md"
done
cat "$work/summary.md"
[ ! -f "$work/findings.txt" ] || cat "$work/findings.txt"
exit $status
