// Quality of a quad remesh: topology (irregular, non-manifold), shape (angles, aspect,
// areas), distance to the input and flips.
#pragma once

#include "slitmap/map/domain_locator.h"
#include "slitmap/util/mesh.h"
#include "slitmap/quad/quad_mesh.h"

namespace slitmap {

struct QuadQuality {
  long quads = 0, irregular_vertices = 0, flipped = 0, nonmanifold = 0, degenerate = 0;
  double angle_min = 0, angle_mean = 0, angle_max = 0;        // corner angles, degrees
  double aspect_mean = 0, aspect_max = 0;                     // longer / shorter side pairs
  double area_ratio = 0;                                      // max / min quad area
  double rms_distance = 0, hausdorff = 0;                     // quad -> input, / bbox diagonal
};

// Distances: each quad's centre and edge midpoints (bilinear) against the input surface at
// the point with the same slit coordinates, measured along that point's face normal (the
// distance to the surface's tangent plane there); RMS and max (the one-sided Hausdorff
// estimate) over those samples, relative to the bbox diagonal. Quad vertices lie on the
// surface, so these carry the deviation; pole caps are not measured. A quad is flipped
// when its vector area points against the vector area of the surface patch it replaces
// (1/2 of the closed integral of x cross dx along the patch's traced boundary), not against
// one triangle normal, which on a scan is noise.
QuadQuality measureQuads(const QuadMesh& quads, const TriMesh& mesh, const DomainLocator& locator);

}  // namespace slitmap
