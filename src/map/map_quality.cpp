#include "slitmap/map/map_quality.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace slitmap {

namespace {

struct TriFrame {
  Eigen::Vector2d x[3];  // corners in the triangle's own orthonormal frame
  Eigen::Vector2d q[3];  // image corners
  double area = 0;
};

template <class Fn>
void forEachTriangle(const TriMesh& M, const std::vector<Eigen::Vector2d>& coords, Fn fn) {
  for (auto f : M.faces()) {
    TriFrame t;
    Eigen::Vector3d p[3];
    int k = 0;
    for (auto h : M.fh_range(f)) {
      p[k] = toEigen(M.point(M.to_vertex_handle(h)));
      t.q[k] = coords[size_t(h.idx())];
      ++k;
    }
    const Eigen::Vector3d e1 = p[1] - p[0], e2 = p[2] - p[0];
    const Eigen::Vector3d n = e1.cross(e2);
    t.area = 0.5 * n.norm();
    const Eigen::Vector3d ax = e1.normalized();
    const Eigen::Vector3d ay = n.normalized().cross(ax);
    t.x[0] = Eigen::Vector2d::Zero();
    t.x[1] = Eigen::Vector2d(e1.dot(ax), e1.dot(ay));
    t.x[2] = Eigen::Vector2d(e2.dot(ax), e2.dot(ay));
    fn(t);
  }
}

double cornerAngle(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  const Eigen::Vector2d u = b - a, v = c - a;
  return std::atan2(std::abs(u.x() * v.y() - u.y() * v.x()), u.dot(v));
}

}  // namespace

MapQuality measureMapQuality(const TriMesh& M, const std::vector<Eigen::Vector2d>& coords) {
  MapQuality Q;
  std::vector<double> dets, areas, qcs;
  dets.reserve(M.n_faces());
  double total_img = 0, total_3d = 0, angle_sum = 0;
  std::vector<double> ratio;
  ratio.reserve(M.n_faces());
  forEachTriangle(M, coords, [&](const TriFrame& t) {
    Eigen::Matrix2d X, Qm;
    X << t.x[1] - t.x[0], t.x[2] - t.x[0];
    Qm << t.q[1] - t.q[0], t.q[2] - t.q[0];
    const double det_img = Qm.determinant();
    dets.push_back(det_img);
    areas.push_back(t.area);
    total_img += 0.5 * std::abs(det_img);
    total_3d += t.area;
    const Eigen::Matrix2d J = Qm * X.inverse();
    // Singular values of a 2x2 matrix in closed form.
    const double a = J(0, 0), b = J(0, 1), c = J(1, 0), d = J(1, 1);
    const double s = 0.5 * std::hypot(a + d, c - b), r = 0.5 * std::hypot(a - d, c + b);
    const double s1 = s + r, s2 = std::abs(s - r);
    qcs.push_back(s2 > 0 ? s1 / s2 : INFINITY);
    for (int k = 0; k < 3; ++k)
      angle_sum += std::abs(cornerAngle(t.q[k], t.q[(k + 1) % 3], t.q[(k + 2) % 3]) -
                            cornerAngle(t.x[k], t.x[(k + 1) % 3], t.x[(k + 2) % 3]));
  });
  Q.triangles = long(dets.size());
  if (dets.empty()) return Q;
  const double mean_abs = 2 * total_img / double(dets.size());
  const double scale = total_3d > 0 && total_img > 0 ? total_3d / total_img : 1;
  Q.area_distortion_min = INFINITY;
  Q.area_distortion_max = 0;
  for (size_t i = 0; i < dets.size(); ++i) {
    if (std::abs(dets[i]) <= 1e-12 * mean_abs) ++Q.degenerate_triangles;
    else if (dets[i] < 0) ++Q.flipped_triangles;
    const double r = areas[i] > 0 ? 0.5 * std::abs(dets[i]) / areas[i] * scale : INFINITY;
    Q.area_distortion_min = std::min(Q.area_distortion_min, r);
    Q.area_distortion_max = std::max(Q.area_distortion_max, r);
  }
  double sum = 0;
  for (double q : qcs) sum += q;
  Q.qc_distortion.mean = sum / double(qcs.size());
  std::vector<double> sorted = qcs;
  const size_t k95 = std::min(sorted.size() - 1, size_t(std::ceil(0.95 * double(sorted.size()))) - 1);
  std::nth_element(sorted.begin(), sorted.begin() + long(k95), sorted.end());
  Q.qc_distortion.p95 = sorted[k95];
  Q.qc_distortion.max = *std::max_element(qcs.begin(), qcs.end());
  Q.angle_distortion_mean = angle_sum / (3.0 * double(qcs.size()));
  return Q;
}

double cauchyRiemannResidual(const TriMesh& M, const std::vector<Eigen::Vector2d>& tau) {
  double num = 0, den = 0;
  forEachTriangle(M, tau, [&](const TriFrame& t) {
    Eigen::Matrix2d X;
    X << (t.x[1] - t.x[0]).transpose(), (t.x[2] - t.x[0]).transpose();
    const Eigen::Matrix2d Xi = X.inverse();
    const Eigen::Vector2d du(t.q[1].x() - t.q[0].x(), t.q[2].x() - t.q[0].x());
    const Eigen::Vector2d dv(t.q[1].y() - t.q[0].y(), t.q[2].y() - t.q[0].y());
    const Eigen::Vector2d gu = Xi * du, gv = Xi * dv;
    const Eigen::Vector2d rot(-gu.y(), gu.x());  // n x grad u in the triangle's frame
    num += t.area * (gv - rot).squaredNorm();
    den += t.area * gu.squaredNorm();
  });
  return den > 0 ? std::sqrt(num / den) : 0;
}

}  // namespace slitmap
