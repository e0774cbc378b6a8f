// The surface over the quad grid's lattice (adaptive_grid.h): lattice points -> slit
// coordinates -> surface points, and the two measures refinement asks of a lattice face.
//
// v is linear between the grid's columns and u linear between its rows; on a row, a point
// takes the level of the vertex or edge it lies on (a slit's own level on a snapped row).
// Points on a slit row exist twice and are probed a hair on their copy's side, gamma_0 /
// gamma_1 a hair inside the rectangle, so each lies on the input through the domain.
//   - size: the face's longest side or half-diagonal times sqrt 2, on the surface (mesh units);
//   - deviation: the bilinear patch of its corners against the surface, at the centre and
//     the edge midpoints (a hair inside: the surface point at the same slit coordinates)
//     and at every interior input vertex inside the face (through the domain: the vertex
//     against the patch at its (s, t)), the largest relative to the bounding-box diagonal.
//     The vertices are what sees a part the map crushes into a sliver of one face.
// Positions and measures are cached: the target search refines the same lattice many times.
#pragma once

#include <Eigen/Core>
#include <array>
#include <map>
#include <tuple>
#include <vector>

#include "slitmap/map/domain_locator.h"
#include "slitmap/map/slit_map.h"
#include "slitmap/quad/adaptive_grid.h"
#include "slitmap/util/mesh.h"

namespace slitmap {

// What the lattice's coordinates mean in the domain.
struct LatticeFrame {
  LatticeGrid grid;
  std::vector<double> col_v;                          // columns + 1 values of v, col_v[columns] = 2 pi
  std::vector<double> row_u;                          // rows + 1 levels, row 0 at gamma_0's side
  std::vector<std::vector<double>> vertex_u, edge_u;  // per row: u at each column's vertex, along each edge
  double delta = 0;                                   // the probe offset off slit rows and gamma rows
};

class LatticeSurface {
 public:
  // with_vertices: bucket the input's interior vertices for the deviation measure.
  LatticeSurface(const TriMesh& mesh, const SlitMap& map, const DomainLocator& locator, const LatticeFrame& frame,
                 bool with_vertices);
  // Slit coordinates of a lattice point (side as LatticePoint::side) and the u it is probed at.
  void domainPoint(long x, long y, int side, double& u, double& v, double& probe) const;
  // The surface point of a lattice point (cached).
  const Eigen::Vector3d& position(long x, long y, int side);
  double size(long x0, long y0, long x1, long y1);
  double deviation(long x0, long y0, long x1, long y1);
  // The measure as refineLatticeGrid takes it, memoized per face.
  LatticeFaceSize measure(bool by_deviation);

 private:
  std::array<Eigen::Vector3d, 4> corners(long x0, long y0, long x1, long y1);
  double rowLevel(long r, long x) const;

  const TriMesh& mesh_;
  const DomainLocator& loc_;
  const LatticeFrame& f_;
  long scale_, period_, bottom_;
  double diag_ = 1;
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> cell_vertices_;
  std::map<std::tuple<long, long, int>, Eigen::Vector3d> positions_;
  std::map<std::array<long, 5>, double> measured_;
};

}  // namespace slitmap
