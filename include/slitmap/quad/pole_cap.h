// Closing a puncture again: the cap that replaces a quad remesh's rows around a pole.
//
// The region between a row and the puncture is a disk on the surface, and the slit map
// gives it a conformal coordinate: w = exp(+-(u - u_row) + i v) maps it onto the unit disk
// with the puncture at 0 (the removed one-ring is the small disk |w| < exp(-|u_pole -
// u_row|)). The cap is laid out in that disk: n_a rings of m quads from the row (|w| = 1,
// at the row vertices' angles) in to a quadrilateral whose corners are walk steps 0, k, 2k,
// 3k (k = m / 4) at |w| = 0.8, and a k x k Coons grid inside it. Its four corners are the
// cap's valence-3 vertices (interior, about 120 degrees each). The layout is conformal to
// the surface, so cap quads are about as square and as large as the row's; the caller maps
// disk points to the surface (CapSurface).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <utility>
#include <vector>

#include "slitmap/quad/quad_mesh.h"

namespace slitmap {

// Rings of quads between the row and the inner square (about square quads for square
// corners at 0.8 of the disk radius), and the quads a cap adds for an m-vertex row.
int poleCapRings(int m);
long poleCapQuads(int m);

// A disk point (|xy| <= 1) -> its surface position and slit coordinates.
using CapSurface = std::function<void(const Eigen::Vector2d& disk, Eigen::Vector3d& position, Eigen::Vector2d& tau)>;

// Appends the cap closing `row` (the row's vertex ids in the order the cap runs along it, a
// multiple of 4 of them; `angle`: their arguments in the disk, increasing along the row):
// its vertices and its quads; returns the quads' range.
std::pair<size_t, size_t> addPoleCap(QuadMesh& Q, const std::vector<int>& row, const std::vector<double>& angle,
                                     const CapSurface& surface);

}  // namespace slitmap
