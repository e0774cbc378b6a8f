// libFuzzer target for one mesh reader: the input is written as in.<SLITMAP_FUZZ_EXT> and
// read with readMesh. The folder also holds a valid material and texture (m.mtl, t.png) so
// that references in the input can resolve. Built once per format (tests/fuzz/CMakeLists.txt).
#include "fuzz_input.h"
#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slitmap;
  static const bool init = [] {
    fuzz::put("m.mtl", "newmtl a\nKd 1 1 1\nmap_Kd t.png\n");
    fuzz::put("t.png", "not decoded by the readers");
    return true;
  }();
  (void)init;
  const std::string path = fuzz::put(std::string("in.") + SLITMAP_FUZZ_EXT, data, size);
  try {
    ReadOptions opt;
    opt.max_faces = 1000000;
    readMesh(path, opt);
  } catch (const InputError&) {
  }
  return 0;
}
