// Point location in the parallel slit domain: given tau = (u, v) (v periodic with period
// 2 pi), the triangle of the mapped mesh that contains it and the barycentric coordinates,
// hence the surface point with those slit-domain coordinates. This is how attributes move
// between meshes that share the domain (a quad remesh or a limit surface and the original
// scan): a lookup in the domain, not a ray cast.
//
// A uniform grid over [log rho, 0] x [0, 2 pi) holds each triangle in every cell its
// bounding box touches (triangles on the high side of the cut are entered shifted by -2 pi
// so the grid covers one period). Queries test the triangles of one cell; a point on no
// triangle (inside a slit, or off the rectangle) snaps to the nearest triangle of its
// neighbourhood, and the result says so.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "slitmap/util/mesh.h"
#include "slitmap/map/slit_map.h"

namespace slitmap {

struct DomainHit {
  int face = -1;
  Eigen::Vector3d bary = Eigen::Vector3d::Zero();  // weights of the face's corners in fh_range order
  bool inside = false;                             // false: snapped to the nearest triangle
};

class DomainLocator {
 public:
  DomainLocator(const TriMesh& mesh, const SlitMap& map, int cells_per_axis = 0);
  // Over any triangles of the rectangle [log_rho, 0] x [0, 2 pi) (each unwrapped in v):
  // locate() only (point() and position() need a mesh).
  DomainLocator(const std::vector<std::array<Eigen::Vector2d, 3>>& triangles, double log_rho, int cells_per_axis = 0);
  DomainHit locate(double u, double v) const;
  // The surface point at (u, v).
  Eigen::Vector3d position(double u, double v) const;
  // The surface point of a hit (its face's corners weighted by the barycentrics).
  Eigen::Vector3d point(const DomainHit& hit) const;

 private:
  const TriMesh* M_ = nullptr;
  double u0_, u1_;
  int nu_, nv_;
  std::vector<std::array<Eigen::Vector2d, 3>> tri_;  // per face, domain corners, v in one period
  std::vector<std::vector<int>> cells_;
  int cellU(double u) const;
  int cellV(double v) const;
  bool barycentric(int f, const Eigen::Vector2d& p, Eigen::Vector3d& w) const;
  void build(int cells_per_axis);  // the grid over tri_
};

}  // namespace slitmap
