// Coarse-to-fine support for the even layout (even_layout.h): a coarse triangulation of the
// slit domain made by edge collapses of the mesh, and the fine layout read off the coarse one.
//
// Why: the even layout costs one numeric Cholesky factorization of a 2n x 2n system per SLIM
// iteration (64% of its time at 1M triangles, 20 and more iterations), where the conformal
// atlas costs one factorization in all. The layout is a piecewise-linear map of the slit
// domain; solved on a coarse triangulation of the same domain (~1/16 of the faces) and read
// off at the fine vertices by barycentric interpolation in the domain, it gives the fine
// layout for about the coarse cost. Fine triangles inside one coarse triangle share its
// affine map, so what is lost is the variation of the conformal factor inside a coarse face.
//
// How:
// 1. The coarse mesh: halfedge collapses (OpenMesh's collapse and topological test), the
//    shortest 3D edge first (coarse faces about even on the surface, which is what the layout
//    evens out). A collapse is allowed only if every face around it stays positively oriented
//    in the slit domain and keeps its 3D normal within 90 degrees and a non-zero area; a
//    boundary vertex moves only along a boundary edge of its own loop and only where U is
//    monotone across it (so both ends of every slit stay), and every loop keeps at least 4
//    vertices. Coarse vertices are fine vertices at their own domain coordinates: the coarse
//    triangulation covers the same domain, every boundary on the same level. Own loop rather
//    than OpenMesh's decimater with a constraint module: that re-evaluates every outgoing
//    halfedge of every vertex around each collapse and took 7.5 s for 250k -> 50k faces; a
//    bucket queue that tests legality only when an edge comes up takes 0.44-0.84 s.
// 2. Prolongation: a fine boundary vertex is interpolated by its U along its loop's coarse
//    chord, on the loop's level (exact); a fine interior vertex is located in the coarse
//    triangulation by walking from the face of an already placed neighbour (breadth first
//    from the coarse vertices) and takes the barycentric combination of the coarse layout.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "slitmap/map/slit_map.h"
#include "slitmap/repair/topology.h"
#include "slitmap/util/mesh.h"

namespace slitmap {

struct CoarseDomain {
  TriMesh mesh;
  SlitMap map;  // filled: outer, inner, role, level, log_rho, u, v, on_cut_high_side
  std::vector<BoundaryLoop> loops;
  std::vector<int> fine_vertex;  // per coarse vertex: its vertex in the fine mesh
};

// Builds the coarse domain with about target_faces faces. False (out unspecified) when more
// than max_folded of the fine faces are folded or degenerate in the domain (prolongation
// needs a nearly positive start; the coarse layout's untangler removes the rest), or the
// collapses stop above 3/4 of its faces.
bool coarsenDomain(const TriMesh& fine, const SlitMap& map, const std::vector<BoundaryLoop>& loops,
                   long target_faces, CoarseDomain& out, double max_folded = 1e-4);

// The fine layout from the coarse one (coarse_uv per coarse half-edge, as evenLayout writes
// it): per fine vertex its base U (in periods; a corner on the cut's high side adds 1) and V.
void prolongLayout(const TriMesh& fine, const SlitMap& map, const std::vector<BoundaryLoop>& loops,
                   const CoarseDomain& coarse, const std::vector<Eigen::Vector2d>& coarse_uv, std::vector<double>& U,
                   std::vector<double>& V);

}  // namespace slitmap
