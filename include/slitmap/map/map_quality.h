// Quality of a piecewise-linear map from the mesh to the plane, given per corner.
//
// Per triangle, J is the 2x2 Jacobian from an orthonormal frame of the triangle's plane
// (oriented by the face normal) to the image. Its singular values s1 >= s2 give the
// quasi-conformal distortion s1/s2 (1 = conformal); det J < 0 is a flipped triangle, and
// |det J| below 1e-12 of the mean is degenerate. Angle distortion is the mean absolute
// difference of corner angles (radians); area distortion the range of
// (image area / mesh area) / (total image area / total mesh area).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "slitmap/util/mesh.h"

namespace slitmap {

struct Stats3 {
  double mean = 0, p95 = 0, max = 0;
};

struct MapQuality {
  long flipped_triangles = 0;
  long degenerate_triangles = 0;
  Stats3 qc_distortion;
  double angle_distortion_mean = 0;  // radians
  double area_distortion_min = 0, area_distortion_max = 0;
  long triangles = 0;
};

// coords: indexed by half-edge (corner at to_vertex of a face half-edge).
MapQuality measureMapQuality(const TriMesh& mesh, const std::vector<Eigen::Vector2d>& coords);

// Discrete Cauchy-Riemann residual of tau = u + i v: sqrt(sum_T A_T |grad v - n x grad u|^2)
// / sqrt(sum_T A_T |grad u|^2), with per-triangle P1 gradients.
double cauchyRiemannResidual(const TriMesh& mesh, const std::vector<Eigen::Vector2d>& tau);

}  // namespace slitmap
