#include "slitmap/quad_remesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <set>

#include "slitmap/atomic_file.h"
#include "slitmap/error.h"
#include "slitmap/mesh_io.h"

namespace slitmap {

namespace {
constexpr double kTwoPi = 2 * M_PI;

double surfaceArea(const TriMesh& M) {
  double a = 0;
  for (auto f : M.faces()) a += M.calc_face_area(f);
  return a;
}

// Rings of quads between a pole cap's boundary row and its inner square (about square quads
// for square corners at 0.8 of the link radius).
int capRings(int m) { return std::max(1, int(std::lround(m / 20.0))); }

Eigen::Vector3d pointAt(const TriMesh& M, const DomainHit& h) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  int k = 0;
  for (auto v : M.fv_range(FaceHandle(h.face))) p += h.bary[k++] * toEigen(M.point(v));
  return p;
}
// Grid spacing (rows in u, columns in v). With grading g = 0 rows and columns are evenly
// spaced (square quads in the domain, near square on the surface: the map is conformal).
// With g > 0 the spacing along an axis is proportional to (lambda_max / lambda(x))^g, where
// lambda(x) is the RMS conformal factor of the surface over the domain band at coordinate x
// (sqrt of surface area over domain area, smoothed over a few bins) and lambda_max its
// maximum, floored so a cell is at most 8x wider than the finest: where the map shrinks the
// surface (around a puncture, a far limb) the grid thins out and the budget moves to where
// quads are largest on the surface (g = 1: about equal spacing on the surface). Grid lines
// sit at equal steps of the measure Phi(x) = integral of max((lambda / lambda_max)^g, 1/8),
// so g = 0 is exactly the even spacing. Rows and columns are graded separably (the grid
// stays iso-lines of u and v).
class AxisGrading {
 public:
  // axis 0: u over [log rho, 0]; axis 1: v over [0, 2 pi), periodic.
  AxisGrading(const TriMesh& M, const SlitMap& S, double g, int axis)
      : lo_(axis == 0 ? S.log_rho : 0.0), hi_(axis == 0 ? 0.0 : kTwoPi), periodic_(axis == 1), g_(g) {
    if (g_ <= 0) return;
    const int bins = 1024;
    std::vector<double> area3(bins, 0), area2(bins, 0);
    for (auto f : M.faces()) {
      Eigen::Vector2d t[3];
      int k = 0;
      for (auto h : M.fh_range(f)) t[k++] = Eigen::Vector2d(S.u[size_t(M.to_vertex_handle(h).idx())], S.v[size_t(h.idx())]);
      const Eigen::Vector2d e1 = t[1] - t[0], e2 = t[2] - t[0];
      double x = (axis == 0 ? t[0].x() + t[1].x() + t[2].x() : t[0].y() + t[1].y() + t[2].y()) / 3;
      if (periodic_) x -= kTwoPi * std::floor(x / kTwoPi);
      const int b = std::clamp(int((x - lo_) / (hi_ - lo_) * bins), 0, bins - 1);
      area2[size_t(b)] += 0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x());
      area3[size_t(b)] += M.calc_face_area(f);
    }
    // lambda per bin (empty bins take their neighbours' values), smoothed over +-4 bins so
    // the spacing changes gradually.
    std::vector<double> lam(bins, 0);
    for (int b = 0; b < bins; ++b) lam[size_t(b)] = area2[size_t(b)] > 0 ? std::sqrt(area3[size_t(b)] / area2[size_t(b)]) : 0;
    for (int b = 1; b < bins; ++b) if (lam[size_t(b)] == 0) lam[size_t(b)] = lam[size_t(b - 1)];
    for (int b = bins - 2; b >= 0; --b) if (lam[size_t(b)] == 0) lam[size_t(b)] = lam[size_t(b + 1)];
    std::vector<double> smooth(bins, 0);
    for (int b = 0; b < bins; ++b) {
      double sum = 0;
      int c = 0;
      for (int d = -4; d <= 4; ++d) {
        int bb = b + d;
        if (periodic_) bb = (bb + bins) % bins;
        if (bb < 0 || bb >= bins) continue;
        sum += lam[size_t(bb)];
        ++c;
      }
      smooth[size_t(b)] = sum / c;
    }
    const double lmax = *std::max_element(smooth.begin(), smooth.end());
    if (!(lmax > 0)) { g_ = 0; return; }
    phi_.assign(size_t(bins) + 1, 0);
    const double dx = (hi_ - lo_) / bins;
    for (int b = 0; b < bins; ++b)
      phi_[size_t(b) + 1] = phi_[size_t(b)] + dx * std::max(std::pow(smooth[size_t(b)] / lmax, g_), 0.125);
  }
  // Phi(x), increasing; the identity when g = 0. Periodic axes continue by whole periods.
  double measure(double x) const {
    if (g_ <= 0) return x;
    double whole = 0;
    if (periodic_) {
      const double k = std::floor(x / kTwoPi);
      x -= k * kTwoPi;
      whole = k * phi_.back();
    }
    const double d = std::clamp((x - lo_) / (hi_ - lo_), 0.0, 1.0) * double(phi_.size() - 1);
    const size_t b = std::min(size_t(d), phi_.size() - 2);
    const double f = d - double(b);
    return whole + (1 - f) * phi_[b] + f * phi_[b + 1];
  }
  // The x in [lo, hi] with measure(x) = m (measure is monotone).
  double inverse(double m, double lo, double hi) const {
    if (g_ <= 0) return std::clamp(m, lo, hi);
    for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, hi_ - lo_); ++it) {
      const double mid = 0.5 * (lo + hi);
      (measure(mid) < m ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }

 private:
  double lo_, hi_;
  bool periodic_;
  double g_;
  std::vector<double> phi_;
};

// Vector area of the surface patch a quad replaces: 1/2 * closed integral of x cross dx
// along the patch boundary (Stokes: the integral of the unit normal over the patch), the
// boundary being the four iso-line pieces between the quad's corners traced on the input
// at kSteps points each, a hair inside the quad so slit rows resolve to the quad's side.
// This is the patch's mean orientation, robust to the scan's triangle-normal noise.
Eigen::Vector3d patchVectorArea(const QuadMesh& Q, size_t f, const TriMesh& M, const DomainLocator& loc) {
  constexpr int kSteps = 4;
  const std::array<Eigen::Vector2d, 4> c = quadCornerTau(Q, f);
  auto at = [&](double s, double t) {
    const double e = 1e-6;
    s = std::clamp(s, e, 1 - e);
    t = std::clamp(t, e, 1 - e);
    const Eigen::Vector2d p = (1 - s) * (1 - t) * c[0] + s * (1 - t) * c[1] + s * t * c[2] + (1 - s) * t * c[3];
    const DomainHit h = loc.locate(p.x(), p.y());
    return h.face < 0 ? Eigen::Vector3d::Zero().eval() : pointAt(M, h);
  };
  const double corner[5][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), first = at(0, 0), prev = first;
  for (int k = 0; k < 4; ++k)
    for (int i = 1; i <= kSteps; ++i) {
      const double w = double(i) / kSteps;
      const Eigen::Vector3d x = k == 3 && i == kSteps ? first
                                                      : at((1 - w) * corner[k][0] + w * corner[k + 1][0],
                                                           (1 - w) * corner[k][1] + w * corner[k + 1][1]);
      a += prev.cross(x);
      prev = x;
    }
  return 0.5 * a;
}
}  // namespace

std::array<Eigen::Vector2d, 4> quadCornerTau(const QuadMesh& Q, size_t f) {
  std::array<Eigen::Vector2d, 4> c;
  for (int k = 0; k < 4; ++k) c[size_t(k)] = Q.tau[size_t(Q.quads[f][size_t(k)])];
  for (int k = 1; k < 4; ++k)
    if (c[size_t(k)].y() < c[0].y() - M_PI) c[size_t(k)].y() += kTwoPi;
    else if (c[size_t(k)].y() > c[0].y() + M_PI) c[size_t(k)].y() -= kTwoPi;
  return c;
}

QuadMesh quadRemesh(const TriMesh& M, const SlitMap& S, const DomainLocator& loc, const QuadOptions& opt) {
  if (opt.quads < 0 || opt.edge_length < 0 || !std::isfinite(opt.edge_length))
    throw InputError("quad: --quads and --edge-length must be positive");
  if (opt.quads > 50000000) throw InputError("quad: --quads " + std::to_string(opt.quads) + " is absurd (at most 50,000,000)");
  if (!(opt.grading >= 0 && opt.grading <= 4)) throw InputError("quad: --grade must be between 0 and 4");
  const AxisGrading rows_g(M, S, opt.grading, 0), cols_g(M, S, opt.grading, 1);
  const double H = -S.log_rho;
  // Domain area at even spacing in the two measures (the rectangle when g = 0).
  const double P = cols_g.measure(kTwoPi), A = P * (rows_g.measure(0.0) - rows_g.measure(S.log_rho));
  double side;                                   // quad side in the measures
  if (opt.edge_length > 0) {
    const double lambda = std::sqrt(surfaceArea(M) / A);  // mean conformal factor
    side = opt.edge_length / lambda;
  } else {
    side = std::sqrt(A / double(opt.quads > 0 ? opt.quads : 4000));
  }
  // Poles on gamma_0 (row 0) and gamma_1 (the last row); a cap needs m divisible by 4.
  const Pole* pole_top = nullptr;
  const Pole* pole_bottom = nullptr;
  for (const auto& pole : opt.poles) {
    if (pole.loop < 0 || size_t(pole.loop) >= S.role.size()) continue;
    if (S.role[size_t(pole.loop)] == LoopRole::Outer) pole_top = &pole;
    if (S.role[size_t(pole.loop)] == LoopRole::Inner) pole_bottom = &pole;
  }
  int m = std::max(4, int(std::lround(P / side)));
  const int n_caps = (pole_top ? 1 : 0) + (pole_bottom ? 1 : 0);
  if (n_caps > 0) {
    // The caps' quads count against the requested total (they are one-ring sized).
    m = std::max(4, 4 * int(std::lround(m / 4.0)));
    const int m0 = m;
    for (int it = 0; it < 4 && opt.quads > 0; ++it) {  // fixed point: caps shrink with m
      const double cap_quads = n_caps * (double(m / 4) * (m / 4) + double(capRings(m)) * m);
      const double grid = std::max(0.5 * double(opt.quads), double(opt.quads) - cap_quads);
      m = std::max(4, int(std::lround(P / std::sqrt(A / grid))));
      m = std::min(m0, std::max(4, 4 * int(std::lround(m / 4.0))));
    }
  }
  if (double(m) * std::max(1.0, A / P / side) > 5e7) throw InputError("quad: the requested density is absurd (over 50M quads)");
  const double dv = P / m;  // column step in the v measure, and the row step in the u measure
  // Column j sits at v = col_v[j] (col_v[m] = 2 pi); g = 0: exactly j * 2 pi / m.
  std::vector<double> col_v(size_t(m) + 1);
  for (int j = 0; j <= m; ++j) col_v[size_t(j)] = opt.grading > 0 ? cols_g.inverse(j * dv, 0.0, kTwoPi) : j * dv;
  col_v[0] = 0;
  col_v[size_t(m)] = kTwoPi;
  bool columns_moved = false;
  // Column coordinate of v (unwrapped: column index plus the fraction of the way to the next).
  auto columnOf = [&](double v) {
    if (opt.grading <= 0 && !columns_moved) return v / dv;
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
  std::vector<Level> levels{{0.0, {}}};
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
  levels.push_back({S.log_rho, {}});
  // Rows: each band split into an integer number of near-square rows.
  QuadMesh Q;
  Q.columns = m;
  Q.slit_ends_exact = ends_exact;
  Q.slit_ends_snapped = ends_snapped;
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
  row_u.push_back(S.log_rho);
  row_level.push_back(int(levels.size()) - 1);
  const int R = int(row_u.size());
  Q.rows = R;

  // Per slit row: which columns lie strictly inside a slit (two vertex copies), and the level
  // of each column's vertex (its slit's own level on a snapped row).
  std::vector<std::vector<char>> inside(size_t(R), std::vector<char>(size_t(m), 0));
  std::vector<std::vector<double>> vertex_u{static_cast<size_t>(R)};
  for (int r = 0; r < R; ++r) {
    vertex_u[size_t(r)].assign(size_t(m), row_u[size_t(r)]);
    if (row_level[size_t(r)] < 0) continue;
    for (int k : levels[size_t(row_level[size_t(r)])].slits) {
      const auto [js, je] = slitColumns(k);
      for (long j = js; j <= je; ++j) {
        const size_t jj = size_t(((j % m) + m) % m);
        if (j > js && j < je) inside[size_t(r)][jj] = 1;
        vertex_u[size_t(r)][jj] = S.level[size_t(k)];
      }
    }
  }
  // Vertices: id[r][j][side], side 1 = the copy facing up (larger V, smaller u).
  std::vector<std::array<int, 2>> id(size_t(R) * size_t(m), {-1, -1});
  const double delta = 1e-7 * std::min(col_v[1] - col_v[0], H);
  auto addVertex = [&](double u, double v, double u_probe) {
    const DomainHit h = loc.locate(u_probe, v);
    if (h.face < 0) throw InternalError("quad: a grid point has no surface point");
    Q.points.push_back(pointAt(M, h));
    Q.tau.emplace_back(u, v);
    return int(Q.points.size()) - 1;
  };
  for (int r = 0; r < R; ++r)
    for (int j = 0; j < m; ++j) {
      const double u = vertex_u[size_t(r)][size_t(j)], v = col_v[size_t(j)];
      auto& ids = id[size_t(r) * size_t(m) + size_t(j)];
      // Boundary rows are probed just inside the rectangle.
      const double probe = r == 0 ? u - delta : r == R - 1 ? u + delta : u;
      if (inside[size_t(r)][size_t(j)]) {
        ids[0] = addVertex(u, v, u + delta);  // lower side (larger u)
        ids[1] = addVertex(u, v, u - delta);  // upper side
      } else {
        ids[0] = ids[1] = addVertex(u, v, probe);
      }
    }
  for (int r = 0; r + 1 < R; ++r)
    for (int j = 0; j < m; ++j) {
      const int j1 = (j + 1) % m;
      Q.quads.push_back({id[size_t(r) * size_t(m) + size_t(j)][1], id[size_t(r) * size_t(m) + size_t(j1)][1],
                         id[size_t(r + 1) * size_t(m) + size_t(j1)][0], id[size_t(r + 1) * size_t(m) + size_t(j)][0]});
    }
  Q.grid_quads = Q.quads.size();
  // Pole caps. The grid quads run along row 0 with increasing j and along the last row with
  // decreasing j; a cap runs along its row the other way: walk step w is row vertex w
  // (bottom cap) or m - w (top cap). The cap is laid out in a unit disk that stands for the
  // removed fan (radius 1 = the link, the row; angle = the fan's angle around the pole,
  // unfolded to 2 pi): n_a rings of m quads from the row in to a square whose corners are
  // walk steps 0, k, 2k, 3k (k = m / 4), and a k x k grid inside the square. The square's
  // corners are the cap's four valence-3 vertices (interior, about 120 degrees each). Disk
  // points map onto the fan triangles, so every cap vertex lies on the input.
  auto cap = [&](const Pole& pole, int r, bool top) {
    const int k = m / 4, na = capRings(m);
    const size_t L = pole.link.size();
    auto rowVertex = [&](int w) { return id[size_t(r) * size_t(m) + size_t(((top ? m - w : w) % m + m) % m)][0]; };
    // Unfolded fan: link vertex i at angle phi[i] (3D angles at the pole, scaled to 2 pi).
    std::vector<double> phi(L + 1, 0);
    for (size_t i = 0; i < L; ++i) {
      const Eigen::Vector3d a = pole.link[i] - pole.position, b = pole.link[(i + 1) % L] - pole.position;
      phi[i + 1] = phi[i] + std::atan2(a.cross(b).norm(), a.dot(b));
    }
    for (auto& x : phi) x *= kTwoPi / std::max(phi[L], 1e-300);
    auto fanPoint = [&](double rho, double theta) {
      theta -= kTwoPi * std::floor(theta / kTwoPi);
      size_t i = size_t(std::upper_bound(phi.begin(), phi.end(), theta) - phi.begin());
      i = std::clamp<size_t>(i, 1, L) - 1;
      const double t = (theta - phi[i]) / std::max(phi[i + 1] - phi[i], 1e-300);
      const Eigen::Vector3d e = (1 - t) * pole.link[i] + t * pole.link[(i + 1) % L];
      return Eigen::Vector3d(pole.position + rho * (e - pole.position));
    };
    // Angle of each row vertex: its place along the nearest link edge.
    std::vector<double> theta(static_cast<size_t>(m), 0.0);
    for (int w = 0; w < m; ++w) {
      const Eigen::Vector3d x = Q.points[size_t(rowVertex(w))];
      double best = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < L; ++i) {
        const Eigen::Vector3d a = pole.link[i], e = pole.link[(i + 1) % L] - a;
        const double t = std::clamp((x - a).dot(e) / std::max(e.squaredNorm(), 1e-300), 0.0, 1.0);
        const double d = (a + t * e - x).squaredNorm();
        if (d < best) { best = d; theta[size_t(w)] = phi[i] + t * (phi[i + 1] - phi[i]); }
      }
    }
    // Walk direction in the disk: psi = sign * theta increases along the walk.
    double turn = 0;
    for (int w = 0; w < m; ++w) {
      double d = theta[size_t((w + 1) % m)] - theta[size_t(w)];
      d -= kTwoPi * std::round(d / kTwoPi);
      turn += d;
    }
    const double sign = turn < 0 ? -1.0 : 1.0;
    auto toSurface = [&](const Eigen::Vector2d& xy) {
      return fanPoint(std::min(1.0, xy.norm()), sign * std::atan2(xy.y(), xy.x()));
    };
    auto addCapVertex = [&](const Eigen::Vector2d& xy, int w_near) {
      Q.points.push_back(toSurface(xy));
      Q.tau.emplace_back(row_u[size_t(r)], Q.tau[size_t(rowVertex(w_near))].y());
      return int(Q.points.size()) - 1;
    };
    std::vector<Eigen::Vector2d> ring2d(static_cast<size_t>(m)), square(static_cast<size_t>(m));
    for (int w = 0; w < m; ++w) ring2d[size_t(w)] = Eigen::Vector2d(std::cos(sign * theta[size_t(w)]), std::sin(sign * theta[size_t(w)]));
    // The inner quadrilateral: corners at 0.8 of the link radius in the directions of walk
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
    Q.caps.emplace_back(begin, Q.quads.size());
  };
  if (pole_top) cap(*pole_top, 0, true);
  if (pole_bottom) cap(*pole_bottom, R - 1, false);
  return Q;
}

QuadQuality measureQuads(const QuadMesh& Q, const TriMesh& M, const DomainLocator& loc) {
  QuadQuality q;
  q.quads = long(Q.quads.size());
  const size_t n = Q.points.size();
  // Topology: edges and their face counts; vertex valences and face counts.
  std::map<std::pair<int, int>, int> edge_faces;
  std::map<std::pair<int, int>, int> directed;
  std::vector<int> faces_at(n, 0);
  for (const auto& f : Q.quads)
    for (int k = 0; k < 4; ++k) {
      const int a = f[size_t(k)], b = f[size_t((k + 1) % 4)];
      ++edge_faces[std::minmax(a, b)];
      ++directed[{a, b}];
      ++faces_at[size_t(a)];
    }
  std::vector<std::set<int>> nbr(n);
  std::vector<char> boundary(n, 0);
  for (const auto& [e, c] : edge_faces) {
    nbr[size_t(e.first)].insert(e.second);
    nbr[size_t(e.second)].insert(e.first);
    if (c == 1) boundary[size_t(e.first)] = boundary[size_t(e.second)] = 1;
    if (c > 2) ++q.nonmanifold;
  }
  for (const auto& [e, c] : directed)
    if (c > 1) ++q.nonmanifold;  // inconsistently oriented or duplicated
  for (size_t v = 0; v < n; ++v) {
    if (faces_at[v] == 0) continue;
    const bool irregular = boundary[v] ? faces_at[v] != 2 : nbr[v].size() != 4;
    q.irregular_vertices += irregular ? 1 : 0;
  }
  // Geometry.
  Eigen::Vector3d lo = Q.points.empty() ? Eigen::Vector3d::Zero() : Q.points[0], hi = lo;
  for (const auto& p : Q.points) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  const double diag = (hi - lo).norm();
  double angle_sum = 0, aspect_sum = 0, amin = 1e300, amax = 0, sq = 0;
  q.angle_min = 360;
  long corners = 0;
  // Cap quads are checked against their cap's vector area taken along its boundary (the
  // row around the pole), which does not depend on where the interior vertices went.
  std::vector<Eigen::Vector3d> cap_area(Q.caps.size(), Eigen::Vector3d::Zero());
  for (size_t c = 0; c < Q.caps.size(); ++c) {
    std::set<std::pair<int, int>> directed_edges;
    for (size_t fi = Q.caps[c].first; fi < Q.caps[c].second; ++fi)
      for (int k = 0; k < 4; ++k) directed_edges.insert({Q.quads[fi][size_t(k)], Q.quads[fi][size_t((k + 1) % 4)]});
    for (const auto& [a, b] : directed_edges)
      if (!directed_edges.count({b, a})) cap_area[c] += 0.5 * Q.points[size_t(a)].cross(Q.points[size_t(b)]);
  }
  long measured = 0;
  for (size_t fi = 0; fi < Q.quads.size(); ++fi) {
    const auto& f = Q.quads[fi];
    const Eigen::Vector3d P[4] = {Q.points[size_t(f[0])], Q.points[size_t(f[1])], Q.points[size_t(f[2])], Q.points[size_t(f[3])]};
    double len[4];
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d e1 = P[(k + 1) % 4] - P[k], e0 = P[(k + 3) % 4] - P[k];
      len[k] = e1.norm();
      if (e1.norm() == 0 || e0.norm() == 0) continue;
      const double ang = std::acos(std::clamp(e1.normalized().dot(e0.normalized()), -1.0, 1.0)) * 180 / M_PI;
      q.angle_min = std::min(q.angle_min, ang);
      q.angle_max = std::max(q.angle_max, ang);
      angle_sum += ang;
      ++corners;
    }
    const double s1 = len[0] + len[2], s2 = len[1] + len[3];
    const double aspect = s1 > 0 && s2 > 0 ? std::max(s1 / s2, s2 / s1) : INFINITY;
    aspect_sum += aspect;
    q.aspect_max = std::max(q.aspect_max, aspect);
    const Eigen::Vector3d n1 = (P[1] - P[0]).cross(P[3] - P[0]), n2 = (P[3] - P[2]).cross(P[1] - P[2]);
    const double area = 0.5 * (n1.norm() + n2.norm());
    if (area <= 1e-14 * diag * diag) ++q.degenerate;
    amin = std::min(amin, area);
    amax = std::max(amax, area);
    if (fi >= Q.grid_quads) {
      // A cap covers the punctured one-ring, which has no slit coordinates: no distance.
      size_t c = 0;
      while (c + 1 < Q.caps.size() && fi >= Q.caps[c].second) ++c;
      if ((n1 + n2).dot(cap_area[c]) < 0 && area > 1e-14 * diag * diag) ++q.flipped;
      continue;
    }
    // Distance samples: the centre and the four edge midpoints of the bilinear quad (the
    // corners lie on the surface), each against the surface point at the same slit
    // coordinates (a hair inside the quad, so slit rows resolve to its side), measured along
    // that point's face normal: the tangential part of the offset is a shift along the
    // surface, not away from it.
    const std::array<Eigen::Vector2d, 4> t = quadCornerTau(Q, fi);
    const double st[5][2] = {{0.5, 0.5}, {0.5, 0}, {1, 0.5}, {0.5, 1}, {0, 0.5}};
    for (const auto& w : st) {
      const double e = 1e-6, su = std::clamp(w[0], e, 1 - e), sv = std::clamp(w[1], e, 1 - e);
      const Eigen::Vector3d x = (1 - w[0]) * (1 - w[1]) * P[0] + w[0] * (1 - w[1]) * P[1] + w[0] * w[1] * P[2] +
                                (1 - w[0]) * w[1] * P[3];
      const Eigen::Vector2d tw = (1 - su) * (1 - sv) * t[0] + su * (1 - sv) * t[1] + su * sv * t[2] + (1 - su) * sv * t[3];
      const DomainHit h = loc.locate(tw.x(), tw.y());
      if (h.face < 0) continue;
      const auto fn = M.calc_face_normal(FaceHandle(h.face));
      const double d = std::abs((x - pointAt(M, h)).dot(Eigen::Vector3d(fn[0], fn[1], fn[2])));
      sq += d * d;
      ++measured;
      q.hausdorff = std::max(q.hausdorff, d);
    }
    // Flipped: the quad faces against the surface patch it replaces (vector areas).
    if ((n1 + n2).dot(patchVectorArea(Q, fi, M, loc)) < 0 && area > 1e-14 * diag * diag) ++q.flipped;
  }
  q.angle_mean = corners ? angle_sum / double(corners) : 0;
  q.aspect_mean = Q.quads.empty() ? 0 : aspect_sum / double(Q.quads.size());
  q.area_ratio = amin > 0 ? amax / amin : INFINITY;
  q.rms_distance = measured == 0 || diag == 0 ? 0 : std::sqrt(sq / double(measured)) / diag;
  q.hausdorff = diag > 0 ? q.hausdorff / diag : 0;
  return q;
}

void writeQuadObj(const std::string& path, const QuadMesh& Q, double log_rho) {
  const std::string ext = fileExtension(path);
  if (ext != "obj" && ext != "ply") throw InputError(fileMessage(path, "output must be .obj or .ply"));
  writeAtomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(fileMessage(path, "cannot open output for writing"));
    if (ext == "obj") {
      std::fprintf(f, "# slitmap %s quad remesh: %zu quads, %d columns x %d rows\n", SLITMAP_VERSION, Q.quads.size(), Q.columns,
                   Q.rows);
      for (const auto& p : Q.points) std::fprintf(f, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
      // Two vt per vertex: U and U + 1 (the quads of the last column continue past U = 1).
      for (int pass = 0; pass < 2; ++pass)
        for (const auto& t : Q.tau) std::fprintf(f, "vt %.17g %.17g\n", t.y() / (2 * M_PI) + pass, t.x() / log_rho);
      const int n = int(Q.points.size());
      for (size_t fi = 0; fi < Q.quads.size(); ++fi) {
        const auto& q = Q.quads[fi];
        const std::array<Eigen::Vector2d, 4> t = quadCornerTau(Q, fi);
        std::fputc('f', f);
        for (int k = 0; k < 4; ++k) {
          const int v = q[size_t(k)];
          const bool wrap = t[size_t(k)].y() >= 2 * M_PI;  // column 0 seen from the last column
          std::fprintf(f, " %d/%d", v + 1, v + 1 + (wrap ? n : 0));
        }
        std::fputc('\n', f);
      }
    } else {
      std::fprintf(f, "ply\nformat binary_little_endian 1.0\ncomment slitmap %s quad remesh\nelement vertex %zu\n"
                      "property double x\nproperty double y\nproperty double z\nproperty double u\nproperty double v\n"
                      "element face %zu\nproperty list uchar int vertex_indices\nend_header\n",
                   SLITMAP_VERSION, Q.points.size(), Q.quads.size());
      for (size_t i = 0; i < Q.points.size(); ++i) {
        const double d[5] = {Q.points[i].x(), Q.points[i].y(), Q.points[i].z(), Q.tau[i].x(), Q.tau[i].y()};
        std::fwrite(d, sizeof(double), 5, f);
      }
      for (const auto& q : Q.quads) {
        const unsigned char four = 4;
        std::fwrite(&four, 1, 1, f);
        std::fwrite(q.data(), sizeof(int), 4, f);
      }
    }
    const bool bad = std::ferror(f) != 0;
    std::fclose(f);
    if (bad) throw InputError(fileMessage(path, "write failed"));
  });
}

}  // namespace slitmap
