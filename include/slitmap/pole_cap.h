// Closing a puncture again: the cap of a quad remesh's boundary row around a pole.
//
// The cap is laid out in a unit disk that stands for the removed fan (radius 1 = the link,
// the row; angle = the fan's angle around the pole, unfolded to 2 pi): n_a rings of m quads from the row in to a square whose corners are
// walk steps 0, k, 2k, 3k (k = m / 4), and a k x k grid inside the square. The square's
// corners are the cap's four valence-3 vertices (interior, about 120 degrees each). Disk
// points map onto the fan triangles, so every cap vertex lies on the input.
#pragma once

#include <vector>

#include "slitmap/quad_mesh.h"
#include "slitmap/topology.h"

namespace slitmap {

// Rings of quads between the row and the inner square (about square quads for square
// corners at 0.8 of the link radius), and the quads a cap adds for an m-vertex row.
int poleCapRings(int m);
long poleCapQuads(int m);

// Appends the cap closing `row` (the row's vertex ids in the order the cap runs along it,
// a multiple of 4 of them) around `pole`: its vertices (on the fan, tau = (row_u, the v of
// the nearest row vertex)), its quads, and their range in Q.caps.
void addPoleCap(QuadMesh& Q, const Pole& pole, const std::vector<int>& row, double row_u);

}  // namespace slitmap
