#include "slitmap/displace/surface_distance.h"

#include <Eigen/Geometry>
#include <unsupported/Eigen/BVH>
#include <algorithm>
#include <cmath>
#include <limits>
#include <exception>
#include <thread>

namespace slitmap {

Eigen::Vector3d closestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  // A degenerate triangle (repeated or collinear corners; fuzz_distance found the 0/0 of the
  // edge regions on one): the nearest point of its three edges.
  if (!(ab.cross(ac).squaredNorm() > 1e-24 * ab.squaredNorm() * ac.squaredNorm()) || ab.squaredNorm() == 0 ||
      ac.squaredNorm() == 0) {
    auto onSegment = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
      const Eigen::Vector3d e = y - x;
      const double l2 = e.squaredNorm();
      return l2 > 0 ? Eigen::Vector3d(x + std::clamp((p - x).dot(e) / l2, 0.0, 1.0) * e) : x;
    };
    Eigen::Vector3d best = onSegment(a, b);
    for (const Eigen::Vector3d& x : {onSegment(b, c), onSegment(c, a)})
      if ((x - p).squaredNorm() < (best - p).squaredNorm()) best = x;
    return best;
  }
  // Ericson 5.1.5: find the Voronoi region of p (vertex, edge or face) from dot products.
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = va + vb + vc;
  const double v = vb / denom, w = vc / denom;
  return a + v * ab + w * ac;
}

struct TriangleBvh::Impl {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 3>> triangles;
  Eigen::KdBVH<double, 3, int> tree;
  const Eigen::Vector3d& corner(int t, int k) const { return points[size_t(triangles[size_t(t)][size_t(k)])]; }
};

TriangleBvh::TriangleBvh(std::vector<Eigen::Vector3d> points, std::vector<std::array<int, 3>> triangles)
    : impl_(std::make_unique<Impl>()) {
  impl_->points = std::move(points);
  impl_->triangles = std::move(triangles);
  std::vector<int> ids(impl_->triangles.size());
  std::vector<Eigen::AlignedBox3d> boxes(ids.size());
  for (size_t t = 0; t < ids.size(); ++t) {
    ids[t] = int(t);
    for (int k = 0; k < 3; ++k) boxes[t].extend(impl_->corner(int(t), k));
  }
  impl_->tree.init(ids.begin(), ids.end(), boxes.begin(), boxes.end());
}

TriangleBvh::~TriangleBvh() = default;

namespace {

// BVMinimize's query: squared distances, the best point kept.
struct ClosestQuery {
  typedef double Scalar;
  const TriangleBvh* bvh;
  const std::vector<Eigen::Vector3d>* points;
  const std::vector<std::array<int, 3>>* triangles;
  Eigen::Vector3d q;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  int triangle = -1;
  double minimumOnVolume(const Eigen::AlignedBox3d& box) const { return box.squaredExteriorDistance(q); }
  double minimumOnObject(int t) {
    const auto& tri = (*triangles)[size_t(t)];
    const Eigen::Vector3d x = closestPointOnTriangle(q, (*points)[size_t(tri[0])], (*points)[size_t(tri[1])], (*points)[size_t(tri[2])]);
    const double d2 = (x - q).squaredNorm();
    if (d2 < best || (d2 == best && t < triangle)) {
      best = d2;
      point = x;
      triangle = t;
    }
    return d2;
  }
};

// BVIntersect's query: the line o + h d, |h| <= range (shrunk to the best hit so far).
struct LineQuery {
  const std::vector<Eigen::Vector3d>* points;
  const std::vector<std::array<int, 3>>* triangles;
  Eigen::Vector3d o, d;
  double range;
  bool hit = false;
  double h = 0;
  bool intersectVolume(const Eigen::AlignedBox3d& box) const {
    double lo = -range, hi = range;  // slab test on the segment h in [-range, range]
    for (int a = 0; a < 3; ++a) {
      if (std::abs(d[a]) < 1e-300) {
        if (o[a] < box.min()[a] || o[a] > box.max()[a]) return false;
        continue;
      }
      double t0 = (box.min()[a] - o[a]) / d[a], t1 = (box.max()[a] - o[a]) / d[a];
      if (t0 > t1) std::swap(t0, t1);
      lo = std::max(lo, t0);
      hi = std::min(hi, t1);
      if (lo > hi) return false;
    }
    return true;
  }
  bool intersectObject(int t) {
    // Moeller-Trumbore without the sign restriction on h.
    const auto& tri = (*triangles)[size_t(t)];
    const Eigen::Vector3d& a = (*points)[size_t(tri[0])];
    const Eigen::Vector3d e1 = (*points)[size_t(tri[1])] - a, e2 = (*points)[size_t(tri[2])] - a;
    const Eigen::Vector3d pv = d.cross(e2);
    const double det = e1.dot(pv);
    // Parallel to the plane, or a degenerate triangle (its det is rounding: fuzz_distance
    // found "hits" off the surface on repeated corners).
    if (!(std::abs(det) > 1e-12 * e1.norm() * e2.norm())) return false;
    const Eigen::Vector3d tv = o - a;
    const double u = tv.dot(pv) / det;
    if (u < 0 || u > 1) return false;
    const Eigen::Vector3d qv = tv.cross(e1);
    const double v = d.dot(qv) / det;
    if (v < 0 || u + v > 1) return false;
    const double hh = e2.dot(qv) / det;
    if (std::abs(hh) <= range && (!hit || std::abs(hh) < std::abs(h))) {
      hit = true;
      h = hh;
      range = std::abs(hh);
    }
    return false;
  }
};

}  // namespace

ClosestPoint TriangleBvh::closest(const Eigen::Vector3d& q) const {
  ClosestQuery query{this, &impl_->points, &impl_->triangles, q};
  ClosestPoint out;
  if (impl_->triangles.empty()) return out;
  Eigen::BVMinimize(impl_->tree, query);
  out.distance = std::sqrt(query.best);
  out.point = query.point;
  out.triangle = query.triangle;
  return out;
}

bool TriangleBvh::nearestLineHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_abs_h, double& h) const {
  LineQuery query{&impl_->points, &impl_->triangles, o, d, max_abs_h};
  if (impl_->triangles.empty()) return false;
  Eigen::BVIntersect(impl_->tree, query);
  h = query.h;
  return query.hit;
}

SurfaceDistance surfaceDistance(const std::vector<Eigen::Vector3d>& P, const std::vector<std::array<int, 3>>& T,
                                const TriangleBvh& b, double diagonal, int threads) {
  std::vector<double> weight(P.size(), 0.0), dist(P.size(), 0.0);
  for (const auto& t : T) {
    const double a = 0.5 * (P[size_t(t[1])] - P[size_t(t[0])]).cross(P[size_t(t[2])] - P[size_t(t[0])]).norm();
    for (int k = 0; k < 3; ++k) weight[size_t(t[size_t(k)])] += a / 3;
  }
  const int n = std::max(1, threads);
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k)
    pool.emplace_back([&, k] {
      try {
        for (size_t i = P.size() * size_t(k) / size_t(n); i < P.size() * size_t(k + 1) / size_t(n); ++i)
          if (weight[i] > 0) dist[i] = b.closest(P[i]).distance;
      } catch (...) {
        errors[size_t(k)] = std::current_exception();
      }
    });
  for (auto& t : pool) t.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
  SurfaceDistance out;
  double sw = 0, s2 = 0;
  for (size_t i = 0; i < P.size(); ++i) {
    if (!(weight[i] > 0)) continue;
    sw += weight[i];
    s2 += weight[i] * dist[i] * dist[i];
    out.max = std::max(out.max, dist[i]);
    ++out.samples;
  }
  const double scale = diagonal > 0 ? 1.0 / diagonal : 1.0;
  out.rms = sw > 0 ? std::sqrt(s2 / sw) * scale : 0;
  out.max *= scale;
  return out;
}

}  // namespace slitmap
