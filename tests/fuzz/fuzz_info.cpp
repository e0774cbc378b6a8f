// libFuzzer target for the whole `slitmap info` path: read, clean, topology (genus, cuts,
// boundary loops) and both reports. The first byte picks the format (its value mod 6) and
// the topology options (its value / 6: bit 0 --outer far, bit 1 a --cut from the vertex
// nearest to the origin, bit 2 a --cut from the vertex nearest to (1, 1, 1)); the rest is
// the file.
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
    TopologyOptions topo;
    const int flags = data[0] / 6;
    topo.far_poles = flags & 1;
    if (flags & 2) topo.cuts.push_back(Eigen::Vector3d::Zero());
    if (flags & 4) topo.cuts.push_back(Eigen::Vector3d::Ones());
    prepareSurface(path, CleanOptions{}, topo, progress, s, read);
    (void)infoSummary(s);
    (void)infoReport(s).dump();
  } catch (const InputError&) {
  }
  return 0;
}
