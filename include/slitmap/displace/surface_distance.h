// Distances between a point set and a triangle surface, and rays against it, for checking
// a reconstructed surface against the scan independently of any parameterization.
//
// A bounding-volume hierarchy over the triangles (Eigen's KdBVH: a kd-tree of axis-aligned
// boxes, unsupported/Eigen/BVH) answers closest-point queries with BVMinimize (branch and
// bound on the box distance) and ray queries with BVIntersect. The closest point on one
// triangle is Ericson's Voronoi-region test (Real-Time Collision Detection, 2005, 5.1.5);
// the ray-triangle test is Moeller-Trumbore (1997). Everything is double precision.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

namespace slitmap {

struct ClosestPoint {
  double distance = 0;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  int triangle = -1;
};

class TriangleBvh {
 public:
  TriangleBvh(std::vector<Eigen::Vector3d> points, std::vector<std::array<int, 3>> triangles);
  ~TriangleBvh();
  TriangleBvh(const TriangleBvh&) = delete;
  TriangleBvh& operator=(const TriangleBvh&) = delete;
  // The surface point nearest to q (thread-safe).
  ClosestPoint closest(const Eigen::Vector3d& q) const;
  // The hit of the line o + h d (|d| = 1) with the smallest |h| <= max_abs_h; false if none.
  bool nearestLineHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_abs_h, double& h) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The closest point to q on triangle (a, b, c).
Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& q, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c);

// Surface-to-surface distance of A against B, relative to `diagonal`: A is sampled at its
// vertices, each weighted by a third of the area of its triangles, and each vertex's
// distance to B is the closest-point distance. rms = sqrt(sum w d^2 / sum w), max the
// largest (the one-sided Hausdorff distance of A's vertices to B).
struct SurfaceDistance {
  double rms = 0, max = 0;
  long samples = 0;
};
SurfaceDistance surfaceDistance(const std::vector<Eigen::Vector3d>& a_points, const std::vector<std::array<int, 3>>& a_triangles,
                                const TriangleBvh& b, double diagonal, int threads = 2);

}  // namespace slitmap
