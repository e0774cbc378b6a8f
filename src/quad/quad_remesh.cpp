#include "slitmap/quad/quad_remesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <tuple>

#include "slitmap/util/error.h"
#include "slitmap/quad/adaptive_grid.h"
#include "slitmap/quad/grid_spacing.h"
#include "slitmap/quad/lattice_surface.h"
#include "slitmap/quad/pole_cap.h"

namespace slitmap {

namespace {
constexpr double kTwoPi = 2 * M_PI;

double surfaceArea(const TriMesh& M) {
  double a = 0;
  for (auto f : M.faces()) a += M.calc_face_area(f);
  return a;
}

// The refinement asked of buildQuadGrid: none (levels 0), or faces whose size (mesh units) or
// deviation from the input (relative to the bounding-box diagonal) exceeds `above`.
struct RefineTarget {
  int levels = 0;
  double above = 0;
  bool deviation = false;
  long total_quads = 0;  // > 0: `above` is searched instead (bisection in log) so the total meets this
};

QuadMesh buildQuadGrid(const TriMesh& M, const SlitMap& S, const DomainLocator& loc, const QuadOptions& opt,
                       const RefineTarget& target) {
  if (opt.quads < 0 || opt.edge_length < 0 || !std::isfinite(opt.edge_length))
    throw InputError("quad: --quads and --edge-length must be positive");
  if (opt.quads > 50000000) throw InputError("quad: --quads " + std::to_string(opt.quads) + " is absurd (at most 50,000,000)");
  if (!(opt.grading >= 0 && opt.grading <= 4)) throw InputError("quad: --grade must be between 0 and 4");
  const GridSpacing rows_g(M, S, opt.grading, GridSpacing::U), cols_g(M, S, opt.grading, GridSpacing::V);
  const double H = -S.log_rho;
  // Poles on gamma_0 (row 0) and gamma_1 (the last row); a cap needs m divisible by 4.
  const Pole* pole_top = nullptr;
  const Pole* pole_bottom = nullptr;
  for (const auto& pole : opt.poles) {
    if (pole.loop < 0 || size_t(pole.loop) >= S.role.size()) continue;
    if (S.role[size_t(pole.loop)] == LoopRole::Outer) pole_top = &pole;
    if (S.role[size_t(pole.loop)] == LoopRole::Inner) pole_bottom = &pole;
  }
  // The rows next to a puncture are log-polar rings that shrink towards it; a cap replaces
  // them from the first level (coming from the puncture) where the conformal factor reaches
  // a quarter of its maximum, but at most halfway to the nearest slit level.
  double u_top = 0.0, u_bottom = S.log_rho;
  if (pole_top || pole_bottom) {
    const int bins = 512;
    const std::vector<double> lam = conformalFactorProfile(M, S, GridSpacing::U, bins);
    const double lmax = *std::max_element(lam.begin(), lam.end());
    double slit_hi = S.log_rho, slit_lo = 0.0;
    for (size_t k = 0; k < S.role.size(); ++k)
      if (S.role[k] == LoopRole::Slit) {
        slit_hi = std::max(slit_hi, S.level[k]);
        slit_lo = std::min(slit_lo, S.level[k]);
      }
    auto binU = [&](int b) { return S.log_rho + (b + 0.5) * H / bins; };
    if (pole_top) {
      int b = bins - 1;
      while (b > 0 && lam[size_t(b)] < 0.25 * lmax) --b;
      u_top = std::max(std::min(0.0, binU(b)), 0.5 * slit_hi);
    }
    if (pole_bottom) {
      int b = 0;
      while (b + 1 < bins && lam[size_t(b)] < 0.25 * lmax) ++b;
      u_bottom = std::min(std::max(S.log_rho, binU(b)), 0.5 * (S.log_rho + slit_lo));
    }
    if (u_top - u_bottom < 0.2 * H) {  // no room: caps on the punctures' own rows
      u_top = 0.0;
      u_bottom = S.log_rho;
    }
  }
  // Domain area at even spacing in the two measures (the rectangle when g = 0).
  const double P = cols_g.measure(kTwoPi), A = P * (rows_g.measure(u_top) - rows_g.measure(u_bottom));
  double side;                                   // quad side in the measures
  if (opt.edge_length > 0) {
    // A quad's edge on the surface is its side in the domain times the conformal factor
    // there; quads are spread evenly over the domain (before grading), so the mean edge is
    // side times the domain mean of the factor over the rows kept (caps excluded).
    const double mean = meanConformalFactor(M, S, u_bottom, u_top);
    const double lambda = mean > 0 ? mean : std::sqrt(surfaceArea(M) / A);
    side = opt.edge_length / lambda;
  } else {
    side = std::sqrt(A / double(opt.quads > 0 ? opt.quads : 4000));
  }
  int m = std::max(4, int(std::lround(P / side)));
  const int n_caps = (pole_top ? 1 : 0) + (pole_bottom ? 1 : 0);
  if (n_caps > 0) {
    // The caps' quads count against the requested total.
    m = std::max(4, 4 * int(std::lround(m / 4.0)));
    const int m0 = m;
    for (int it = 0; it < 4 && opt.quads > 0; ++it) {  // fixed point: caps shrink with m
      const double cap_quads = n_caps * double(poleCapQuads(m));
      const double grid = std::max(0.5 * double(opt.quads), double(opt.quads) - cap_quads);
      m = std::max(4, int(std::lround(P / std::sqrt(A / grid))));
      m = std::min(m0, std::max(4, 4 * int(std::lround(m / 4.0))));
    }
  }
  if (double(m) * std::max(1.0, A / P / side) > 5e7) throw InputError("quad: the requested density is absurd (over 50M quads)");
  const double dv = P / m;  // column step in the v measure, and the row step in the u measure
  // Column j sits at v = col_v[j] (col_v[m] = 2 pi); g = 0: exactly j * 2 pi / m.
  std::vector<double> col_v(size_t(m) + 1);
  for (int j = 0; j <= m; ++j) col_v[size_t(j)] = cols_g.even() ? j * dv : cols_g.inverse(j * dv, 0.0, kTwoPi);
  col_v[0] = 0;
  col_v[size_t(m)] = kTwoPi;
  bool columns_moved = false;
  // Column coordinate of v (unwrapped: column index plus the fraction of the way to the next).
  auto columnOf = [&](double v) {
    if (cols_g.even() && !columns_moved) return v / dv;
    const double k = std::floor(v / kTwoPi), w = v - k * kTwoPi;
    const size_t j = std::min(size_t(std::upper_bound(col_v.begin(), col_v.end(), w) - col_v.begin()), size_t(m)) - 1;
    return k * m + double(j) + (w - col_v[j]) / (col_v[j + 1] - col_v[j]);
  };

  // Slit ends and columns. A slit at least two columns wide gets a column *through* each of
  // its ends: the nearest column moves to the end's v (at most half a column; not the seam
  // column 0, and only if it stays at least 0.3 of a column from its neighbours), so the
  // quad mesh's hole ends exactly where the input's does. Ends that cannot claim a column,
  // and slits narrower than two columns, are *snapped* to the nearest column (a narrow slit
  // spans three columns around its middle, so it keeps a vertex on each side and the hole
  // survives). Either way the slit ends are the only irregular vertices, two per slit.
  std::vector<double> col_even = col_v;
  std::vector<char> claimed(size_t(m) + 1, 0);
  long ends_exact = 0, ends_snapped = 0;
  auto wrapIndex = [&](long j) { return size_t(((j % m) + m) % m); };
  for (size_t k = 0; k < S.role.size(); ++k) {
    if (S.role[k] != LoopRole::Slit) continue;
    const long js = std::lround(columnOf(S.v_min[k])), je = std::lround(columnOf(S.v_max[k]));
    if (je < js + 2 || je - js >= m) continue;
    for (double v : {S.v_min[k], S.v_max[k]}) {
      const size_t j = wrapIndex(std::lround(columnOf(v)));
      const double w = v - kTwoPi * std::floor(v / kTwoPi);
      if (j == 0 || (claimed[j] && col_v[j] != w)) continue;
      const double lo = col_v[j - 1], hi = col_v[j + 1];
      const double min_gap = 0.3 * std::min(col_even[j] - col_even[j - 1], col_even[j + 1] - col_even[j]);
      if (w - lo < min_gap || hi - w < min_gap) continue;
      col_v[j] = w;
      claimed[j] = 1;
      columns_moved = true;
    }
  }
  std::vector<std::pair<long, long>> slit_cols(S.role.size(), {0, 0});
  for (size_t k = 0; k < S.role.size(); ++k) {
    if (S.role[k] != LoopRole::Slit) continue;
    long js = std::lround(columnOf(S.v_min[k])), je = std::lround(columnOf(S.v_max[k]));
    if (je < js + 2) {
      const double mid = columnOf(0.5 * (S.v_min[k] + S.v_max[k]));
      js = long(std::floor(mid)) - (mid - std::floor(mid) < 0.5 ? 1 : 0);
      je = js + 2;
    }
    if (je - js >= m) je = js + m - 1;
    slit_cols[k] = {js, je};
    for (auto [j, v] : {std::pair<long, double>(js, S.v_min[k]), std::pair<long, double>(je, S.v_max[k])}) {
      const double w = v - kTwoPi * std::floor(v / kTwoPi);
      (col_v[wrapIndex(j)] == w ? ends_exact : ends_snapped) += 1;
    }
  }
  auto slitColumns = [&](int k) { return slit_cols[size_t(k)]; };
  // Do two slits' column ranges [js, je] (cyclic) share a column?
  auto columnsMeet = [&](int a, int b) {
    const auto [as, ae] = slitColumns(a);
    const auto [bs, be] = slitColumns(b);
    std::vector<char> used(size_t(m), 0);
    for (long j = as; j <= ae; ++j) used[size_t(((j % m) + m) % m)] = 1;
    for (long j = bs; j <= be; ++j)
      if (used[size_t(((j % m) + m) % m)]) return true;
    return false;
  };

  // Level rows (u from 0 down to log rho). Slits at (almost) the same level share a row; so do
  // slits within a quarter of a row of each other whose columns do not meet (the two eyes of
  // a face scan): the row is then *snapped* — each slit's vertices keep their own level, so
  // the holes are exact, and the grid gets no sliver band between the two levels.
  struct Level { double u; std::vector<int> slits; };
  std::vector<Level> levels{{u_top, {}}};
  std::vector<int> slit_ids;
  for (size_t k = 0; k < S.role.size(); ++k)
    if (S.role[k] == LoopRole::Slit) slit_ids.push_back(int(k));
  std::sort(slit_ids.begin(), slit_ids.end(), [&](int a, int b) { return S.level[size_t(a)] > S.level[size_t(b)]; });
  for (int k : slit_ids) {
    Level& last = levels.back();
    const double gap = std::abs(rows_g.measure(last.u) - rows_g.measure(S.level[size_t(k)]));
    bool merge = gap <= 1e-12 * H;
    if (!merge && levels.size() > 1 && gap <= 0.25 * dv) {
      merge = true;
      for (int other : last.slits) merge = merge && !columnsMeet(k, other);
    }
    if (merge) last.slits.push_back(k);
    else levels.push_back({S.level[size_t(k)], {k}});
  }
  levels.push_back({u_bottom, {}});
  // Rows: each band split into an integer number of near-square rows.
  std::vector<double> row_u;
  std::vector<int> row_level;  // index into levels, or -1 for an in-between row
  for (size_t b = 0; b + 1 < levels.size(); ++b) {
    const double top = levels[b].u, bottom = levels[b + 1].u;
    const double span = rows_g.measure(top) - rows_g.measure(bottom);
    const int n = std::max(1, int(std::lround(span / dv)));
    for (int i = 0; i < n; ++i) {
      row_u.push_back(i == 0 ? top : rows_g.inverse(rows_g.measure(top) - span * i / n, bottom, top));
      row_level.push_back(i == 0 ? int(b) : -1);
    }
  }
  row_u.push_back(u_bottom);
  row_level.push_back(int(levels.size()) - 1);
  const int R = int(row_u.size());

  // Per slit row: the level of each column's vertex and of each edge between columns (its
  // slit's own level on a snapped row), and which horizontal edges are slits.
  std::vector<std::vector<double>> vertex_u(static_cast<size_t>(R)), edge_u(static_cast<size_t>(R));
  LatticeGrid G;
  G.columns = m;
  G.rows = R - 1;
  G.levels = target.levels;
  G.hedge.assign(size_t(R) * size_t(m), LatticeGrid::Interior);
  for (int j = 0; j < m; ++j) {
    G.hedge[size_t(j)] = pole_top ? LatticeGrid::Fixed : LatticeGrid::Free;
    G.hedge[size_t(R - 1) * size_t(m) + size_t(j)] = pole_bottom ? LatticeGrid::Fixed : LatticeGrid::Free;
  }
  for (int r = 0; r < R; ++r) {
    vertex_u[size_t(r)].assign(size_t(m), row_u[size_t(r)]);
    edge_u[size_t(r)].assign(size_t(m), row_u[size_t(r)]);
    if (row_level[size_t(r)] < 0) continue;
    for (int k : levels[size_t(row_level[size_t(r)])].slits) {
      const auto [js, je] = slitColumns(k);
      for (long j = js; j <= je; ++j) {
        const size_t jj = size_t(((j % m) + m) % m);
        vertex_u[size_t(r)][jj] = S.level[size_t(k)];
        if (j < je) {
          edge_u[size_t(r)][jj] = S.level[size_t(k)];
          if (r > 0 && r < R - 1) G.hedge[size_t(r) * size_t(m) + jj] = LatticeGrid::Free;
        }
      }
    }
  }
  // The lattice's surface (lattice_surface.h): points, and the faces' size or deviation.
  const LatticeFrame frame{G, col_v, row_u, vertex_u, edge_u, 1e-7 * std::min(col_v[1] - col_v[0], H)};
  const double delta = frame.delta;
  const long Sc = G.scale();
  LatticeSurface surface(M, S, loc, frame, target.levels > 0 && target.deviation);
  const LatticeFaceSize memo = surface.measure(target.deviation);
  double refine_above = target.above;
  if (target.levels > 0 && target.total_quads > 0) {
    const long cap_quads = ((pole_top ? 1 : 0) + (pole_bottom ? 1 : 0)) * poleCapQuads(m);
    double lo = std::log(1e-4), hi = std::log(0.2), best_err = INFINITY;
    for (int it = 0; it < 12; ++it) {
      const double mid = 0.5 * (lo + hi);
      long n = 0;
      try {  // a target that would need over 3x the request stops early
        n = long(refineLatticeGrid(G, memo, std::exp(mid), 3 * target.total_quads + long(R) * m).quads.size()) + cap_quads;
      } catch (const LatticeRefinementStopped&) {
        n = std::numeric_limits<long>::max();  // too many faces, or gave up at a cap row: coarser targets
      }
      const double err = std::abs(double(n) - double(target.total_quads));
      if (err < best_err) {
        best_err = err;
        refine_above = std::exp(mid);
      }
      (double(n) > double(target.total_quads) ? lo : hi) = mid;
    }
  }
  QuadMesh Q;
  Q.columns = m;
  Q.rows = R;
  Q.slit_ends_exact = ends_exact;
  Q.slit_ends_snapped = ends_snapped;
  AdaptiveGrid L;
  Q.adapt.adapted = target.levels > 0;
  // --max-edge may not ask for more than 64x the base grid (and 1M quads at least).
  const long face_limit = target.total_quads > 0 ? 60000000L : std::max(1000000L, 64L * long(R - 1) * m);
  try {
    L = refineLatticeGrid(G, memo, target.levels > 0 ? refine_above : INFINITY, face_limit);
  } catch (const LatticeRefinementStopped& e) {
    if (e.face_limit && target.total_quads == 0)
      throw InputError("quad: --max-edge " + std::to_string(target.above) + " needs more than " + std::to_string(face_limit) +
                       " quads (64x the base grid): give a larger length");
    // A refinement line would have to end on a pole cap's row: the tensor grid, and the
    // report says why.
    L = refineLatticeGrid(G, memo, INFINITY, 60000000L);  // same lattice, nothing refined
    Q.adapt.adapted = false;
    Q.adapt.skipped = e.what();
  }
  Q.adapt.refined = L.refined;
  Q.adapt.turns = L.turns;
  Q.adapt.passes = L.passes;
  Q.adapt.levels = L.levels_used;
  Q.adapt.base_quads = long(R - 1) * m;
  Q.adapt.target = target.levels > 0 ? refine_above : 0;
  Q.adapt.by_deviation = target.deviation;
  for (const LatticePoint& p : L.points) {
    double u, v, probe;
    surface.domainPoint(p.x, p.y, p.side, u, v, probe);
    Q.points.push_back(surface.position(p.x, p.y, p.side));
    Q.tau.emplace_back(u, v);
  }
  Q.quads = L.quads;
  // The vertex of base row r, column j (rows 0 and R - 1 have no copies).
  auto rowVertex = [&](int r, size_t j) {
    const LatticePoint key{long(j) * Sc, long(r) * Sc, 0};
    const auto it = std::lower_bound(L.points.begin(), L.points.end(), key, [](const LatticePoint& a, const LatticePoint& b) {
      return std::tie(a.y, a.x, a.side) < std::tie(b.y, b.x, b.side);
    });
    if (it == L.points.end() || it->x != key.x || it->y != key.y) throw InternalError("quad: a cap row vertex is missing");
    return int(it - L.points.begin());
  };
  Q.grid_quads = Q.quads.size();
  // Pole caps (pole_cap.h). The grid quads run along row 0 with increasing j and along the
  // last row with decreasing j; a cap runs along its row the other way. The cap's disk is
  // w = exp(-(u - u_row) + i (-v)) at the top, exp((u - u_row) + i v) at the bottom.
  auto cap = [&](const Pole& pole, int r, bool top) {
    const double u_row = row_u[size_t(r)], u_pole = top ? 0.0 : S.log_rho;
    const double eps = std::exp(-std::abs(u_pole - u_row));  // the removed one-ring's radius
    std::vector<int> ring(static_cast<size_t>(m));
    std::vector<double> angle(static_cast<size_t>(m));
    for (int w = 0; w < m; ++w) {
      const size_t j = size_t(((top ? m - w : w) % m + m) % m);
      ring[size_t(w)] = rowVertex(r, j);
      angle[size_t(w)] = top ? (w == 0 ? 0.0 : kTwoPi - col_v[j]) : col_v[j];
    }
    QuadMesh::Cap info;
    info.u_row = u_row;
    info.u_pole = u_pole;
    info.top = top;
    std::tie(info.begin, info.end) = addPoleCap(Q, ring, angle, [&](const Eigen::Vector2d& xy, Eigen::Vector3d& p, Eigen::Vector2d& tau) {
      const double rho = std::min(1.0, xy.norm());
      double v = rho > 0 ? std::atan2(xy.y(), xy.x()) : 0.0;
      if (top) v = -v;
      v -= kTwoPi * std::floor(v / kTwoPi);
      if (rho > eps) {
        const double u = top ? u_row - std::log(rho) : u_row + std::log(rho);
        const DomainHit h = loc.locate(u, v);
        if (h.face < 0) throw InternalError("quad: a cap point has no surface point");
        p = loc.point(h);
        tau = Eigen::Vector2d(u, v);
      } else {
        // Inside the removed one-ring: on the segment from the pole to the link point at v.
        const DomainHit h = loc.locate(top ? u_pole - delta : u_pole + delta, v);
        if (h.face < 0) throw InternalError("quad: a cap point has no surface point");
        p = pole.position + (rho / eps) * (loc.point(h) - pole.position);
        tau = Eigen::Vector2d(u_pole, v);
      }
    });
    Q.caps.push_back(info);
  };
  if (pole_top) cap(*pole_top, 0, true);
  if (pole_bottom) cap(*pole_bottom, R - 1, false);
  return Q;
}

// p-th quantile of the grid quads' sides (all) and of their longest sides, on the surface.
struct SideStats {
  double p5 = 0, p50_longest = 0, p95 = 0, p95_longest = 0;
};
SideStats sideStats(const QuadMesh& Q) {
  std::vector<double> sides, longest;
  for (size_t f = 0; f < Q.grid_quads; ++f) {
    double l = 0;
    for (int k = 0; k < 4; ++k) {
      const double s = (Q.points[size_t(Q.quads[f][size_t(k)])] - Q.points[size_t(Q.quads[f][size_t((k + 1) % 4)])]).norm();
      sides.push_back(s);
      l = std::max(l, s);
    }
    longest.push_back(l);
  }
  SideStats st;
  if (sides.empty()) return st;
  auto q = [](std::vector<double>& x, double p) {
    const size_t k = std::min(x.size() - 1, size_t(p * double(x.size())));
    std::nth_element(x.begin(), x.begin() + long(k), x.end());
    return x[k];
  };
  st.p5 = q(sides, 0.05);
  st.p95 = q(sides, 0.95);
  st.p50_longest = q(longest, 0.5);
  st.p95_longest = q(longest, 0.95);
  return st;
}

}  // namespace

QuadMesh quadRemesh(const TriMesh& M, const SlitMap& S, const DomainLocator& loc, const QuadOptions& opt) {
  if (!(opt.max_edge >= 0) || !std::isfinite(opt.max_edge)) throw InputError("quad: --max-edge must be positive");
  QuadMesh plain = buildQuadGrid(M, S, loc, opt, {});
  const SideStats before = sideStats(plain);
  const double spread = before.p50_longest > 0 ? before.p95_longest / before.p50_longest : 1;
  auto record = [&](QuadMesh& Q) {
    const SideStats after = sideStats(Q);
    Q.adapt.spread_before = spread;
    Q.adapt.spread_after = after.p50_longest > 0 ? after.p95_longest / after.p50_longest : 1;
    Q.adapt.edge_p5_before = before.p5;
    Q.adapt.edge_p95_before = before.p95;
    Q.adapt.edge_p5_after = after.p5;
    Q.adapt.edge_p95_after = after.p95;
  };
  if (opt.adapt == QuadOptions::Adapt::None || (opt.max_edge == 0 && spread <= kAdaptSpread)) {
    record(plain);
    return plain;
  }
  if (opt.max_edge > 0) {
    QuadMesh Q = buildQuadGrid(M, S, loc, opt, {kMaxEdgeLevels, opt.max_edge, false});
    record(Q);
    return Q;
  }
  // Auto: the base grid takes kAdaptBase of the request; faces deviating from the input by
  // more than tau are refined, tau searched so the total meets the request.
  QuadOptions base = opt;
  base.edge_length = 0;
  base.quads = std::max(16L, long(std::lround(double(plain.quads.size()) * kAdaptBase)));
  RefineTarget rt{kAdaptLevels, 0, true, long(plain.quads.size())};
  QuadMesh best = buildQuadGrid(M, S, loc, base, rt);
  if (!best.adapt.adapted) {  // it stopped at a cap row: the full-count tensor grid, and why
    plain.adapt.skipped = best.adapt.skipped;
    record(plain);
    return plain;
  }
  record(best);
  return best;
}

QuadRemeshResult quadRemeshFewestFlips(const TriMesh& M, const SlitMap& S, const DomainLocator& loc, QuadOptions opt,
                                       const std::vector<double>& gradings) {
  if (gradings.empty()) throw InternalError("quadRemeshFewestFlips: no grading given");
  QuadRemeshResult best;
  bool have = false;
  for (double g : gradings) {
    opt.grading = g;
    QuadRemeshResult r;
    r.quads = quadRemesh(M, S, loc, opt);
    r.quality = measureQuads(r.quads, M, loc);
    r.grading = g;
    if (r.quads.adapt.adapted && opt.max_edge == 0) {
      // Auto refinement is kept only where it pays: no more flips, the worst deviation down
      // by a fifth, and the smallest corner angle not below the tensor grid's (or 25 deg).
      QuadOptions plain_opt = opt;
      plain_opt.adapt = QuadOptions::Adapt::None;
      QuadRemeshResult plain;
      plain.quads = quadRemesh(M, S, loc, plain_opt);
      plain.quality = measureQuads(plain.quads, M, loc);
      plain.grading = g;
      const QuadQuality &a = r.quality, &b = plain.quality;
      std::string why;
      if (a.flipped > b.flipped) why = "more flipped quads";
      else if (!(a.hausdorff <= 0.8 * b.hausdorff)) why = "the worst deviation not lower by a fifth";
      else if (a.angle_min < std::min(b.angle_min, 25.0)) why = "a smaller minimum corner angle";
      if (!why.empty()) {
        plain.quads.adapt.spread_before = r.quads.adapt.spread_before;
        plain.quads.adapt.skipped = "kept the tensor grid: local refinement gave " + why;
        r = std::move(plain);
      }
    }
    if (!have || r.quality.flipped < best.quality.flipped) {
      best = std::move(r);
      have = true;
    }
    if (best.quality.flipped == 0) break;
  }
  return best;
}

}  // namespace slitmap
