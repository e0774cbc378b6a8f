#!/usr/bin/env bash
# Builds everything with clang 14, AddressSanitizer + UndefinedBehaviorSanitizer (and the
# fuzz targets) in build-fuzz, and runs the whole ctest suite there: any memory error, leak
# or undefined behaviour fails the test it happens in. Needs tools/setup.sh first.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -f build-fuzz/CMakeCache.txt ]; then
  CXX=clang++ CC=clang cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSLITMAP_FUZZ=ON >/dev/null
fi
# detect_odr_violation=0: the `slitmap` executable links the core library statically and
# loads the image module (libslitmap_image.so), which carries its own copy of it so that
# `map` and `info` never load OpenImageIO; ASan reports those twin copies of identical code
# as ODR violations. Set before the build: gtest_discover_tests runs the test executables.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0:detect_odr_violation=0
cmake --build build-fuzz -j2
export LSAN_OPTIONS=suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The corpus-scale tests re-run code the other tests already cover on large scans; under ASan
# + UBSan (5-8x slower) they took 40-520 s each and over half of the suite's time (issue 30's
# CI budget). They run in the Release suite (tools/test.sh); here they are left out unless
# SLITMAP_SANITIZE_ALL=1.
heavy='Displacement\.CorpusScans|Quad\.CrowdedScans|Quad\.CorpusScans|Atlas\.CorpusTexturedScans|EvenLayout\.CorpusScans'
heavy+='|Export\.CorpusGlbs|Export\.ClosedAndDiskModels|Materials\.CorpusScan'
exclude=()
[ "${SLITMAP_SANITIZE_ALL:-0}" = 1 ] || exclude=(-E "$heavy")
ctest --test-dir build-fuzz --output-on-failure -j2 "${exclude[@]}" "$@"
