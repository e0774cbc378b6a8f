// The single-chart atlas layout on the parallel slit rectangle.
//
// UV = (v / 2 pi, u / log rho): the rectangle scaled to the unit square, gamma_0 at V = 0
// (bottom), gamma_1 at V = 1 (top), v along U, no mirroring. U is periodic (period 1): the
// cut from gamma_1 to gamma_0 becomes the left and right image edges, and near the cut U
// may leave [0, 1] by the cut's wiggle; sample with REPEAT in U. The image aspect follows
// the rectangle's (2 pi : -log rho), so texels are square on the surface up to the
// conformal factor (size = the longer side; `square` forces a square image).
//
// Slit gap: both sides of a slit touch in the domain, so bilinear filtering and mip maps
// would mix the two sides of a hole. With slit_gap_px = g > 0 each slit k (level V_k,
// U in [a, b]) is opened into a lens of height g texels at its middle by the warp
//   V' = V + s (g / 2H) phi(U) psi(V - V_k),  phi = 1 - (2 (U - c) / (b - a))^2 on [a, b],
//   psi(d) = (1 - |d| H / R)^2 for |d| H < R,
// s = +1 above the slit, -1 below (for corners on the slit: the side of their face). R is
// 4 g, reduced to 0.45 of the distance to the nearest other level overlapping in U (and the
// gap to R / 2 with it). dV'/dV >= 1 - g / R > 0, and U' = U, so the warp never folds a
// triangle; it is discontinuous only across the slit itself, which is a mesh boundary.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "slitmap/mesh.h"
#include "slitmap/slit_map.h"

namespace slitmap {

struct AtlasOptions {
  int size = 2048;           // the longer image side, texels
  bool square = false;       // --aspect 1
  double slit_gap_px = 4.0;  // 0 keeps the exact conformal layout
};

struct AtlasLayout {
  int width = 0, height = 0;
  std::vector<Eigen::Vector2d> uv;  // per half-edge with a face (corner at to_vertex)
  double slit_gap_px = 0;
  struct Density { double min = 0, median = 0, max = 0; } texel_density;  // texels per unit surface area
};

// Throws InputError for a size outside [16, 16384].
AtlasLayout layoutAtlas(const TriMesh& mesh, const SlitMap& map, const AtlasOptions& options);

}  // namespace slitmap
