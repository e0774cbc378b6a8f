#include "slitmap/quad/lattice_surface.h"

#include <algorithm>
#include <cmath>

#include "slitmap/util/error.h"

namespace slitmap {

namespace {
constexpr double kTwoPi = 2 * M_PI;
}

LatticeSurface::LatticeSurface(const TriMesh& M, const SlitMap& S, const DomainLocator& loc, const LatticeFrame& f,
                               bool with_vertices)
    : mesh_(M), loc_(loc), f_(f), scale_(f.grid.scale()), period_(f.grid.period()), bottom_(long(f.grid.rows) * f.grid.scale()) {
  if (!with_vertices) return;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (auto vh : M.vertices()) {
    const auto& p = M.point(vh);
    lo = lo.cwiseMin(Eigen::Vector3d(p[0], p[1], p[2]));
    hi = hi.cwiseMax(Eigen::Vector3d(p[0], p[1], p[2]));
  }
  diag_ = (hi - lo).norm() > 0 ? (hi - lo).norm() : 1.0;
  // Interior vertices by base cell, at their lattice coordinates (the inverse of domainPoint,
  // rows taken at their row level; boundary vertices would be ambiguous across a slit).
  const size_t m = size_t(f.grid.columns), R = f.row_u.size();
  cell_vertices_.resize(size_t(f.grid.rows) * m);
  for (auto vh : M.vertices()) {
    if (M.is_boundary(vh) || M.is_isolated(vh)) continue;
    const double u = S.u[size_t(vh.idx())];
    double v = S.v[size_t(M.halfedge_handle(vh).idx())];
    v -= kTwoPi * std::floor(v / kTwoPi);
    if (u > f.row_u[0] || u < f.row_u[R - 1]) continue;  // under a pole cap
    const size_t j = std::min(size_t(std::upper_bound(f.col_v.begin(), f.col_v.end(), v) - f.col_v.begin()), m) - 1;
    // The rows' levels along column edge j (a snapped row: its slit's own level), decreasing
    // in r: the band r with level(r) >= u >= level(r + 1), by bisection.
    auto level = [&](size_t r) { return f.edge_u[r][j]; };
    size_t lo = 0, hi = R - 1;
    while (hi - lo > 1) {
      const size_t mid = (lo + hi) / 2;
      (level(mid) > u ? lo : hi) = mid;
    }
    const size_t r = lo;
    if (!(level(r) > level(r + 1))) continue;
    const double x = (double(j) + (v - f.col_v[j]) / (f.col_v[j + 1] - f.col_v[j])) * double(scale_);
    const double y = (double(r) + std::clamp((level(r) - u) / (level(r) - level(r + 1)), 0.0, 1.0)) * double(scale_);
    cell_vertices_[r * m + j].emplace_back(vh.idx(), Eigen::Vector2d(x, y));
  }
}

double LatticeSurface::rowLevel(long r, long x) const {
  const size_t j = size_t(x / scale_);
  return x % scale_ == 0 ? f_.vertex_u[size_t(r)][j] : f_.edge_u[size_t(r)][j];
}

void LatticeSurface::domainPoint(long x, long y, int side, double& u, double& v, double& probe) const {
  x %= period_;
  const size_t j = size_t(x / scale_);
  v = f_.col_v[j] + double(x % scale_) / double(scale_) * (f_.col_v[j + 1] - f_.col_v[j]);
  const long r = y / scale_;
  const double fy = double(y % scale_) / double(scale_);
  u = fy == 0 ? rowLevel(r, x) : (1 - fy) * rowLevel(r, x) + fy * rowLevel(r + 1, x);
  const double d = f_.delta;
  probe = side == 1 ? u + d : side == 2 ? u - d : y == 0 ? u - d : y == bottom_ ? u + d : u;
}

const Eigen::Vector3d& LatticeSurface::position(long x, long y, int side) {
  const auto key = std::make_tuple(x % period_, y, side);
  const auto it = positions_.find(key);
  if (it != positions_.end()) return it->second;
  double u, v, probe;
  domainPoint(x, y, side, u, v, probe);
  const DomainHit h = loc_.locate(probe, v);
  if (h.face < 0) throw InternalError("quad: a grid point has no surface point");
  return positions_.emplace(key, loc_.point(h)).first->second;
}

std::array<Eigen::Vector3d, 4> LatticeSurface::corners(long x0, long y0, long x1, long y1) {
  const LatticeGrid& G = f_.grid;
  auto side = [&](long x, long y, bool top) {  // the square's own copy on a slit row
    if (y % scale_ != 0 || y == 0 || y == bottom_) return 0;
    const long r = y / scale_, j = (x % period_) / scale_;
    const bool copies = x % scale_ != 0 ? G.edge(r, j) == LatticeGrid::Free
                                        : G.edge(r, j - 1) == LatticeGrid::Free && G.edge(r, j) == LatticeGrid::Free;
    return copies ? (top ? 2 : 1) : 0;
  };
  return {position(x0, y0, side(x0, y0, true)), position(x1, y0, side(x1, y0, true)), position(x1, y1, side(x1, y1, false)),
          position(x0, y1, side(x0, y1, false))};
}

double LatticeSurface::size(long x0, long y0, long x1, long y1) {
  const std::array<Eigen::Vector3d, 4> p = corners(x0, y0, x1, y1);
  double s = std::max((p[0] - p[2]).norm(), (p[1] - p[3]).norm()) / std::sqrt(2.0);
  for (int k = 0; k < 4; ++k) s = std::max(s, (p[size_t(k)] - p[size_t((k + 1) % 4)]).norm());
  return s;
}

double LatticeSurface::deviation(long x0, long y0, long x1, long y1) {
  const std::array<Eigen::Vector3d, 4> p = corners(x0, y0, x1, y1);
  auto bilinear = [&](double a, double b) {
    return ((1 - a) * (1 - b) * p[0] + a * (1 - b) * p[1] + a * b * p[2] + (1 - a) * b * p[3]).eval();
  };
  const double st[5][2] = {{0.5, 0.5}, {0.5, 1e-6}, {1 - 1e-6, 0.5}, {0.5, 1 - 1e-6}, {1e-6, 0.5}};
  double d = 0;
  for (const auto& w : st) {
    const double x = double(x0) + w[0] * double(x1 - x0), y = double(y0) + w[1] * double(y1 - y0);
    const long xi = long(std::floor(x)), yi = long(std::floor(y));
    // u, v bilinear between the lattice points around (x, y)
    double u00, v00, pr, u10, v10, u01, v01, u11, v11;
    domainPoint(xi, yi, 0, u00, v00, pr);
    domainPoint(xi + 1, yi, 0, u10, v10, pr);
    domainPoint(xi, yi + 1, 0, u01, v01, pr);
    domainPoint(xi + 1, yi + 1, 0, u11, v11, pr);
    if (v10 < v00) v10 += kTwoPi;
    if (v11 < v01) v11 += kTwoPi;
    const double fx = x - double(xi), fy = y - double(yi);
    const double u = (1 - fy) * ((1 - fx) * u00 + fx * u10) + fy * ((1 - fx) * u01 + fx * u11);
    double v = (1 - fy) * ((1 - fx) * v00 + fx * v10) + fy * ((1 - fx) * v01 + fx * v11);
    v -= kTwoPi * std::floor(v / kTwoPi);
    const DomainHit h = loc_.locate(u, v);
    if (h.face < 0) continue;
    d = std::max(d, (bilinear(w[0], w[1]) - loc_.point(h)).norm());
  }
  if (!cell_vertices_.empty())
    for (const auto& [vi, xy] : cell_vertices_[size_t(y0 / scale_) * size_t(f_.grid.columns) + size_t((x0 % period_) / scale_)]) {
      if (xy.x() < double(x0) || xy.x() > double(x1) || xy.y() < double(y0) || xy.y() > double(y1)) continue;
      const auto& x = mesh_.point(VertexHandle(vi));
      const Eigen::Vector3d q = bilinear((xy.x() - double(x0)) / double(x1 - x0), (xy.y() - double(y0)) / double(y1 - y0));
      d = std::max(d, (q - Eigen::Vector3d(x[0], x[1], x[2])).norm());
    }
  return d / diag_;
}

LatticeFaceSize LatticeSurface::measure(bool by_deviation) {
  return [this, by_deviation](long x0, long y0, long x1, long y1) {
    const std::array<long, 5> key{x0, y0, x1, y1, by_deviation ? 1 : 0};
    const auto it = measured_.find(key);
    if (it != measured_.end()) return it->second;
    const double value = by_deviation ? deviation(x0, y0, x1, y1) : size(x0, y0, x1, y1);
    return measured_.emplace(key, value).first->second;
  };
}

}  // namespace slitmap
