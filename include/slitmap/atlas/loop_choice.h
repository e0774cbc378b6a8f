// Choosing gamma_0 and gamma_1 for the atlas by what the atlas is judged by (`--outer auto`).
//
// Why: which two holes become the rectangle's bottom and top edges decides how hard the
// conformal map crushes the rest, and the even layout does not recover all of it: on the
// corpus the bunny's even layout reaches texture efficiency 0.519 with its two longest loops
// and 0.574 with loops 3 and 4; plane_holes 0.252 and 0.342. The longest pair (the default)
// is a guess; the layout itself is the measure.
//
// How: for every unordered pair among the `candidates` longest loops (the layout with the
// pair swapped is the same one mirrored), the slit map with that pair and the even layout
// solved on a small coarse level (layout_coarsen.h, about probe_faces faces; the mesh itself
// below 3x that), measured by Sander's texture efficiency (uv_stretch.h) of the layout read
// off at the mesh's own vertices. The best pair wins; ties keep the earlier (longer) pair.
// Each trial costs one factorization and a small layout.
#pragma once

#include <vector>

#include "slitmap/atlas/even_layout.h"
#include "slitmap/map/slit_map.h"
#include "slitmap/repair/topology.h"
#include "slitmap/util/mesh.h"

namespace slitmap {

struct LoopTrial {
  int outer = 0, inner = 1;
  double efficiency = 0;  // of the probe layout (0: it flipped or the map failed)
};

struct LoopChoice {
  int outer = 0, inner = 1;
  std::vector<LoopTrial> trials;  // in the order tried
};

LoopChoice chooseLayoutLoops(const TriMesh& mesh, const std::vector<BoundaryLoop>& loops, const SlitMapOptions& map,
                             const EvenLayoutOptions& layout, int candidates = 5, long probe_faces = 4000);

}  // namespace slitmap
