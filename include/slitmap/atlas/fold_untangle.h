// Untangling of folded planar triangle maps: moves free vertices of a piecewise-linear map
// to the plane until every triangle has positive signed area.
//
// What it computes: for the triangles around the folds, positions minimizing the
// regularized Winslow functional of Garanzha, Kaporin, Kudryavtseva, Protais, Ray, Sokolov
// 2021, "Foldover-free maps in 50 lines of code" (ACM TOG 40(4), §3):
//   F_eps = sum_T A_T [ tr(J^T J) / chi(det J, eps) + lambda (det^2 J + 1) / chi(det J, eps) ],
//   chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2,
// J the Jacobian of the map relative to a reference triangle (the surface triangle scaled to
// the local size of the map). chi > 0 for every D, so F_eps is finite and smooth even on
// folded or collapsed triangles, and as eps -> 0 its minimizers have det J > 0 everywhere
// the fixed vertices allow it; eps follows the paper's schedule (§3.3: eps from the most
// negative determinant, reduced each outer step), each step minimized by L-BFGS.
//
// Why this way: a fold often needs several vertices to move together (one-vertex moves do
// not find it), and a map crushed to a point (several vertices at one position) has no
// direction a local move could follow; Winslow's functional moves the whole neighbourhood
// and, from a Tutte (uniform-average) start of the collapsed vertices, separates them.
//
// Where: only on the r-ring neighbourhood of the folded triangles, everything outside it
// fixed; r grows (3, 6, 12, ...) while folds remain, so the cost follows the folds, not the
// mesh. Each connected component of that neighbourhood (faces joined through free vertices)
// is solved on its own: the functional is a sum over them, and one L-BFGS problem over all
// would run every component for as long as the slowest needs (measured: 403 scattered folds
// of a prolonged 1.1M-triangle layout, 5.6 s as one problem, ~1.7 s per component). Each vertex may be free in X, in Y, in both or in neither (a vertex that slides
// along a horizontal boundary keeps its Y). X may carry a per-corner offset (a periodic
// chart: the corner's X is X[v] + x_offset).
#pragma once

#include <array>
#include <vector>

namespace slitmap {

struct FoldMesh {
  std::vector<std::array<int, 3>> tri;          // corner vertices, counter-clockwise positive
  std::vector<std::array<double, 3>> x_offset;  // added to X of the corner (0 if none)
  std::vector<std::array<double, 6>> grad_op;   // per face: rows d/ds, d/dt of the reference frame
  std::vector<double> area;                     // per face: reference (surface) area, > 0
  std::vector<char> free_x, free_y;             // per vertex
};

struct UntangleOptions {
  int first_rings = 3;          // neighbourhood of the folds, doubled while folds remain
  int max_rings = 96;
  double lambda = 1.0;          // weight of the area term
  int outer_iterations = 12;    // eps updates per neighbourhood
  int lbfgs_iterations = 1000;  // per eps
};

struct UntangleResult {
  long folds_before = 0, folds_after = 0;      // triangles with det <= 0
  long slivers_before = 0, slivers_after = 0;  // det / area below 1e-8 of the largest within two rings
  int rounds = 0;                          // neighbourhood sizes tried
  long lbfgs_iterations = 0;
  long region_faces = 0;                   // faces of the last neighbourhood
};

// Signed area (x2) of face f of the map X, Y.
double foldDet(const FoldMesh& m, int f, const std::vector<double>& X, const std::vector<double>& Y);

// Untangles X, Y in place (see above), slivers included. Deterministic. Faces with det <= 0 that no free
// vertex touches within max_rings stay folded (reported in folds_after).
UntangleResult untangleFolds2D(const FoldMesh& m, std::vector<double>& X, std::vector<double>& Y,
                               const UntangleOptions& opt = {});

}  // namespace slitmap
