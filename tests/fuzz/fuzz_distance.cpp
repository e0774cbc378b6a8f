// libFuzzer target for slitmap's own nearest-point code (surface_distance.h): the
// properties of distance_properties.h, an abort when one is violated (a finding).
#include <cstdio>
#include <cstdlib>

#include "distance_properties.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (const char* what = slitmap::fuzz::distanceViolation(data, size)) {
    std::fprintf(stderr, "fuzz_distance: property violated: %s\n", what);
    std::abort();
  }
  return 0;
}
