// The fold untangler (Garanzha et al. 2021 regularized Winslow functional on the folds'
// neighbourhood): folds a single vertex cannot undo, a patch collapsed onto one point, a
// fold against a sliding boundary (which must keep its level exactly), a fold without free
// vertices (reported, left alone), determinism.
#include <gtest/gtest.h>

#include <cmath>

#include "slitmap/atlas/fold_untangle.h"

using namespace slitmap;

namespace {

// An n x n grid of the unit square, two counter-clockwise triangles per cell; the reference
// (the "surface") is the undeformed grid. Boundary vertices are held unless told otherwise.
struct Grid {
  int n;
  FoldMesh m;
  std::vector<double> X, Y;
  int id(int i, int j) const { return j * (n + 1) + i; }
  explicit Grid(int n_) : n(n_) {
    X.resize(size_t((n + 1) * (n + 1)));
    Y.resize(X.size());
    m.free_x.assign(X.size(), 0);
    m.free_y.assign(X.size(), 0);
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        X[size_t(id(i, j))] = double(i) / n;
        Y[size_t(id(i, j))] = double(j) / n;
        const bool inside = i > 0 && i < n && j > 0 && j < n;
        m.free_x[size_t(id(i, j))] = m.free_y[size_t(id(i, j))] = inside;
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        add({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        add({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      }
  }
  void add(std::array<int, 3> t) {
    m.tri.push_back(t);
    m.x_offset.push_back({0, 0, 0});
    const double x0 = X[size_t(t[0])], y0 = Y[size_t(t[0])];
    const double e1x = X[size_t(t[1])] - x0, e1y = Y[size_t(t[1])] - y0;
    const double e2x = X[size_t(t[2])] - x0, e2y = Y[size_t(t[2])] - y0;
    const double det = e1x * e2y - e1y * e2x;
    // rows of the gradient operator in the reference's own (x, y) frame
    m.grad_op.push_back({-(e2y - e1y) / det, e2y / det, -e1y / det, -(e1x - e2x) / det, -e2x / det, e1x / det});
    m.area.push_back(0.5 * det);
  }
  long folds() const {
    long k = 0;
    for (size_t f = 0; f < m.tri.size(); ++f) k += foldDet(m, int(f), X, Y) > 0 ? 0 : 1;
    return k;
  }
  double minDetRatio() const {  // smallest det / reference det
    double r = 1e300;
    for (size_t f = 0; f < m.tri.size(); ++f) r = std::min(r, 0.5 * foldDet(m, int(f), X, Y) / m.area[f]);
    return r;
  }
};

}  // namespace

TEST(FoldUntangle, GradientOperatorReproducesTheIdentity) {
  Grid g(4);
  for (size_t f = 0; f < g.m.tri.size(); ++f) {
    const auto& D = g.m.grad_op[f];
    double J[4] = {0, 0, 0, 0};
    for (int c = 0; c < 3; ++c) {
      const int v = g.m.tri[f][size_t(c)];
      J[0] += D[size_t(c)] * g.X[size_t(v)], J[1] += D[size_t(3 + c)] * g.X[size_t(v)];
      J[2] += D[size_t(c)] * g.Y[size_t(v)], J[3] += D[size_t(3 + c)] * g.Y[size_t(v)];
    }
    EXPECT_NEAR(J[0], 1, 1e-12);
    EXPECT_NEAR(J[1], 0, 1e-12);
    EXPECT_NEAR(J[2], 0, 1e-12);
    EXPECT_NEAR(J[3], 1, 1e-12);
  }
}

TEST(FoldUntangle, FoldsOfSeveralVerticesAreRemoved) {
  Grid g(12);
  // a 3 x 3 block of interior vertices mirrored across its corner: many folds, none of them
  // undone by moving one vertex alone
  for (int j = 4; j <= 6; ++j)
    for (int i = 4; i <= 6; ++i) {
      const int v = g.id(i, j);
      g.X[size_t(v)] = 2 * 4.0 / 12 - g.X[size_t(v)] + 0.3;
      g.Y[size_t(v)] = 2 * 4.0 / 12 - g.Y[size_t(v)] + 0.25;
    }
  const long before = g.folds();
  ASSERT_GT(before, 5);
  const std::vector<double> bx = g.X, by = g.Y;
  const UntangleResult r = untangleFolds2D(g.m, g.X, g.Y);
  EXPECT_EQ(r.folds_before, before);
  EXPECT_EQ(r.folds_after, 0);
  EXPECT_EQ(g.folds(), 0);
  EXPECT_GT(g.minDetRatio(), 1e-3);
  for (size_t v = 0; v < g.X.size(); ++v)
    if (!g.m.free_x[v]) {
      EXPECT_EQ(g.X[v], bx[v]) << v;
    }
  // deterministic
  Grid h(12);
  h.X = bx, h.Y = by;
  untangleFolds2D(h.m, h.X, h.Y);
  EXPECT_EQ(h.X, g.X);
  EXPECT_EQ(h.Y, g.Y);
}

TEST(FoldUntangle, APatchCollapsedOntoOnePointIsSpreadOut) {
  Grid g(12);
  for (int j = 3; j <= 8; ++j)
    for (int i = 3; i <= 8; ++i) g.X[size_t(g.id(i, j))] = 0.5, g.Y[size_t(g.id(i, j))] = 0.5;
  const UntangleResult r = untangleFolds2D(g.m, g.X, g.Y);
  EXPECT_GT(r.folds_before, 0);
  EXPECT_EQ(r.folds_after, 0);
  EXPECT_GT(g.minDetRatio(), 1e-3);  // no sliver left: a flip-free descent can start here
}

TEST(FoldUntangle, SlidingBoundaryKeepsItsLevel) {
  Grid g(10);
  // the bottom row slides in X (free_x), its Y is held at 0
  for (int i = 1; i < 10; ++i) g.m.free_x[size_t(g.id(i, 0))] = 1;
  // an interior vertex pushed below the bottom edge, and a bottom vertex past its neighbour
  g.Y[size_t(g.id(5, 1))] = -0.05;
  g.X[size_t(g.id(3, 0))] = 0.45;
  ASSERT_GT(g.folds(), 0);
  const UntangleResult r = untangleFolds2D(g.m, g.X, g.Y);
  EXPECT_EQ(r.folds_after, 0);
  for (int i = 0; i <= 10; ++i) EXPECT_EQ(g.Y[size_t(g.id(i, 0))], 0.0) << i;
  for (int i = 0; i < 10; ++i) EXPECT_LT(g.X[size_t(g.id(i, 0))], g.X[size_t(g.id(i + 1, 0))]) << i;
}

TEST(FoldUntangle, AFoldWithoutFreeVerticesIsReportedAndLeftAlone) {
  Grid g(6);
  g.m.free_x.assign(g.X.size(), 0);
  g.m.free_y.assign(g.X.size(), 0);
  g.X[size_t(g.id(2, 2))] = 0.9;  // folds the triangles around an interior vertex that is held
  const long before = g.folds();
  ASSERT_GT(before, 0);
  const std::vector<double> bx = g.X, by = g.Y;
  const UntangleResult r = untangleFolds2D(g.m, g.X, g.Y);
  EXPECT_EQ(r.folds_before, before);
  EXPECT_EQ(r.folds_after, before);
  EXPECT_EQ(g.X, bx);
  EXPECT_EQ(g.Y, by);
}

TEST(FoldUntangle, SliversCollapsedAgainstNormalNeighboursAreSpreadOut) {
  Grid g(12);
  // a 3 x 3 block shrunk by 1e-12 about its centre: every face positive, some 1e-24 of the
  // others' area (a smooth crush would shrink the neighbours too)
  const double cx = 6.0 / 12, cy = 6.0 / 12;
  for (int j = 5; j <= 7; ++j)
    for (int i = 5; i <= 7; ++i) {
      const int v = g.id(i, j);
      g.X[size_t(v)] = cx + 1e-12 * (g.X[size_t(v)] - cx);
      g.Y[size_t(v)] = cy + 1e-12 * (g.Y[size_t(v)] - cy);
    }
  ASSERT_EQ(g.folds(), 0);
  const UntangleResult r = untangleFolds2D(g.m, g.X, g.Y);
  EXPECT_GT(r.slivers_before, 0);
  EXPECT_EQ(r.slivers_after, 0);
  EXPECT_EQ(r.folds_after, 0);
  EXPECT_GT(g.minDetRatio(), 1e-3);
}
