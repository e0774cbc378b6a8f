// Properties of a refined lattice grid (adaptive_grid.h), shared by test_adaptive_grid and
// the fuzz_adaptive_grid target: edge use (each directed edge once: no flip, no complex
// edge), convex corners in the lattice plane, boundary edges only on Free row edges (a
// hanging point shows as a stray boundary edge), Euler characteristic, interior valences.
#pragma once

#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>

#include "slitmap/quad/adaptive_grid.h"

namespace slitmap::test {

struct Checked {
  long boundary_edges = 0, interior_edges = 0, bad_edges = 0, concave = 0;
  long stray_boundary = 0;  // boundary edges not on a Free row edge: a hanging point left
  long euler = 0;
  long valence3 = 0, valence5plus = 0;
};

// Edge use, orientation, convexity (in the lattice plane, x unwrapped per quad) and interior
// valences of the refined grid.
inline Checked check(const LatticeGrid& g, const AdaptiveGrid& A) {
  Checked c;
  const long P = g.period();
  std::map<std::pair<int, int>, int> directed;
  for (const auto& q : A.quads) {
    double x[4], y[4];
    for (int k = 0; k < 4; ++k) {
      const LatticePoint& p = A.points[size_t(q[size_t(k)])];
      x[k] = double(p.x);
      y[k] = double(p.y);
    }
    for (int k = 1; k < 4; ++k) {  // unwrap across the seam
      if (x[k] - x[0] > P / 2.0) x[k] -= double(P);
      if (x[0] - x[k] > P / 2.0) x[k] += double(P);
    }
    for (int k = 0; k < 4; ++k) {
      const int a = (k + 3) % 4, b = (k + 1) % 4;
      // x right, y down: the base cells run (x0,y0) (x1,y0) (x1,y1) (x0,y1), cross > 0
      const double cross = (x[k] - x[a]) * (y[b] - y[k]) - (y[k] - y[a]) * (x[b] - x[k]);
      if (!(cross > 0)) ++c.concave;
      ++directed[{q[size_t(k)], q[size_t((k + 1) % 4)]}];
    }
  }
  std::set<std::pair<int, int>> undirected;
  for (const auto& [e, n] : directed) {
    if (n != 1) ++c.bad_edges;  // the same directed edge twice: flipped or non-manifold
    const auto key = std::minmax(e.first, e.second);
    if (!undirected.insert(key).second) continue;
    const bool twin = directed.count({e.second, e.first}) > 0;
    (twin ? c.interior_edges : c.boundary_edges) += 1;
    if (!twin) {
      const LatticePoint &a = A.points[size_t(e.first)], &b = A.points[size_t(e.second)];
      const long S = g.scale();
      long xm = (a.x + b.x) / 2;
      if (std::abs(a.x - b.x) > P / 2) xm = (xm + P / 2) % P;
      if (a.y != b.y || a.y % S != 0 || g.edge(a.y / S, xm / S) != LatticeGrid::Free) ++c.stray_boundary;
    }
  }
  c.euler = long(A.points.size()) - long(undirected.size()) + long(A.quads.size());
  std::map<int, int> valence;
  std::set<int> on_boundary;
  for (const auto& e : undirected) {
    ++valence[e.first];
    ++valence[e.second];
    if (!directed.count({e.second, e.first}) || !directed.count({e.first, e.second})) {
      on_boundary.insert(e.first);
      on_boundary.insert(e.second);
    }
  }
  for (const auto& [v, n] : valence) {
    if (on_boundary.count(v)) continue;
    if (n == 3) ++c.valence3;
    if (n >= 5) ++c.valence5plus;
  }
  return c;
}

}  // namespace slitmap::test
