// Procedural meshes (see generate.h).
#include "slitmap/io/generate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <random>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/util/image.h"

namespace slitmap {

namespace {

using V2 = Eigen::Vector2d;

double uniform01(std::mt19937_64& rng) { return double(rng() >> 11) * (1.0 / 9007199254740992.0); }

double orient(const V2& a, const V2& b, const V2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// > 0 when d lies inside the circumcircle of the counter-clockwise triangle abc.
double inCircle(const V2& a, const V2& b, const V2& c, const V2& d) {
  const double adx = a.x() - d.x(), ady = a.y() - d.y();
  const double bdx = b.x() - d.x(), bdy = b.y() - d.y();
  const double cdx = c.x() - d.x(), cdy = c.y() - d.y();
  return (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) - (bdx * bdx + bdy * bdy) * (adx * cdy - cdx * ady) +
         (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady);
}

// Bowyer-Watson Delaunay triangulation with neighbour links (n[i] is opposite v[i]).
class Delaunay {
 public:
  struct Tri {
    int v[3];
    int n[3];
    bool alive;
  };
  std::vector<V2> P;
  std::vector<Tri> T;

  explicit Delaunay(const std::vector<V2>& pts) : P(pts) {
    V2 lo = pts[0], hi = pts[0];
    for (const auto& p : pts) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
    const V2 c = 0.5 * (lo + hi);
    const double r = 20 * std::max((hi - lo).maxCoeff(), 1e-9);
    super_ = int(P.size());
    P.push_back(c + V2(-r, -r));
    P.push_back(c + V2(r, -r));
    P.push_back(c + V2(0, r));
    T.push_back({{super_, super_ + 1, super_ + 2}, {-1, -1, -1}, true});
    last_ = 0;
    for (int i = 0; i < super_; ++i) insert(i);
  }

  // Live triangles not touching the super triangle.
  std::vector<std::array<int, 3>> triangles() const {
    std::vector<std::array<int, 3>> out;
    for (const auto& t : T)
      if (t.alive && t.v[0] < super_ && t.v[1] < super_ && t.v[2] < super_) out.push_back({t.v[0], t.v[1], t.v[2]});
    return out;
  }

 private:
  int super_ = 0, last_ = 0;

  int locate(const V2& p) {
    int t = last_;
    if (!T[size_t(t)].alive) t = int(std::find_if(T.begin(), T.end(), [](const Tri& x) { return x.alive; }) - T.begin());
    for (size_t steps = 0; steps < 4 * T.size() + 16; ++steps) {
      const Tri& tr = T[size_t(t)];
      int next = -1;
      for (int i = 0; i < 3; ++i) {
        const V2& a = P[size_t(tr.v[(i + 1) % 3])];
        const V2& b = P[size_t(tr.v[(i + 2) % 3])];
        if (orient(a, b, p) < 0) { next = tr.n[i]; break; }
      }
      if (next < 0) return t;
      t = next;
    }
    throw InternalError("Delaunay point location did not converge");
  }

  void insert(int pi) {
    const V2& p = P[size_t(pi)];
    const int t0 = locate(p);
    std::vector<int> bad{t0}, stack{t0};
    std::vector<char>& mark = mark_;
    if (mark.size() < T.size()) mark.resize(T.size() * 2, 0);
    mark[size_t(t0)] = 1;
    while (!stack.empty()) {
      const int t = stack.back();
      stack.pop_back();
      for (int i = 0; i < 3; ++i) {
        const int nb = T[size_t(t)].n[i];
        if (nb < 0 || mark[size_t(nb)]) continue;
        const Tri& q = T[size_t(nb)];
        if (inCircle(P[size_t(q.v[0])], P[size_t(q.v[1])], P[size_t(q.v[2])], p) > 0) {
          mark[size_t(nb)] = 1;
          bad.push_back(nb);
          stack.push_back(nb);
        }
      }
    }
    struct Edge { int a, b, outer; };
    std::vector<Edge> rim;
    for (int t : bad)
      for (int i = 0; i < 3; ++i) {
        const int nb = T[size_t(t)].n[i];
        if (nb >= 0 && mark[size_t(nb)]) continue;
        rim.push_back({T[size_t(t)].v[(i + 1) % 3], T[size_t(t)].v[(i + 2) % 3], nb});
      }
    for (int t : bad) { T[size_t(t)].alive = false; mark[size_t(t)] = 0; }
    std::map<int, int> by_a, by_b;
    const int first = int(T.size());
    for (size_t e = 0; e < rim.size(); ++e) {
      const int id = first + int(e);
      T.push_back({{rim[e].a, rim[e].b, pi}, {-1, -1, rim[e].outer}, true});
      by_a[rim[e].a] = id;
      by_b[rim[e].b] = id;
      if (rim[e].outer >= 0) {
        Tri& o = T[size_t(rim[e].outer)];
        for (int i = 0; i < 3; ++i) {
          const int a = o.v[(i + 1) % 3], b = o.v[(i + 2) % 3];
          if (a == rim[e].b && b == rim[e].a) o.n[i] = id;
        }
      }
    }
    for (size_t e = 0; e < rim.size(); ++e) {
      Tri& t = T[size_t(first) + e];
      t.n[0] = by_a.at(t.v[1]);  // edge (b, p) is shared with the triangle starting at b
      t.n[1] = by_b.at(t.v[0]);  // edge (p, a) with the triangle ending at a
    }
    if (mark_.size() < T.size()) mark_.resize(T.size() * 2, 0);
    last_ = first;
  }

  std::vector<char> mark_;
};

// Samples a closed curve at spacing about h (equal arclength).
std::vector<V2> sampleCurve(const Curve& c, double h) {
  const int dense = 4096;
  std::vector<V2> d(dense + 1);
  std::vector<double> s(dense + 1, 0);
  for (int i = 0; i <= dense; ++i) d[size_t(i)] = c(double(i % dense) / dense);
  for (int i = 1; i <= dense; ++i) s[size_t(i)] = s[size_t(i - 1)] + (d[size_t(i)] - d[size_t(i - 1)]).norm();
  const int n = std::max(8, int(std::lround(s[dense] / h)));
  std::vector<V2> out;
  int j = 0;
  for (int k = 0; k < n; ++k) {
    const double target = s[dense] * k / n;
    while (j < dense && s[size_t(j + 1)] < target) ++j;
    const double t = (target - s[size_t(j)]) / std::max(1e-300, s[size_t(j + 1)] - s[size_t(j)]);
    out.push_back((1 - t) * d[size_t(j)] + t * d[size_t(j + 1)]);
  }
  return out;
}

bool insidePolygon(const std::vector<V2>& poly, const V2& p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x())
      in = !in;
  }
  return in;
}

double distanceToPolygon(const std::vector<V2>& poly, const V2& p) {
  double best = 1e300;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const V2 a = poly[j], b = poly[i], ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(1e-300, ab.squaredNorm()), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).squaredNorm());
  }
  return std::sqrt(best);
}

void addFace(SourceMesh& m, int a, int b, int c) { m.triangles.push_back({a, b, c}); }

}  // namespace

Curve circleCurve(const Eigen::Vector2d& c, double r) {
  return [c, r](double t) { return V2(c.x() + r * std::cos(2 * M_PI * t), c.y() + r * std::sin(2 * M_PI * t)); };
}

Curve ellipseCurve(const Eigen::Vector2d& c, double a, double b, double angle) {
  return [c, a, b, angle](double t) {
    const V2 p(a * std::cos(2 * M_PI * t), b * std::sin(2 * M_PI * t));
    return V2(c.x() + std::cos(angle) * p.x() - std::sin(angle) * p.y(), c.y() + std::sin(angle) * p.x() + std::cos(angle) * p.y());
  };
}

SourceMesh meshPlanarDomain(const Curve& outer, const std::vector<Curve>& holes, double h, double jitter, unsigned seed) {
  std::vector<std::vector<V2>> curves;
  curves.push_back(sampleCurve(outer, h));
  for (const auto& c : holes) curves.push_back(sampleCurve(c, h));
  std::vector<V2> pts;
  for (const auto& c : curves) pts.insert(pts.end(), c.begin(), c.end());
  V2 lo = curves[0][0], hi = curves[0][0];
  for (const auto& p : curves[0]) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  std::mt19937_64 rng(seed);
  const double dy = h * std::sqrt(3.0) / 2;
  // Lattice rows in snake order keep the Delaunay walk short.
  int row = 0;
  for (double y = lo.y() + 0.5 * dy; y < hi.y(); y += dy, ++row) {
    std::vector<V2> line;
    for (double x = lo.x() + (row % 2 ? 0.5 * h : 0.0); x < hi.x(); x += h) {
      // Two draws in sequence (the order of a constructor's arguments is unspecified: GCC
      // evaluated the second first, and the committed samples were made that way).
      const double jy = uniform01(rng), jx = uniform01(rng);
      V2 p(x + jitter * h * (jx - 0.5), y + jitter * h * (jy - 0.5));
      if (!insidePolygon(curves[0], p)) continue;
      bool ok = true;
      for (size_t k = 1; k < curves.size() && ok; ++k) ok = !insidePolygon(curves[k], p);
      for (size_t k = 0; k < curves.size() && ok; ++k) ok = distanceToPolygon(curves[k], p) >= 0.6 * h;
      if (ok) line.push_back(p);
    }
    if (row % 2) std::reverse(line.begin(), line.end());
    pts.insert(pts.end(), line.begin(), line.end());
  }
  Delaunay dt(pts);
  SourceMesh m;
  m.format = "generated";
  for (const auto& p : pts) m.positions.emplace_back(p.x(), p.y(), 0.0);
  for (const auto& t : dt.triangles()) {
    const V2 c = (pts[size_t(t[0])] + pts[size_t(t[1])] + pts[size_t(t[2])]) / 3.0;
    if (!insidePolygon(curves[0], c)) continue;
    bool hole = false;
    for (size_t k = 1; k < curves.size() && !hole; ++k) hole = insidePolygon(curves[k], c);
    if (!hole) addFace(m, t[0], t[1], t[2]);
  }
  m.polygons_read = long(m.triangles.size());
  return m;
}

SourceMesh meshCylinder(double r, double H, double h) {
  SourceMesh m;
  m.format = "generated";
  const int n = std::max(8, int(std::lround(2 * M_PI * r / h)));
  const double step = 2 * M_PI * r / n * std::sqrt(3.0) / 2;
  const int rows = std::max(1, int(std::lround(H / step)));
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * (i + 0.5 * (j % 2)) / n;
      m.positions.emplace_back(r * std::cos(a), r * std::sin(a), H * j / rows);
    }
  auto id = [n](int i, int j) { return j * n + ((i % n) + n) % n; };
  for (int j = 0; j < rows; ++j)
    for (int i = 0; i < n; ++i) {
      if (j % 2 == 0) {
        addFace(m, id(i, j), id(i + 1, j), id(i, j + 1));
        addFace(m, id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
      } else {
        addFace(m, id(i, j), id(i + 1, j), id(i + 1, j + 1));
        addFace(m, id(i, j), id(i + 1, j + 1), id(i, j + 1));
      }
    }
  m.polygons_read = long(m.triangles.size());
  return m;
}

SourceMesh meshTorus(double R, double r, double h) {
  SourceMesh m;
  m.format = "generated";
  const int n = std::max(8, int(std::lround(2 * M_PI * R / h)));
  const int k = std::max(6, int(std::lround(2 * M_PI * r / h)));
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n, b = 2 * M_PI * j / k;
      m.positions.emplace_back((R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a), r * std::sin(b));
    }
  auto id = [n, k](int i, int j) { return ((j % k) + k) % k * n + ((i % n) + n) % n; };
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < n; ++i) {
      addFace(m, id(i, j), id(i + 1, j), id(i + 1, j + 1));
      addFace(m, id(i, j), id(i + 1, j + 1), id(i, j + 1));
    }
  m.polygons_read = long(m.triangles.size());
  return m;
}

SourceMesh meshSphere(double radius, int subdivisions) {
  SourceMesh m;
  m.format = "generated";
  m.positions = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  subdivideMidpoint(m, subdivisions);
  for (auto& p : m.positions) p = radius * p.normalized();
  m.polygons_read = long(m.triangles.size());
  return m;
}

void stereographicToSphere(SourceMesh& m) {
  for (auto& p : m.positions) {
    const double x = p.x(), y = p.y(), s = 1 + x * x + y * y;
    p = Eigen::Vector3d(2 * x / s, 2 * y / s, (x * x + y * y - 1) / s);
  }
}

void subdivideMidpoint(SourceMesh& m, int levels) {
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      const int id = int(m.positions.size());
      m.positions.push_back(0.5 * (m.positions[size_t(a)] + m.positions[size_t(b)]));
      if (!m.vertex_colors.empty()) m.vertex_colors.push_back(0.5f * (m.vertex_colors[size_t(a)] + m.vertex_colors[size_t(b)]));
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<int, 3>> F;
    std::vector<std::array<Eigen::Vector2f, 3>> UV;
    F.reserve(m.triangles.size() * 4);
    for (size_t f = 0; f < m.triangles.size(); ++f) {
      const auto t = m.triangles[f];
      const int ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]), ca = midpoint(t[2], t[0]);
      F.push_back({t[0], ab, ca});
      F.push_back({ab, t[1], bc});
      F.push_back({ca, bc, t[2]});
      F.push_back({ab, bc, ca});
      if (!m.corner_uv.empty()) {
        const auto& u = m.corner_uv[f];
        const Eigen::Vector2f uab = 0.5f * (u[0] + u[1]), ubc = 0.5f * (u[1] + u[2]), uca = 0.5f * (u[2] + u[0]);
        UV.push_back({u[0], uab, uca});
        UV.push_back({uab, u[1], ubc});
        UV.push_back({uca, ubc, u[2]});
        UV.push_back({uab, ubc, uca});
      }
    }
    m.triangles.swap(F);
    m.corner_uv.swap(UV);
  }
  m.polygons_read = long(m.triangles.size());
}

SourceMesh makeFaceShell(long faces, unsigned seed) {
  const double a = 1.0, b = 1.3;
  std::vector<Curve> holes = {ellipseCurve({-0.38, 0.28}, 0.17, 0.085, 0.12), ellipseCurve({0.38, 0.28}, 0.17, 0.085, -0.12),
                              ellipseCurve({0.0, -0.55}, 0.30, 0.075)};
  const double area = M_PI * a * b - M_PI * (2 * 0.17 * 0.085 + 0.30 * 0.075);
  const double h = std::sqrt(area / (double(faces) * std::sqrt(3.0) / 4));
  SourceMesh m = meshPlanarDomain(ellipseCurve({0, 0}, a, b), holes, h, 0.2, seed);
  std::mt19937_64 rng(seed);
  struct Bump { double x, y, s, amp; };
  std::vector<Bump> bumps;
  for (int i = 0; i < 40; ++i)
    bumps.push_back({2 * a * (uniform01(rng) - 0.5), 2 * b * (uniform01(rng) - 0.5), 0.05 + 0.1 * uniform01(rng),
                     0.012 * (uniform01(rng) - 0.5)});
  for (size_t i = 0; i < m.positions.size(); ++i) {
    auto& p = m.positions[i];
    const double x = p.x(), y = p.y();
    double z = 0.55 * std::sqrt(std::max(0.0, 1.0 - (x / 1.15) * (x / 1.15) - (y / 1.45) * (y / 1.45)));
    z += 0.22 * std::exp(-(x / 0.13) * (x / 0.13) - ((y + 0.05) / 0.28) * ((y + 0.05) / 0.28));  // nose
    z += 0.05 * std::exp(-((y - 0.45) / 0.08) * ((y - 0.45) / 0.08)) * std::exp(-(x / 0.6) * (x / 0.6));  // brow
    z -= 0.04 * std::exp(-((x + 0.38) / 0.2) * ((x + 0.38) / 0.2) - ((y - 0.28) / 0.14) * ((y - 0.28) / 0.14));  // sockets
    z -= 0.04 * std::exp(-((x - 0.38) / 0.2) * ((x - 0.38) / 0.2) - ((y - 0.28) / 0.14) * ((y - 0.28) / 0.14));
    for (const auto& bp : bumps) z += bp.amp * std::exp(-((x - bp.x) * (x - bp.x) + (y - bp.y) * (y - bp.y)) / (bp.s * bp.s));
    z += 0.0015 * (uniform01(rng) - 0.5);  // scanner noise
    p.z() = z;
  }
  m.corner_uv.reserve(m.triangles.size());
  for (const auto& t : m.triangles) {
    std::array<Eigen::Vector2f, 3> uv;
    for (int k = 0; k < 3; ++k) {
      // Planar parameter -> [0,1]^2 (before lifting, positions x,y are unchanged).
      const auto& p = m.positions[size_t(t[size_t(k)])];
      uv[size_t(k)] = Eigen::Vector2f(float((p.x() / a + 1) / 2), float((p.y() / b + 1) / 2));
    }
    m.corner_uv.push_back(uv);
  }
  return m;
}

SourceMesh makePlanarThreeHoles(double h) {
  return meshPlanarDomain(circleCurve({0, 0}, 1.0),
                          {circleCurve({0.4, 0.1}, 0.18), circleCurve({-0.35, 0.3}, 0.12), circleCurve({-0.1, -0.45}, 0.15)}, h);
}

SourceMesh makeBenchmarkSheet(long faces, unsigned seed) {
  std::vector<Curve> holes;
  const double hx[7] = {0.45, -0.45, 0.0, 0.5, -0.5, 0.2, -0.2}, hy[7] = {0.3, 0.3, 0.0, -0.35, -0.35, 0.65, -0.65};
  const double hr[7] = {0.14, 0.12, 0.16, 0.1, 0.11, 0.08, 0.09};
  double holes_area = 0;
  for (int i = 0; i < 7; ++i) { holes.push_back(circleCurve({hx[i], hy[i]}, hr[i])); holes_area += M_PI * hr[i] * hr[i]; }
  int levels = 0;
  long base = faces;
  while (base > 120000) { base /= 4; ++levels; }
  const double area = M_PI - holes_area;
  const double h = std::sqrt(area / (double(base) * std::sqrt(3.0) / 4));
  SourceMesh m = meshPlanarDomain(circleCurve({0, 0}, 1.0), holes, h, 0.15, seed);
  subdivideMidpoint(m, levels);
  for (auto& p : m.positions)
    p.z() = 0.25 * std::sin(2.1 * p.x()) * std::cos(1.7 * p.y()) + 0.1 * std::sin(5 * p.x() + 3 * p.y());
  return m;
}

TexturedScan makeTexturedScan(long faces, int tiles) {
  TexturedScan S;
  if (tiles < 1 || tiles > 100) throw InputError("generate scan: --tiles must be between 1 and 100");
  if (tiles <= 10) {
    S.tiles_x = tiles;
  } else {
    S.tiles_x = int(std::lround(std::sqrt(double(tiles))));
    if (S.tiles_x * S.tiles_x != tiles) throw InputError("generate scan: --tiles above 10 must be a square number (16, 25, ...)");
    S.tiles_y = S.tiles_x;
  }
  // n x n grid cells of two triangles, n a multiple of the tile counts.
  const long step = long(S.tiles_x) * S.tiles_y;
  long n = std::max(step, long(std::lround(std::sqrt(double(faces) / 2) / double(step))) * step);
  SourceMesh& m = S.mesh;
  for (long j = 0; j <= n; ++j)
    for (long i = 0; i <= n; ++i) m.positions.push_back(scanSurfacePoint(double(i) / double(n), double(j) / double(n)));
  for (int t = 0; t < S.tiles_x * S.tiles_y; ++t) {
    const int tile = 1001 + t % S.tiles_x + 10 * (t / S.tiles_x);
    Material mat;
    mat.name = "TextureAtlas_" + std::to_string(tile);
    mat.base_color.path = "texture_" + std::to_string(tile) + ".png";
    m.materials.push_back(mat);
  }
  const long cx = n / S.tiles_x, cy = n / S.tiles_y;
  auto vid = [&](long i, long j) { return int(j * (n + 1) + i); };
  for (long j = 0; j < n; ++j)
    for (long i = 0; i < n; ++i) {
      const int tu = int(i / cx), tv = int(j / cy);
      auto uv = [&](long a, long b) {
        return Eigen::Vector2f(float(tu + double(a - tu * cx) / double(cx)), float(tv + double(b - tv * cy) / double(cy)));
      };
      const bool flip = (i + j) % 2 == 1;  // alternate diagonals
      const std::array<std::array<long, 2>, 4> q{{{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}}};
      const std::array<std::array<int, 3>, 2> tri = flip ? std::array<std::array<int, 3>, 2>{{{0, 1, 3}, {1, 2, 3}}}
                                                         : std::array<std::array<int, 3>, 2>{{{0, 1, 2}, {0, 2, 3}}};
      for (const auto& t : tri) {
        m.triangles.push_back({vid(q[size_t(t[0])][0], q[size_t(t[0])][1]), vid(q[size_t(t[1])][0], q[size_t(t[1])][1]),
                               vid(q[size_t(t[2])][0], q[size_t(t[2])][1])});
        m.corner_uv.push_back({uv(q[size_t(t[0])][0], q[size_t(t[0])][1]), uv(q[size_t(t[1])][0], q[size_t(t[1])][1]),
                               uv(q[size_t(t[2])][0], q[size_t(t[2])][1])});
        m.face_material.push_back(tu + S.tiles_x * tv);
      }
    }
  m.polygons_read = long(m.triangles.size());
  return S;
}

Eigen::Vector3d scanSurfacePoint(double x, double y) {
  return Eigen::Vector3d(x, y, 0.12 * std::sin(2.7 * x + 0.4) * std::cos(3.1 * y - 0.2) + 0.03 * std::sin(11 * x + 7 * y));
}

// sRGB-encoded values in [0.1, 0.9], smooth (at most 9 cycles across the square), decoded.
Eigen::Vector3f scanColor(double x, double y) {
  const double r = 0.5 + 0.35 * std::sin(2 * M_PI * 7 * x + 1.3) * std::cos(2 * M_PI * 5 * y);
  const double g = 0.5 + 0.35 * std::sin(2 * M_PI * (4 * x + 6 * y));
  const double b = 0.5 + 0.3 * std::cos(2 * M_PI * 9 * y - 0.7) * std::sin(2 * M_PI * 3 * x);
  return Eigen::Vector3f(srgbToLinear(float(r)), srgbToLinear(float(g)), srgbToLinear(float(b)));
}

Eigen::Vector2d scanTilePoint(const TexturedScan& S, int k, int px, int py, int size) {
  const int tu = k % S.tiles_x, tv = k / S.tiles_x;
  const double u = (px + 0.5) / size, v = 1.0 - (py + 0.5) / size;
  return Eigen::Vector2d((tu + u) / S.tiles_x, (tv + v) / S.tiles_y);
}

void writeSourceMtl(const std::string& path, const std::vector<Material>& materials) {
  writeAtomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(fileMessage(path, "cannot open output for writing"));
    std::unique_ptr<FILE, int (*)(FILE*)> guard(f, &std::fclose);
    std::fprintf(f, "# generated by slitmap %s\n", SLITMAP_VERSION);
    for (const auto& m : materials) {
      std::fprintf(f, "newmtl %s\nKd %.6g %.6g %.6g\n", m.name.c_str(), m.factor[0], m.factor[1], m.factor[2]);
      if (!m.base_color.path.empty()) std::fprintf(f, "map_Kd %s\n", m.base_color.path.c_str());
    }
    if (std::ferror(f)) throw InputError(fileMessage(path, "write failed"));
  });
}

void writeSourceObj(const std::string& path, const SourceMesh& m, const std::string& mtl_file, const std::string& material) {
  writeAtomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(fileMessage(path, "cannot open output for writing"));
    std::unique_ptr<FILE, int (*)(FILE*)> guard(f, &std::fclose);
    std::fprintf(f, "# generated by slitmap %s\n", SLITMAP_VERSION);
    if (!mtl_file.empty()) std::fprintf(f, "mtllib %s\n", mtl_file.c_str());
    for (const auto& p : m.positions) std::fprintf(f, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    const bool uv = !m.corner_uv.empty();
    if (uv)
      for (const auto& t : m.corner_uv)
        for (int k = 0; k < 3; ++k) std::fprintf(f, "vt %.9g %.9g\n", t[size_t(k)].x(), t[size_t(k)].y());
    if (!material.empty()) std::fprintf(f, "usemtl %s\n", material.c_str());
    int current = -2;
    for (size_t i = 0; i < m.triangles.size(); ++i) {
      const auto& t = m.triangles[i];
      if (!m.face_material.empty() && m.face_material[i] != current) {
        current = m.face_material[i];
        if (current >= 0 && size_t(current) < m.materials.size()) std::fprintf(f, "usemtl %s\n", m.materials[size_t(current)].name.c_str());
      }
      if (uv)
        std::fprintf(f, "f %d/%zu %d/%zu %d/%zu\n", t[0] + 1, 3 * i + 1, t[1] + 1, 3 * i + 2, t[2] + 1, 3 * i + 3);
      else
        std::fprintf(f, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    if (std::ferror(f)) throw InputError(fileMessage(path, "write failed"));
  });
}

}  // namespace slitmap
