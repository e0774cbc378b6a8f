// libFuzzer target for the whole `slitmap info` path: read, clean, topology (genus, cuts,
// boundary loops) and both reports. The first byte picks the format, the rest is the file.
#include "fuzz_input.h"
#include "slitmap/util/error.h"
#include "slitmap/jobs/pipeline.h"
#include "slitmap/jobs/report.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slitmap;
  if (size < 1) return 0;
  static const char* kExt[] = {"obj", "ply", "off", "stl", "gltf", "glb"};
  const std::string path = fuzz::put(std::string("in.") + kExt[data[0] % 6], data + 1, size - 1);
  try {
    ReadOptions read;
    read.max_faces = 200000;
    Progress progress(true);
    PreparedSurface s;
    prepareSurface(path, CleanOptions{}, TopologyOptions{}, progress, s, read);
    (void)infoSummary(s);
    (void)infoReport(s).dump();
  } catch (const InputError&) {
  }
  return 0;
}
