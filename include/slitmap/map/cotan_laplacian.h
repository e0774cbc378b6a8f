// Cotangent weights of the piecewise-linear Dirichlet energy (Pinkall & Polthier 1993):
// for a P1 function f, E(f) = 1/2 sum_T sum_{edges ab of T} w^T_ab (f_a - f_b)^2 with
// w^T_ab = cot(angle of T opposite ab) / 2, and w_ab = w^T1_ab + w^T2_ab per edge. The
// Laplacian L = dE/df is symmetric positive semidefinite for any non-degenerate mesh
// (negative weights of obtuse pairs included).
#pragma once

#include <Eigen/Sparse>
#include <vector>

#include "slitmap/util/mesh.h"

namespace slitmap {

// w^T for every half-edge with a face: the weight of edge (from, to) from face(h), i.e.
// cot(angle at the corner opposite h) / 2. Zero for boundary half-edges.
std::vector<double> halfedgeCotanWeights(const TriMesh& mesh);

// Edge weights w_ab = sum of its two half-edge weights, indexed by edge.
std::vector<double> edgeCotanWeights(const TriMesh& mesh, const std::vector<double>& halfedge_weights);

// P^T L P, lower triangle, for the column map `col` (vertex -> unknown, -1 for a vertex held
// at zero): several vertices may share a column (a boundary loop that is one unknown);
// edges inside one column contribute nothing. n is the number of columns.
Eigen::SparseMatrix<double> assembleReducedLaplacian(const TriMesh& mesh, const std::vector<double>& edge_weights,
                                                     const std::vector<int>& col, int n);

// (L f)_i = sum_j w_ij (f_i - f_j), for every vertex.
std::vector<double> applyLaplacian(const TriMesh& mesh, const std::vector<double>& edge_weights,
                                   const std::vector<double>& f);

}  // namespace slitmap
