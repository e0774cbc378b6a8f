// The conforming 2:1 refinement of the lattice grid (adaptive_grid.h): whatever is refined,
// the result is an all-quad, manifold, consistently oriented mesh of the same surface (the
// periodic band, slits kept as boundaries), every quad a convex lattice polygon, with exactly
// one valence-3 and one valence-5 vertex per corner template; random grids and targets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <random>
#include <set>

#include "slitmap/quad/adaptive_grid.h"
#include "slitmap/util/error.h"
#include "fuzz/adaptive_grid_properties.h"

using namespace slitmap;
using slitmap::test::Checked;
using slitmap::test::check;

namespace {

LatticeGrid band(int columns, int rows, int levels) {
  LatticeGrid g;
  g.columns = columns;
  g.rows = rows;
  g.levels = levels;
  g.hedge.assign(size_t(rows + 1) * size_t(columns), LatticeGrid::Interior);
  for (int j = 0; j < columns; ++j) {
    g.hedge[size_t(j)] = LatticeGrid::Free;
    g.hedge[size_t(rows) * size_t(columns) + size_t(j)] = LatticeGrid::Free;
  }
  return g;
}

}  // namespace

TEST(AdaptiveGrid, LevelZeroIsTheBaseGrid) {
  const LatticeGrid g = band(7, 3, 0);
  const AdaptiveGrid A = refineLatticeGrid(g, [](long, long, long, long) { return 1.0; }, 0.5, 100000);
  EXPECT_EQ(A.quads.size(), 21u);
  EXPECT_EQ(A.points.size(), 28u);
  EXPECT_EQ(A.refined, 0);
  const Checked c = check(g, A);
  EXPECT_EQ(c.bad_edges, 0);
  EXPECT_EQ(c.concave, 0);
  EXPECT_EQ(c.euler, 0);  // an annulus
}

TEST(AdaptiveGrid, OneRefinedCellIsClosedByTemplates) {
  // One cell in the middle of a 12 x 8 band split in four: its column lines end on gamma_0 /
  // gamma_1, its row lines turn, each turn one valence-3 and one valence-5 vertex.
  const LatticeGrid g = band(12, 8, 1);
  const long S = g.scale();
  auto size = [&](long x0, long y0, long, long) { return (x0 / S == 5 && y0 / S == 4) ? 10.0 : 0.0; };
  const AdaptiveGrid A = refineLatticeGrid(g, size, 1.0, 100000);
  EXPECT_EQ(A.refined, 1);
  EXPECT_EQ(A.turns, 2);  // the row line's two ends
  const Checked c = check(g, A);
  EXPECT_EQ(c.bad_edges, 0);
  EXPECT_EQ(c.concave, 0);
  EXPECT_EQ(c.stray_boundary, 0);
  EXPECT_EQ(c.euler, 0);
  EXPECT_EQ(c.valence3, 2);
  EXPECT_EQ(c.valence5plus, 2);
  // 96 cells, 4 children for one, the refined cell's column passes through 7 more cells,
  // and each turn's column line runs on to a boundary.
  EXPECT_GT(A.quads.size(), 96u + 3u + 7u);
}

TEST(AdaptiveGrid, RandomTargetsGiveConformingMeshes) {
  std::mt19937 rng(12345);
  for (int trial = 0; trial < 60; ++trial) {
    const int m = 4 + int(rng() % 14), n = 1 + int(rng() % 9), levels = 1 + int(rng() % 3);
    LatticeGrid g = band(m, n, levels);
    // A few slits: Free runs of interior row edges.
    long slit_edges = 0;
    for (int k = 0; k < int(rng() % 3) && n > 1; ++k) {
      // at least two edges (the remesh's narrowest slit spans two columns: one edge would be a
      // hole of zero width with no vertex inside)
      const int r = 1 + int(rng() % unsigned(n - 1)), j0 = int(rng() % unsigned(m)), len = 2 + int(rng() % unsigned(m - 3));
      for (int j = j0; j < j0 + len; ++j) g.hedge[size_t(r) * size_t(m) + size_t(j % m)] = LatticeGrid::Free;
    }
    for (size_t e = size_t(m); e < size_t(n) * size_t(m); ++e) slit_edges += g.hedge[e] == LatticeGrid::Free;
    std::vector<double> field(size_t(m) * size_t(n) * 64);
    for (auto& x : field) x = std::uniform_real_distribution<double>(0, 1)(rng);
    const long S = g.scale();
    auto size = [&](long x0, long y0, long x1, long y1) {
      // a rough field sampled at the face centre, larger for larger faces
      const long cx = ((x0 + x1) / 2) % g.period(), cy = (y0 + y1) / 2;
      const size_t i = size_t((cy * 8 / S) % (n * 8)) * size_t(m) * 8 + size_t(cx * 8 / S);
      return field[i % field.size()] * double(std::max(x1 - x0, y1 - y0)) / double(S);
    };
    const double target = std::uniform_real_distribution<double>(0.05, 0.6)(rng);
    const AdaptiveGrid A = refineLatticeGrid(g, size, target, 5000000);
    const Checked c = check(g, A);
    const Checked base = check(g, refineLatticeGrid(g, size, INFINITY, 5000000));
    SCOPED_TRACE("trial " + std::to_string(trial) + ": " + std::to_string(m) + "x" + std::to_string(n) + " levels " +
                 std::to_string(levels) + " target " + std::to_string(target));
    EXPECT_EQ(c.bad_edges, 0);
    EXPECT_EQ(c.concave, 0);
    EXPECT_EQ(c.stray_boundary, 0);
    // Refinement keeps the topology: a slit stitched shut (copies mixed up) would raise it.
    EXPECT_EQ(c.euler, base.euler);
    EXPECT_EQ(c.valence3, A.turns);
    // Same input, same output.
    const AdaptiveGrid B = refineLatticeGrid(g, size, target, 5000000);
    EXPECT_EQ(A.quads, B.quads);
  }
}

TEST(AdaptiveGrid, CapRowsGetNoPoints) {
  // Fixed rows (a pole cap's) keep exactly their base vertices: a column line about to reach
  // one turns; where several would, the refinement gives up (LatticeRefinementStopped, and
  // the remesh keeps the tensor grid), never leaving a point on the row or a hanging point.
  std::mt19937 rng(777);
  int succeeded = 0, gave_up = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int m = 4 + int(rng() % 10), n = 5 + int(rng() % 8), levels = 1 + int(rng() % 2);
    LatticeGrid g = band(m, n, levels);
    for (int j = 0; j < m; ++j) g.hedge[size_t(j)] = LatticeGrid::Fixed;
    if (trial % 2) for (int j = 0; j < m; ++j) g.hedge[size_t(n) * size_t(m) + size_t(j)] = LatticeGrid::Fixed;
    const long S = g.scale();
    const long hot_x = long(rng() % unsigned(m)) * S, hot_y = long(rng() % unsigned(n)) * S;
    auto size = [&](long x0, long y0, long x1, long y1) {
      const double d = std::hypot(double(x0 - hot_x), double(y0 - hot_y)) / double(S);
      return double(x1 - x0 + y1 - y0) / double(S) / (1 + d);
    };
    try {
      const AdaptiveGrid A = refineLatticeGrid(g, size, 0.7, 1000000);
      long on_cap_row = 0;
      for (const auto& p : A.points) on_cap_row += p.y == 0 || (trial % 2 && p.y == long(n) * S);
      EXPECT_EQ(on_cap_row, trial % 2 ? 2 * m : m) << trial;
      const Checked c = check(g, A);
      EXPECT_EQ(c.bad_edges, 0) << trial;
      EXPECT_EQ(c.concave, 0) << trial;
      ++succeeded;
    } catch (const LatticeRefinementStopped& e) {
      EXPECT_FALSE(e.face_limit) << trial;
      ++gave_up;
    }
  }
  std::printf("cap rows: %d refined, %d gave up\n", succeeded, gave_up);
  EXPECT_GT(succeeded, 20);
}

TEST(AdaptiveGrid, RunawayRefinementIsStopped) {
  const LatticeGrid g = band(40, 40, 4);
  EXPECT_THROW(refineLatticeGrid(g, [](long, long, long, long) { return 1.0; }, 0.0, 1000), LatticeRefinementStopped);
  // Malformed grids are refused: too few columns, a first row that is no boundary.
  EXPECT_THROW(refineLatticeGrid(band(3, 4, 1), [](long, long, long, long) { return 0.0; }, 1.0, 1000), InternalError);
  LatticeGrid open = band(6, 4, 1);
  open.hedge[2] = LatticeGrid::Interior;
  EXPECT_THROW(refineLatticeGrid(open, [](long, long, long, long) { return 0.0; }, 1.0, 1000), InternalError);
}
