#include "slitmap/atlas/uv_stretch.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

namespace slitmap {

UvStretch measureUvStretch(const TriMesh& M, const std::vector<Eigen::Vector2d>& uv, double width, double height) {
  UvStretch s;
  double a3_sum = 0, aimg_sum = 0, l2_sum = 0, aniso_sum = 0, aniso_area = 0;
  bool infinite = false;
  for (auto f : M.faces()) {
    Eigen::Vector3d P[3];
    Eigen::Vector2d Q[3];
    int k = 0;
    for (auto h : M.fh_range(f)) {
      P[k] = toEigen(M.point(M.to_vertex_handle(h)));
      const Eigen::Vector2d& t = uv[size_t(h.idx())];
      Q[k] = Eigen::Vector2d(t.x() * width, t.y() * height);
      ++k;
    }
    // Local orthonormal frame of the surface triangle (right-handed with its normal).
    const Eigen::Vector3d e1 = P[1] - P[0], e2 = P[2] - P[0];
    const double l1 = e1.norm();
    const Eigen::Vector3d x = e1 / l1;
    const double q2x = e2.dot(x), q2y = x.cross(e2).norm();
    const double a3 = 0.5 * l1 * q2y;
    if (!(a3 > 0)) continue;
    const Eigen::Vector2d d1 = Q[1] - Q[0], d2 = Q[2] - Q[0];
    // J = [d1 d2] * inverse([[l1, q2x], [0, q2y]]).
    const double j00 = d1.x() / l1, j10 = d1.y() / l1;
    const double j01 = (d2.x() - q2x * j00) / q2y, j11 = (d2.y() - q2x * j10) / q2y;
    const double det = j00 * j11 - j01 * j10;
    a3_sum += a3;
    aimg_sum += 0.5 * std::abs(d1.x() * d2.y() - d1.y() * d2.x());
    if (!(det > 0)) {
      ++s.flipped;
      infinite = true;
      continue;
    }
    const double frob = j00 * j00 + j01 * j01 + j10 * j10 + j11 * j11;
    l2_sum += a3 * 0.5 * frob / (det * det);  // (sigma_1^-2 + sigma_2^-2) / 2 = |J|^2 / (2 det^2)
    const double disc = std::sqrt(std::max(0.0, frob * frob - 4 * det * det));
    const double s1 = std::sqrt(0.5 * (frob + disc)), s2 = det / s1;
    aniso_sum += a3 * s1 / s2;
    aniso_area += a3;
  }
  if (a3_sum <= 0) return s;
  s.chart_share = aimg_sum / (width * height);
  s.anisotropy = aniso_area > 0 ? aniso_sum / aniso_area : 0;
  if (infinite) {
    s.l2 = std::numeric_limits<double>::infinity();
    s.efficiency = 0;
    return s;
  }
  s.l2 = std::sqrt(l2_sum / a3_sum) * std::sqrt(aimg_sum / a3_sum);
  s.efficiency = s.chart_share / (s.l2 * s.l2);
  return s;
}

}  // namespace slitmap
