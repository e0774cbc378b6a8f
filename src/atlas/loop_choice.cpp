// Choosing gamma_0 and gamma_1 for the atlas: see loop_choice.h for what and why.
#include "slitmap/atlas/loop_choice.h"

#include <algorithm>

#include "slitmap/atlas/layout_coarsen.h"
#include "slitmap/atlas/uv_stretch.h"
#include "slitmap/util/error.h"
#include "slitmap/util/progress.h"

namespace slitmap {

namespace {

// One trial: the map with the pair, the probe layout, its efficiency as written.
double probeEfficiency(const TriMesh& M, const std::vector<BoundaryLoop>& loops, SlitMapOptions map,
                       EvenLayoutOptions layout, int outer, int inner, long probe_faces) {
  map.outer = outer;
  map.inner = inner;
  Progress quiet(true);
  SlitMap S;
  try {
    S = computeSlitMap(M, loops, map, quiet);
  } catch (const InputError&) {
    return 0;
  }
  untangleFolds(M, loops, S);
  layout.coarse_faces = 0;
  EvenLayoutResult R;
  if (long(M.n_faces()) > 3 * probe_faces) {  // the coarse level alone (layout_coarsen.h)
    CoarseDomain C;
    if (!coarsenDomain(M, S, loops, probe_faces, C, 0.01)) return 0;
    R = evenLayout(C.mesh, C.map, C.loops, layout);
    if (R.flipped > 0) return 0;
    return measureUvStretch(C.mesh, R.uv, layout.square ? 1.0 : R.aspect, 1.0).efficiency;
  }
  R = evenLayout(M, S, loops, layout);
  if (R.flipped > 0) return 0;
  return measureUvStretch(M, R.uv, layout.square ? 1.0 : R.aspect, 1.0).efficiency;
}

}  // namespace

LoopChoice chooseLayoutLoops(const TriMesh& M, const std::vector<BoundaryLoop>& loops, const SlitMapOptions& map,
                             const EvenLayoutOptions& layout, int candidates, long probe_faces) {
  LoopChoice C;
  const int n = std::min(int(loops.size()), std::max(2, candidates));
  double best = -1;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double eff = probeEfficiency(M, loops, map, layout, i, j, probe_faces);
      C.trials.push_back({i, j, eff});
      if (eff > best) best = eff, C.outer = i, C.inner = j;
    }
  return C;
}

}  // namespace slitmap
