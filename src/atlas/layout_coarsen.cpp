// Coarse-to-fine support for the even layout: see layout_coarsen.h for what and why.
#include "slitmap/atlas/layout_coarsen.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <deque>

namespace slitmap {

namespace {

constexpr double kTwoPi = 2 * M_PI;
constexpr int kMinLoopVertices = 4;
constexpr int kMaxWalk = 1000;  // steps of one point location
// Largest U extent of a face (and so of an edge): unwrapping a face next to one of its
// corners (wrap into (-pi, pi]) is only right for faces narrower than pi; coarse faces are
// kept below pi / 2, and a fine mesh with a face wider than that gets no coarse level.
constexpr double kMaxSpan = M_PI / 2;
constexpr double kCoordEps = 1e-13;  // absolute precision of domain coordinates (collapseOk)

double wrap(double d) { return d - kTwoPi * std::round(d / kTwoPi); }

// Domain coordinates per vertex: x = the base U (the corner on the cut's high side adds 2 pi),
// y = u / log rho (0 on gamma_0, 1 on gamma_1, boundary levels exact); loop per vertex or -1.
struct Domain {
  std::vector<double> x, y;
  std::vector<int> loop;
};

Domain domainOf(const TriMesh& M, const SlitMap& S, const std::vector<BoundaryLoop>& loops) {
  Domain d;
  d.x.assign(M.n_vertices(), 0.0);
  d.y.assign(M.n_vertices(), 0.0);
  d.loop.assign(M.n_vertices(), -1);
  for (auto h : M.halfedges()) {
    if (M.is_boundary(h)) continue;
    d.x[size_t(M.to_vertex_handle(h).idx())] = S.v[size_t(h.idx())] - kTwoPi * (S.on_cut_high_side[size_t(h.idx())] ? 1 : 0);
  }
  for (auto v : M.vertices()) d.y[size_t(v.idx())] = S.u[size_t(v.idx())] / S.log_rho;
  for (size_t k = 0; k < loops.size(); ++k) {
    const double lv = S.role[k] == LoopRole::Outer ? 0.0 : S.role[k] == LoopRole::Inner ? 1.0 : S.level[k] / S.log_rho;
    for (auto v : loops[k].vertices) d.y[size_t(v.idx())] = lv, d.loop[size_t(v.idx())] = int(k);
  }
  return d;
}

// Twice the signed domain area of (a, b, c), with b and c unwrapped next to a.
double orient(const Domain& d, int a, int b, int c, double xa) {
  const double xb = xa + wrap(d.x[size_t(b)] - xa), xc = xa + wrap(d.x[size_t(c)] - xa);
  return (xb - xa) * (d.y[size_t(c)] - d.y[size_t(a)]) - (xc - xa) * (d.y[size_t(b)] - d.y[size_t(a)]);
}

// Whether collapsing h (its from-vertex v0 into its to-vertex v1, both staying where they
// are) is allowed (header, step 1): OpenMesh's topological test, then the domain's.
bool collapseOk(TriMesh& M, const Domain& d, const std::vector<int>& loop_size, HalfedgeHandle h) {
  const VertexHandle vh0 = M.from_vertex_handle(h), vh1 = M.to_vertex_handle(h);
  const int v0 = vh0.idx(), v1 = vh1.idx(), l0 = d.loop[size_t(v0)];
  if (l0 >= 0) {  // along a boundary edge of its own loop, U monotone across v0, loop kept
    if (d.loop[size_t(v1)] != l0 || !M.is_boundary(M.edge_handle(h))) return false;
    if (loop_size[size_t(l0)] <= kMinLoopVertices) return false;
    const auto hb = M.halfedge_handle(vh0);  // the outgoing boundary half-edge
    if (!M.is_boundary(hb)) return false;
    const int n1 = M.to_vertex_handle(hb).idx(), n2 = M.from_vertex_handle(M.prev_halfedge_handle(hb)).idx();
    const int other = n1 == v1 ? n2 : n1;
    const double x0 = d.x[size_t(v0)];
    if (!(wrap(x0 - d.x[size_t(v1)]) * wrap(d.x[size_t(other)] - x0) > 0)) return false;
  }
  if (!M.is_collapse_ok(h)) return false;
  const FaceHandle fl = M.face_handle(h), fr = M.face_handle(M.opposite_halfedge_handle(h));
  const Eigen::Vector3d p1 = toEigen(M.point(vh1));
  for (auto f : M.vf_range(vh0)) {
    if (f == fl || f == fr) continue;
    int c[3], k = 0;
    Eigen::Vector3d p[3], q[3];
    for (auto v : M.fv_range(f)) {
      c[k] = v.idx() == v0 ? v1 : v.idx();
      q[k] = toEigen(M.point(v));
      p[k] = v.idx() == v0 ? p1 : q[k];
      ++k;
    }
    const double xa = d.x[size_t(c[0])];
    const double xb = wrap(d.x[size_t(c[1])] - xa), xc = wrap(d.x[size_t(c[2])] - xa);
    if (std::abs(xb) > kMaxSpan || std::abs(xc) > kMaxSpan || std::abs(xb - xc) > kMaxSpan) return false;
    const double yb = d.y[size_t(c[1])] - d.y[size_t(c[0])], yc = d.y[size_t(c[2])] - d.y[size_t(c[0])];
    // non-degenerate: sin of the corner angle above 1e-10, in the domain and in 3D, and the
    // domain area above what rounding of the coordinates themselves can flip (kCoordEps: a
    // few hundred ulps of U in [0, 2 pi) and V in [0, 1]; fuzz_coarsen found a face of a
    // crushed region, edges ~1e-12 long, whose area -4e-29 changed sign with the unit of U)
    const double area2 = xb * yc - xc * yb;
    if (!(area2 > 0) || !(area2 * area2 > 1e-20 * (xb * xb + yb * yb) * (xc * xc + yc * yc))) return false;
    if (!(area2 > kCoordEps * (std::abs(xb) + std::abs(xc) + std::abs(yb) + std::abs(yc)))) return false;
    const Eigen::Vector3d n_new = (p[1] - p[0]).cross(p[2] - p[0]), n_old = (q[1] - q[0]).cross(q[2] - q[0]);
    if (!(n_new.dot(n_old) > 0) || !(n_new.squaredNorm() > 1e-20 * (p[1] - p[0]).squaredNorm() * (p[2] - p[0]).squaredNorm()))
      return false;
  }
  return true;
}

// Shortest edge first, lazily: a bucket queue of edges by squared length (buckets 1/32 of an
// octave wide, so the order is exact to ~2% of a length); an entry whose edge changed since
// (stamp) or went away is skipped, and legality is tested only when an edge comes up.
// Collapses the removable end into the other (interior into boundary, never back).
void collapseShortestEdges(TriMesh& C, const Domain& d, std::vector<int>& loop_size, long target_faces) {
  struct Entry {
    int edge;
    unsigned stamp;
  };
  std::vector<unsigned> stamp(C.n_edges(), 0);
  auto len2 = [&](EdgeHandle e) {
    const auto h = C.halfedge_handle(e, 0);
    return (C.point(C.to_vertex_handle(h)) - C.point(C.from_vertex_handle(h))).sqrnorm();
  };
  double shortest = 1e300;
  for (auto e : C.edges())
    if (const double l = len2(e); l > 0) shortest = std::min(shortest, l);
  constexpr int kBuckets = 32 * 128;  // 128 octaves of squared length above the shortest
  auto bucketOf = [&](double l) {
    const double k = l > 0 ? std::floor(std::log2(l / shortest) * 32) : 0.0;
    return int(std::clamp(k, 0.0, double(kBuckets - 1)));
  };
  std::vector<std::vector<Entry>> buckets(kBuckets);
  for (auto e : C.edges()) buckets[size_t(bucketOf(len2(e)))].push_back({e.idx(), 0});
  int cursor = 0;
  long faces = long(C.n_faces());
  while (faces > target_faces) {
    while (cursor < kBuckets && buckets[size_t(cursor)].empty()) ++cursor;
    if (cursor == kBuckets) break;
    const Entry top = buckets[size_t(cursor)].back();
    buckets[size_t(cursor)].pop_back();
    const EdgeHandle e(top.edge);
    if (C.status(e).deleted() || top.stamp != stamp[size_t(e.idx())]) continue;
    HalfedgeHandle h = C.halfedge_handle(e, 0);
    if (!collapseOk(C, d, loop_size, h)) {
      h = C.halfedge_handle(e, 1);
      if (!collapseOk(C, d, loop_size, h)) continue;
    }
    const VertexHandle v0 = C.from_vertex_handle(h), v1 = C.to_vertex_handle(h);
    faces -= C.is_boundary(e) ? 1 : 2;
    if (const int l = d.loop[size_t(v0.idx())]; l >= 0) --loop_size[size_t(l)];
    C.collapse(h);
    for (auto g : C.ve_range(v1)) {
      const int b = bucketOf(len2(g));
      buckets[size_t(b)].push_back({g.idx(), ++stamp[size_t(g.idx())]});
      cursor = std::min(cursor, b);
    }
  }
}

// At most max_folded of the fine faces folded or degenerate in the domain, and none wider
// than kMaxSpan.
bool positivelyOriented(const TriMesh& M, const Domain& d, double max_folded) {
  long bad = 0, zero = 0;
  for (auto f : M.faces()) {
    int c[3], k = 0;
    for (auto v : M.fv_range(f)) c[k++] = v.idx();
    const double o = orient(d, c[0], c[1], c[2], d.x[size_t(c[0])]);
    const double xb = wrap(d.x[size_t(c[1])] - d.x[size_t(c[0])]), xc = wrap(d.x[size_t(c[2])] - d.x[size_t(c[0])]);
    if (std::abs(xb) > kMaxSpan || std::abs(xc) > kMaxSpan || std::abs(xb - xc) > kMaxSpan) return false;
    if (o < 0) ++bad;
    else if (!(o > 0)) ++zero;
  }
  return double(bad + zero) <= max_folded * double(M.n_faces());
}

// The coarse mesh's map: levels and roles per coarse loop from the fine loop it lies on, u
// per vertex, and per corner v with the cut offset chosen so that each face is compact in U.
void coarseMap(const SlitMap& S, const Domain& d, CoarseDomain& out) {
  const TriMesh& C = out.mesh;
  SlitMap& m = out.map;
  m.log_rho = S.log_rho;
  out.loops = boundaryLoops(C);
  m.role.resize(out.loops.size());
  m.level.resize(out.loops.size());
  for (size_t k = 0; k < out.loops.size(); ++k) {
    const int fine_loop = d.loop[size_t(out.fine_vertex[size_t(out.loops[k].vertices.front().idx())])];
    m.role[k] = S.role[size_t(fine_loop)];
    m.level[k] = S.level[size_t(fine_loop)];
    if (fine_loop == S.outer) m.outer = int(k);
    if (fine_loop == S.inner) m.inner = int(k);
  }
  m.u.resize(C.n_vertices());
  for (auto v : C.vertices()) m.u[size_t(v.idx())] = S.u[size_t(out.fine_vertex[size_t(v.idx())])];
  m.v.assign(C.n_halfedges(), 0.0);
  m.on_cut_high_side.assign(C.n_halfedges(), 0);
  for (auto f : C.faces()) {
    double hi = -1e300;
    for (auto h : C.fh_range(f)) hi = std::max(hi, d.x[size_t(out.fine_vertex[size_t(C.to_vertex_handle(h).idx())])]);
    for (auto h : C.fh_range(f)) {
      const double x = d.x[size_t(out.fine_vertex[size_t(C.to_vertex_handle(h).idx())])];
      const bool high = x < hi - M_PI;
      m.on_cut_high_side[size_t(h.idx())] = high ? 1 : 0;
      m.v[size_t(h.idx())] = x + (high ? kTwoPi : 0.0);
    }
  }
}

}  // namespace

bool coarsenDomain(const TriMesh& fine, const SlitMap& S, const std::vector<BoundaryLoop>& loops, long target_faces,
                   CoarseDomain& out, double max_folded) {
  const Domain d = domainOf(fine, S, loops);
  if (!positivelyOriented(fine, d, max_folded)) return false;
  out.mesh = fine;
  TriMesh& C = out.mesh;
  OpenMesh::VPropHandleT<int> fine_id;
  C.add_property(fine_id);
  for (auto v : C.vertices()) C.property(fine_id, v) = v.idx();
  std::vector<int> loop_size(loops.size());
  for (size_t k = 0; k < loops.size(); ++k) loop_size[k] = int(loops[k].vertices.size());
  collapseShortestEdges(C, d, loop_size, target_faces);
  C.garbage_collection();
  if (double(C.n_faces()) > 0.75 * double(fine.n_faces())) return false;
  out.fine_vertex.resize(C.n_vertices());
  for (auto v : C.vertices()) out.fine_vertex[size_t(v.idx())] = C.property(fine_id, v);
  C.remove_property(fine_id);
  coarseMap(S, d, out);
  return true;
}

namespace {

// Prolongation state: the coarse layout per coarse vertex (base U in periods, V), and per fine
// vertex its result, whether it is placed, and the coarse face to start its neighbours' walks.
struct Prolong {
  const TriMesh& fine;
  const CoarseDomain& C;
  const Domain& d;
  const std::vector<Eigen::Vector2d>& uv;
  std::vector<double>& U;
  std::vector<double>& V;
  std::vector<int> face;    // per fine vertex: coarse face it was placed in, -1: not placed
  std::vector<int> coarse;  // per fine vertex: its coarse vertex, -1: none
};

// Fine vertices that are coarse vertices: their coarse layout.
void placeCoarseVertices(Prolong& p) {
  const TriMesh& C = p.C.mesh;
  for (auto f : C.faces())
    for (auto h : C.fh_range(f)) {
      const int w = p.C.fine_vertex[size_t(C.to_vertex_handle(h).idx())];
      if (p.face[size_t(w)] >= 0) continue;
      p.U[size_t(w)] = p.uv[size_t(h.idx())].x() - (p.C.map.on_cut_high_side[size_t(h.idx())] ? 1 : 0);
      p.V[size_t(w)] = p.uv[size_t(h.idx())].y();
      p.face[size_t(w)] = f.idx();
    }
}

// Fine boundary vertices between two coarse ones a, b of their loop: along the chord by U.
void placeBoundaryVertices(Prolong& p, const std::vector<BoundaryLoop>& loops) {
  const auto& x = p.d.x;
  for (const auto& L : loops) {
    const size_t n = L.vertices.size();
    std::vector<size_t> kept;
    for (size_t i = 0; i < n; ++i)
      if (p.face[size_t(L.vertices[i].idx())] >= 0) kept.push_back(i);
    for (size_t j = 0; j < kept.size(); ++j) {
      const int a = L.vertices[kept[j]].idx(), b = L.vertices[kept[(j + 1) % kept.size()]].idx();
      const double span = wrap(x[size_t(b)] - x[size_t(a)]);
      // b's layout in a's period: its domain U next to a's is x_b + 2 pi k_b
      const double kb = std::round((x[size_t(a)] + span - x[size_t(b)]) / kTwoPi);
      const double ua = p.U[size_t(a)], ub = p.U[size_t(b)] + kb;
      // the coarse face on the chord's inner side: walks from these vertices start there
      auto h = p.C.mesh.find_halfedge(VertexHandle(p.coarse[size_t(a)]), VertexHandle(p.coarse[size_t(b)]));
      if (h.is_valid() && p.C.mesh.is_boundary(h)) h = p.C.mesh.opposite_halfedge_handle(h);
      const int chord_face = h.is_valid() ? p.C.mesh.face_handle(h).idx() : p.face[size_t(a)];
      for (size_t i = (kept[j] + 1) % n; i != kept[(j + 1) % kept.size()]; i = (i + 1) % n) {
        const int r = L.vertices[i].idx();
        const double dr = wrap(x[size_t(r)] - x[size_t(a)]);
        const double t = span != 0 ? std::clamp(dr / span, 0.0, 1.0) : 0.5;
        const double kr = std::round((x[size_t(a)] + dr - x[size_t(r)]) / kTwoPi);
        p.U[size_t(r)] = ua + t * (ub - ua) - kr;
        p.V[size_t(r)] = p.V[size_t(a)];
        p.face[size_t(r)] = chord_face;
      }
    }
  }
}

// Walks from coarse face f0 to the face holding fine vertex r's domain point and places r
// there (barycentric). A walk that would leave the domain (it started on the far side of a
// slit) clamps r into its last face and returns false.
bool locateAndPlace(Prolong& p, int r, int f0, int& found) {
  const TriMesh& C = p.C.mesh;
  const double qx = p.d.x[size_t(r)], qy = p.d.y[size_t(r)];
  int f = f0;
  bool inside = false;
  double b[3] = {1, 0, 0}, cu[3] = {0, 0, 0}, cv[3] = {0, 0, 0}, shift = 0;
  for (int step = 0; step < kMaxWalk; ++step) {
    HalfedgeHandle hs[3];
    double px[3], py[3];
    int k = 0;
    for (auto h : C.fh_range(FaceHandle(f))) {
      hs[k] = h;
      const bool high = p.C.map.on_cut_high_side[size_t(h.idx())];
      const int w = p.C.fine_vertex[size_t(C.to_vertex_handle(h).idx())];
      px[k] = p.d.x[size_t(w)] + (high ? kTwoPi : 0.0);
      py[k] = p.d.y[size_t(w)];
      cu[k] = p.uv[size_t(h.idx())].x();
      cv[k] = p.uv[size_t(h.idx())].y();
      ++k;
    }
    shift = std::round(((px[0] + px[1] + px[2]) / 3 - qx) / kTwoPi);
    const double x = qx + kTwoPi * shift;
    const double area = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3, l = (i + 2) % 3;
      b[i] = ((px[j] - x) * (py[l] - qy) - (px[l] - x) * (py[j] - qy)) / area;
    }
    const int worst = int(std::min_element(b, b + 3) - b);
    if (b[worst] >= -1e-12) {
      inside = true;
      break;
    }
    // hs[k] runs from corner k - 1 to corner k: the edge opposite corner i is hs[i + 2]
    const auto across = C.opposite_halfedge_handle(hs[(worst + 2) % 3]);
    if (C.is_boundary(across)) break;
    f = C.face_handle(across).idx();
  }
  double sum = 0;
  for (double& bi : b) bi = std::max(bi, 0.0), sum += bi;
  for (double& bi : b) bi /= sum;
  p.U[size_t(r)] = b[0] * cu[0] + b[1] * cu[1] + b[2] * cu[2] - shift;
  p.V[size_t(r)] = b[0] * cv[0] + b[1] * cv[1] + b[2] * cv[2];
  found = f;
  return inside;
}

// Places r from its neighbour w: the walk from w's face, else from every coarse face around
// w's coarse vertex or r's other placed neighbours (a slit end has faces on both sides).
int place(Prolong& p, int r, int w) {
  int f = -1;
  if (locateAndPlace(p, r, p.face[size_t(w)], f)) return f;
  std::vector<int> starts;
  if (p.coarse[size_t(w)] >= 0)
    for (auto g : p.C.mesh.vf_range(VertexHandle(p.coarse[size_t(w)]))) starts.push_back(g.idx());
  for (auto n : p.fine.vv_range(VertexHandle(r)))
    if (p.face[size_t(n.idx())] >= 0) starts.push_back(p.face[size_t(n.idx())]);
  for (int s : starts) {
    int g = -1;
    if (locateAndPlace(p, r, s, g)) return g;
  }
  locateAndPlace(p, r, p.face[size_t(w)], f);  // none inside: the clamped first walk
  return f;
}

}  // namespace

void prolongLayout(const TriMesh& fine, const SlitMap& S, const std::vector<BoundaryLoop>& loops,
                   const CoarseDomain& coarse, const std::vector<Eigen::Vector2d>& coarse_uv, std::vector<double>& U,
                   std::vector<double>& V) {
  const Domain d = domainOf(fine, S, loops);
  U.assign(fine.n_vertices(), 0.0);
  V.assign(fine.n_vertices(), 0.0);
  Prolong p{fine, coarse, d, coarse_uv, U, V, std::vector<int>(fine.n_vertices(), -1),
            std::vector<int>(fine.n_vertices(), -1)};
  for (size_t c = 0; c < coarse.fine_vertex.size(); ++c) p.coarse[size_t(coarse.fine_vertex[c])] = int(c);
  placeCoarseVertices(p);
  placeBoundaryVertices(p, loops);
  std::deque<int> queue;
  for (auto v : fine.vertices())
    if (p.face[size_t(v.idx())] >= 0) queue.push_back(v.idx());
  while (!queue.empty()) {
    const int w = queue.front();
    queue.pop_front();
    for (auto r : fine.vv_range(VertexHandle(w))) {
      if (p.face[size_t(r.idx())] >= 0) continue;
      p.face[size_t(r.idx())] = place(p, r.idx(), w);
      queue.push_back(r.idx());
    }
  }
}

}  // namespace slitmap
