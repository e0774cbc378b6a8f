#include "slitmap/quad/pole_cap.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "slitmap/util/error.h"

namespace slitmap {

int poleCapRings(int m) { return std::max(1, int(std::lround(m / 20.0))); }

long poleCapQuads(int m) { return long(m / 4) * (m / 4) + long(poleCapRings(m)) * m; }

std::pair<size_t, size_t> addPoleCap(QuadMesh& Q, const std::vector<int>& row, const std::vector<double>& angle,
                                     const CapSurface& surface) {
  if (row.size() < 4 || row.size() % 4 != 0) throw InternalError("pole cap: the row needs a multiple of 4 vertices");
  if (angle.size() != row.size()) throw InternalError("pole cap: one angle per row vertex");
  const int m = int(row.size()), k = m / 4, na = poleCapRings(m);
  auto rowVertex = [&](int w) { return row[size_t(((w % m) + m) % m)]; };
  auto addCapVertex = [&](const Eigen::Vector2d& xy, int) {
    Eigen::Vector3d p;
    Eigen::Vector2d t;
    surface(xy, p, t);
    Q.points.push_back(p);
    Q.tau.push_back(t);
    return int(Q.points.size()) - 1;
  };
  std::vector<Eigen::Vector2d> ring2d(static_cast<size_t>(m)), square(static_cast<size_t>(m));
  for (int w = 0; w < m; ++w) ring2d[size_t(w)] = Eigen::Vector2d(std::cos(angle[size_t(w)]), std::sin(angle[size_t(w)]));
  // The inner quadrilateral: corners at 0.8 of the disk radius in the directions of walk
  // steps 0, k, 2k, 3k; each side point where the ray toward its row vertex meets the
  // side, so the rings between stay radial however unevenly the row is spaced.
  const double sc = 0.8;
  Eigen::Vector2d C[5];
  for (int c = 0; c < 4; ++c) C[c] = sc * ring2d[size_t(c * k)];
  C[4] = C[0];
  for (int w = 0; w < m; ++w) {
    const Eigen::Vector2d a = C[w / k], b = C[w / k + 1], d = ring2d[size_t(w)];
    // Solve a + t (b - a) = s d for t (2x2, Cramer); fall back to even spacing.
    const Eigen::Vector2d e = b - a;
    const double det = d.x() * (-e.y()) - d.y() * (-e.x());
    double t = double(w % k) / k;
    if (std::abs(det) > 1e-12) {
      const double tt = (d.x() * a.y() - d.y() * a.x()) / det;
      if (tt >= 0 && tt <= 1) t = tt;
    }
    square[size_t(w)] = a + t * e;
  }
  // Rings: level 0 is the row, level na the square.
  std::vector<std::vector<int>> ring(size_t(na) + 1, std::vector<int>(size_t(m)));
  for (int w = 0; w < m; ++w) ring[0][size_t(w)] = rowVertex(w);
  for (int l = 1; l <= na; ++l)
    for (int w = 0; w < m; ++w) {
      const double lam = double(l) / na;
      ring[size_t(l)][size_t(w)] = addCapVertex((1 - lam) * ring2d[size_t(w)] + lam * square[size_t(w)], w);
    }
  const size_t begin = Q.quads.size();
  for (int l = 0; l < na; ++l)
    for (int w = 0; w < m; ++w) {
      const size_t w1 = size_t((w + 1) % m);
      Q.quads.push_back({ring[size_t(l)][size_t(w)], ring[size_t(l)][w1], ring[size_t(l) + 1][w1], ring[size_t(l) + 1][size_t(w)]});
    }
  // The k x k grid inside the square: boundary (a, b) is walk step walkOf(a, b).
  auto walkOf = [&](int a, int b) {
    if (b == 0) return a;
    if (a == k) return k + b;
    if (b == k) return 3 * k - a;
    return (4 * k - b) % (4 * k);
  };
  std::vector<int> vid(size_t(k + 1) * size_t(k + 1), -1);
  auto at = [&](int a, int b) -> int& { return vid[size_t(a) * size_t(k + 1) + size_t(b)]; };
  for (int a = 0; a <= k; ++a)
    for (int b = 0; b <= k; ++b) {
      if (a == 0 || b == 0 || a == k || b == k) {
        at(a, b) = ring[size_t(na)][size_t(walkOf(a, b))];
        continue;
      }
      // Coons patch of the four sides (their points as placed above).
      const double x = double(a) / k, y = double(b) / k;
      auto side = [&](int aa, int bb) { return square[size_t(walkOf(aa, bb))]; };
      const Eigen::Vector2d xy = (1 - y) * side(a, 0) + y * side(a, k) + (1 - x) * side(0, b) + x * side(k, b) -
                                 ((1 - x) * (1 - y) * C[0] + x * (1 - y) * C[1] + x * y * C[2] + (1 - x) * y * C[3]);
      at(a, b) = addCapVertex(xy, walkOf(a, 0));
    }
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b) Q.quads.push_back({at(a, b), at(a + 1, b), at(a + 1, b + 1), at(a, b + 1)});
  return {begin, Q.quads.size()};
}

}  // namespace slitmap
