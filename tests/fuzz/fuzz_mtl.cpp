// libFuzzer target for the MTL reader: a fixed textured triangle whose mtllib is the input.
#include "fuzz_input.h"
#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace slitmap;
  static const std::string obj = fuzz::put(
      "in.obj", "mtllib in.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3\n");
  fuzz::put("in.mtl", data, size);
  try {
    readMesh(obj);
  } catch (const InputError&) {
  }
  return 0;
}
