// The properties fuzz_distance checks (surface_distance.h), shared with the regression test
// of its findings: the bytes make a small triangle soup (coordinates from 16-bit integers, so
// every value is finite; repeated and collinear corners allowed) and query points. Returns
// the first property violated, or nullptr: the closest point on a triangle is no farther
// than its corners and than points of it; the KdBVH query returns the brute-force minimum
// over all triangles; a line hit is on the surface and within its range.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "slitmap/displace/surface_distance.h"

namespace slitmap::fuzz {

struct DistanceBytes {
  const uint8_t* p;
  size_t n, i = 0;
  int next16() {
    int v = 0;
    for (int k = 0; k < 2; ++k) v = (v << 8) | (i < n ? p[i++] : 0);
    return int(int16_t(uint16_t(v)));
  }
  double coord() { return next16() / 1024.0; }
  Eigen::Vector3d point() {
    const double x = coord(), y = coord();
    return Eigen::Vector3d(x, y, coord());
  }
};

inline const char* distanceViolation(const uint8_t* data, size_t size) {
  if (size < 4) return nullptr;
  DistanceBytes b{data, size};
  const int nv = 3 + int(data[0] % 30), nt = 1 + int(data[1] % 40);
  b.i = 2;
  std::vector<Eigen::Vector3d> P;
  for (int k = 0; k < nv; ++k) P.push_back(b.point());
  std::vector<std::array<int, 3>> T;
  for (int k = 0; k < nt; ++k) {
    const int x = b.next16(), y = b.next16(), z = b.next16();
    T.push_back({((x % nv) + nv) % nv, ((y % nv) + nv) % nv, ((z % nv) + nv) % nv});
  }
  const TriangleBvh bvh(P, T);
  for (int q = 0; q < 8; ++q) {
    const Eigen::Vector3d x = b.point();
    double best = 1e300;
    for (const auto& t : T) {
      const Eigen::Vector3d &a = P[size_t(t[0])], &c1 = P[size_t(t[1])], &c2 = P[size_t(t[2])];
      const Eigen::Vector3d y = closestPointOnTriangle(x, a, c1, c2);
      const double d = (y - x).norm();
      if (!std::isfinite(d)) return "closest point not finite";
      const double tol = 1e-9 * (1 + x.norm() + a.norm() + c1.norm() + c2.norm());
      if (d > (a - x).norm() + tol || d > (c1 - x).norm() + tol || d > (c2 - x).norm() + tol)
        return "closest point farther than a corner";
      for (double s : {0.25, 0.5}) {
        const Eigen::Vector3d on = a + s * (c1 - a) + 0.25 * (c2 - a);
        if (d > (on - x).norm() + tol) return "closest point farther than a point of the triangle";
      }
      best = std::min(best, d);
    }
    if (std::abs(bvh.closest(x).distance - best) > 1e-9 * (1 + best)) return "BVH closest differs from brute force";
    const Eigen::Vector3d dir = b.point();
    if (dir.norm() < 1e-3) continue;
    double h = 0;
    if (bvh.nearestLineHit(x, dir.normalized(), 100.0, h)) {
      if (!std::isfinite(h) || std::abs(h) > 100.0) return "line hit outside its range";
      const Eigen::Vector3d hit = x + h * dir.normalized();
      if (bvh.closest(hit).distance > 1e-6 * (1 + hit.norm())) return "line hit not on the surface";
    }
  }
  return nullptr;
}

}  // namespace slitmap::fuzz
