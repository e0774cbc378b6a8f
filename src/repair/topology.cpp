// Topology analysis and edits (see topology.h).
//
// Handle loops: tree-cotree (Eppstein 2003; Erickson & Whittlesey 2005). A shortest-path
// tree T of the interior vertices, a spanning tree C of the dual graph whose nodes are the
// faces plus one node per boundary loop (the loop "capped"), built from edges not in T; the
// 2g edges in neither close the homology generators of the capped surface. Each is
// non-separating, so cutting along one lowers the genus by one and adds two boundary loops.
// The shortest generator is cut, then the trees are rebuilt, g times.
#include "slitmap/repair/topology.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <sstream>

#include "slitmap/util/error.h"

namespace slitmap {

namespace {

HalfedgeHandle ccwRotated(const TriMesh& M, HalfedgeHandle h) { return M.opposite_halfedge_handle(M.prev_halfedge_handle(h)); }

double edgeLength(const TriMesh& M, HalfedgeHandle h) {
  return (M.point(M.to_vertex_handle(h)) - M.point(M.from_vertex_handle(h))).norm();
}

std::string formatPoint(const Eigen::Vector3d& p) {
  std::ostringstream ss;
  ss.precision(6);
  ss << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return ss.str();
}

// Position k of halfedge h within its face's corner order (as in toSoup).
int cornerIndex(const TriMesh& M, HalfedgeHandle h) {
  int k = 0;
  for (auto hh : M.fh_range(M.face_handle(h))) {
    if (hh == h) return k;
    ++k;
  }
  return -1;
}

// Dijkstra distances from the sources, expanding only through `expand` vertices.
void dijkstra(const TriMesh& M, const std::vector<VertexHandle>& sources, const std::vector<char>& expand,
              std::vector<double>& dist, std::vector<int>& parent) {
  const size_t n = M.n_vertices();
  dist.assign(n, std::numeric_limits<double>::infinity());
  parent.assign(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  for (auto s : sources) { dist[size_t(s.idx())] = 0; pq.push({0.0, s.idx()}); }
  while (!pq.empty()) {
    auto [d, v] = pq.top();
    pq.pop();
    if (d > dist[size_t(v)]) continue;
    if (!expand.empty() && !expand[size_t(v)] && d > 0) continue;
    for (auto h : M.voh_range(VertexHandle(v))) {
      const int w = h.to().idx();
      const double nd = d + edgeLength(M, h);
      if (nd < dist[size_t(w)] || (nd == dist[size_t(w)] && v < parent[size_t(w)])) {
        if (nd < dist[size_t(w)]) pq.push({nd, w});
        dist[size_t(w)] = nd;
        parent[size_t(w)] = v;
      }
    }
  }
}

// The shortest non-separating cycle among the tree-cotree generators, closed
// (front == back), through interior vertices only; empty if none.
std::vector<VertexHandle> findHandleLoop(const TriMesh& M) {
  const size_t nv = M.n_vertices();
  std::vector<char> interior(nv, 0);
  VertexHandle root;
  for (auto v : M.vertices())
    if (!M.is_boundary(v)) { interior[size_t(v.idx())] = 1; if (!root.is_valid()) root = v; }
  if (!root.is_valid()) return {};
  std::vector<double> dist;
  std::vector<int> parent;
  dijkstra(M, {root}, interior, dist, parent);
  std::vector<char> in_tree(M.n_edges(), 0);
  for (auto v : M.vertices())
    if (parent[size_t(v.idx())] >= 0) {
      auto h = M.find_halfedge(VertexHandle(parent[size_t(v.idx())]), v);
      in_tree[size_t(M.edge_handle(h).idx())] = 1;
    }
  // Dual graph: faces 0..F-1, loop nodes F.. (one per boundary loop).
  const int nf = int(M.n_faces());
  std::vector<int> loop_of_he(M.n_halfedges(), -1);
  int nloops = 0;
  for (auto h : M.halfedges()) {
    if (!M.is_boundary(h) || loop_of_he[size_t(h.idx())] >= 0) continue;
    auto g = h;
    do { loop_of_he[size_t(g.idx())] = nloops; g = M.next_halfedge_handle(g); } while (g != h);
    ++nloops;
  }
  auto node = [&](HalfedgeHandle h) { return M.is_boundary(h) ? nf + loop_of_he[size_t(h.idx())] : M.face_handle(h).idx(); };
  std::vector<char> seen(size_t(nf + nloops), 0), in_cotree(M.n_edges(), 0);
  std::vector<std::vector<HalfedgeHandle>> loop_hes(static_cast<size_t>(nloops));
  for (auto h : M.halfedges())
    if (M.is_boundary(h)) loop_hes[size_t(loop_of_he[size_t(h.idx())])].push_back(M.opposite_halfedge_handle(h));
  std::queue<int> q;
  q.push(0);
  seen[0] = 1;
  while (!q.empty()) {
    const int a = q.front();
    q.pop();
    std::vector<HalfedgeHandle> hs;  // half-edges whose node is a, leading to the neighbour
    if (a < nf) for (auto h : M.fh_range(FaceHandle(a))) hs.push_back(h);
    else for (auto h : loop_hes[size_t(a - nf)]) hs.push_back(M.opposite_halfedge_handle(h));
    for (auto h : hs) {
      const int e = M.edge_handle(h).idx();
      if (in_tree[size_t(e)]) continue;
      const int b = node(M.opposite_halfedge_handle(h));
      if (seen[size_t(b)]) continue;
      seen[size_t(b)] = 1;
      in_cotree[size_t(e)] = 1;
      q.push(b);
    }
  }
  std::vector<VertexHandle> best;
  double best_len = std::numeric_limits<double>::infinity();
  for (auto e : M.edges()) {
    if (in_tree[size_t(e.idx())] || in_cotree[size_t(e.idx())]) continue;
    auto h = M.halfedge_handle(e, 0);
    const VertexHandle a = M.from_vertex_handle(h), b = M.to_vertex_handle(h);
    if (!interior[size_t(a.idx())] || !interior[size_t(b.idx())]) continue;
    if (!std::isfinite(dist[size_t(a.idx())]) || !std::isfinite(dist[size_t(b.idx())])) continue;
    // Paths to the root; the lowest common ancestor closes the cycle.
    std::vector<int> pa, pb;
    for (int v = a.idx(); v >= 0; v = parent[size_t(v)]) pa.push_back(v);
    for (int v = b.idx(); v >= 0; v = parent[size_t(v)]) pb.push_back(v);
    while (pa.size() > 1 && pb.size() > 1 && pa[pa.size() - 2] == pb[pb.size() - 2]) { pa.pop_back(); pb.pop_back(); }
    const int lca = pa.back();
    const double len = dist[size_t(a.idx())] + dist[size_t(b.idx())] - 2 * dist[size_t(lca)] + edgeLength(M, h);
    if (len < best_len && pa.size() + pb.size() >= 4) {
      best_len = len;
      best.clear();
      for (int v : pa) best.push_back(VertexHandle(v));          // a .. lca
      for (size_t i = pb.size() - 1; i-- > 0;) best.push_back(VertexHandle(pb[i]));  // .. b
      best.push_back(a);                                          // close with edge b-a
    }
  }
  return best;
}

// Duplicates the vertices of the path for the faces on its right: the cut. Every vertex but
// the last is doubled: for a closed cycle (last == first) that is all of them; for an open
// path from a boundary vertex to an interior tip (a seam) the tip stays single, and the loop
// the path starts on then runs along both sides of it.
void cutAlongPath(TriMesh& M, const std::vector<VertexHandle>& cycle) {
  auto right = cornersRightOfPath(M, cycle);
  FaceSoup soup = toSoup(M);
  for (size_t i = 0; i + 1 < cycle.size(); ++i) {
    const int copy = int(soup.points.size());
    soup.points.push_back(soup.points[size_t(cycle[i].idx())]);
    if (!soup.colors.empty()) soup.colors.push_back(soup.colors[size_t(cycle[i].idx())]);
    if (!soup.point_origin.empty()) soup.point_origin.push_back(soup.point_origin[size_t(cycle[i].idx())]);
    for (auto h : right[i]) soup.faces[size_t(M.face_handle(h).idx())][size_t(cornerIndex(M, h))] = copy;
  }
  buildFromSoup(soup, M);
}

// Edges considered by the Delaunay repair: those touching a boundary vertex.
bool touchesBoundary(const TriMesh& M, VertexHandle a, VertexHandle b) { return M.is_boundary(a) || M.is_boundary(b); }

// An interior vertex with no boundary neighbour; with chord_free also no edge between two
// of its neighbours that are not next to each other around it (then no face outside the fan
// has all three corners on the loop the puncture leaves, which would lie flat on it in the
// domain). The searches ask for chord-free vertices first and take any only if none is.
bool puncturable(const TriMesh& M, VertexHandle v, bool chord_free = true) {
  if (M.is_boundary(v)) return false;
  for (auto w : M.vv_range(v))
    if (M.is_boundary(w)) return false;
  if (M.valence(v) < 3) return false;
  if (!chord_free) return true;
  for (auto w : M.vv_range(v)) {
    int shared = 0;  // neighbours of v next to w: 2 when the link has no chord at w
    for (auto x : M.vv_range(w))
      if (x != v && M.find_halfedge(x, v).is_valid()) ++shared;
    if (shared != 2) return false;
  }
  return true;
}

// Removes v's one-ring fan and records it (a Pole without its loop, which findPoles sets)
// so the outputs can put the fan back.
Eigen::Vector3d punctureVertex(TriMesh& M, VertexHandle v, TopologyResult& R) {
  Pole pole;
  pole.position = toEigen(M.point(v));
  OriginProperties o;
  const bool origins = findOrigins(M, o);
  auto originOf = [&](VertexHandle w) { return origins ? M.property(o.vertex, w) : -1; };
  pole.vertex_origin = originOf(v);
  if (M.has_vertex_colors()) {
    const auto& c = M.color(v);
    pole.color = Eigen::Vector4f(c[0], c[1], c[2], c[3]);
  }
  const bool uv = M.has_halfedge_texcoords2D();
  for (auto h : M.voh_range(v)) {  // h: pole -> b; the fan face is (pole, b, c)
    if (M.is_boundary(h)) continue;
    PoleFace pf;
    const HalfedgeHandle hb = h, hc = M.next_halfedge_handle(h), hp = M.next_halfedge_handle(hc);
    pf.origin = origins ? M.property(o.face, M.face_handle(h)) : -1;
    pf.ring_position = {toEigen(M.point(M.to_vertex_handle(hb))), toEigen(M.point(M.to_vertex_handle(hc)))};
    if (uv)
      for (int k = 0; k < 3; ++k) {
        const auto& t = M.texcoord2D(k == 0 ? hp : k == 1 ? hb : hc);
        pf.source_uv[size_t(k)] = Eigen::Vector2f(t[0], t[1]);
      }
    pole.fan.push_back(pf);
  }
  R.poles.push_back(std::move(pole));
  M.delete_vertex(v, false);
  M.garbage_collection();
  return R.poles.back().position;
}

// Splits every interior edge whose endpoints lie on the same boundary loop.
long splitSameLoopEdges(TriMesh& M, std::vector<SplitVertex>& record) {
  std::vector<int> loop_id(M.n_vertices(), -1);
  auto loops = boundaryLoops(M);
  for (size_t l = 0; l < loops.size(); ++l)
    for (auto v : loops[l].vertices) loop_id[size_t(v.idx())] = int(l);
  std::vector<std::pair<int, int>> todo;
  for (auto e : M.edges()) {
    if (M.is_boundary(e)) continue;
    auto h = M.halfedge_handle(e, 0);
    const int a = M.from_vertex_handle(h).idx(), b = M.to_vertex_handle(h).idx();
    if (loop_id[size_t(a)] >= 0 && loop_id[size_t(a)] == loop_id[size_t(b)]) todo.emplace_back(a, b);
  }
  return splitEdges(M, todo, &record);
}

}  // namespace

long splitEdges(TriMesh& M, std::vector<std::pair<int, int>> edges, std::vector<SplitVertex>* record) {
  // In place with OpenMesh's 2-to-4 split; corner UVs are copied from the parent faces and
  // interpolated at the new vertex, side by side (an edge on a UV seam keeps both sides).
  const bool uv = M.has_halfedge_texcoords2D(), color = M.has_vertex_colors();
  OriginProperties o;
  const bool origins = findOrigins(M, o);
  long total = 0;
  for (const auto& [a, b] : edges) {
    const VertexHandle va(a), vb(b);
    const HalfedgeHandle h = M.find_halfedge(va, vb);
    if (!h.is_valid()) continue;  // no longer an edge
    struct Side { VertexHandle apex; TriMesh::TexCoord2D ta, tb, tc; int origin = -1; bool valid = false; };
    Side side[2];
    int k = 0;
    for (auto hh : {h, M.opposite_halfedge_handle(h)}) {
      Side& sd = side[k++];
      if (M.is_boundary(hh)) continue;
      sd.valid = true;
      sd.apex = M.to_vertex_handle(M.next_halfedge_handle(hh));
      if (origins) sd.origin = M.property(o.face, M.face_handle(hh));
      if (uv)
        for (auto c : M.fh_range(M.face_handle(hh))) {
          const VertexHandle v = M.to_vertex_handle(c);
          (v == va ? sd.ta : v == vb ? sd.tb : sd.tc) = M.texcoord2D(c);
        }
    }
    const VertexHandle vm = M.add_vertex(0.5 * (M.point(va) + M.point(vb)));
    if (color) M.set_color(vm, 0.5f * (M.color(va) + M.color(vb)));
    M.split(M.edge_handle(h), vm);
    if (record) record->push_back({vm.idx(), a, b});
    if (origins) M.property(o.vertex, vm) = -1;
    if (uv || origins)
      for (auto f : M.vf_range(vm)) {
        const Side* sd = nullptr;
        for (auto v : M.fv_range(f))
          for (const Side& cand : side)
            if (cand.valid && v == cand.apex) sd = &cand;
        if (!sd) continue;
        if (origins) M.property(o.face, f) = sd->origin;  // both halves of a face are that face
        if (!uv) continue;
        for (auto c : M.fh_range(f)) {
          const VertexHandle v = M.to_vertex_handle(c);
          M.set_texcoord2D(c, v == vm ? TriMesh::TexCoord2D(0.5f * (sd->ta + sd->tb)) : v == va ? sd->ta : v == vb ? sd->tb : sd->tc);
        }
      }
    ++total;
  }
  return total;
}

std::vector<BoundaryLoop> boundaryLoops(const TriMesh& M) {
  std::vector<BoundaryLoop> loops;
  std::vector<char> seen(M.n_halfedges(), 0);
  for (auto h : M.halfedges()) {
    if (!M.is_boundary(h) || seen[size_t(h.idx())]) continue;
    BoundaryLoop L;
    auto g = h;
    do {
      seen[size_t(g.idx())] = 1;
      L.vertices.push_back(M.from_vertex_handle(g));
      g = M.prev_halfedge_handle(g);
    } while (g != h);
    auto mn = std::min_element(L.vertices.begin(), L.vertices.end(), [](VertexHandle a, VertexHandle b) { return a.idx() < b.idx(); });
    std::rotate(L.vertices.begin(), mn, L.vertices.end());
    const size_t n = L.vertices.size();
    for (size_t i = 0; i < n; ++i) {
      const Eigen::Vector3d a = toEigen(M.point(L.vertices[i])), b = toEigen(M.point(L.vertices[(i + 1) % n]));
      const double len = (b - a).norm();
      L.length += len;
      L.centroid += 0.5 * len * (a + b);
    }
    if (L.length > 0) L.centroid /= L.length;
    loops.push_back(std::move(L));
  }
  std::sort(loops.begin(), loops.end(), [](const BoundaryLoop& a, const BoundaryLoop& b) {
    if (a.length != b.length) return a.length > b.length;
    return a.vertices.front().idx() < b.vertices.front().idx();
  });
  return loops;
}

int eulerCharacteristic(const TriMesh& M) { return int(M.n_vertices()) - int(M.n_edges()) + int(M.n_faces()); }

int genus(const TriMesh& M) {
  const int b = int(boundaryLoops(M).size());
  return (2 - eulerCharacteristic(M) - b) / 2;
}

Eigen::Vector3d farthestFromBoundary(const TriMesh& M) {
  std::vector<VertexHandle> sources;
  for (auto v : M.vertices())
    if (M.is_boundary(v)) sources.push_back(v);
  if (sources.empty()) throw InternalError("farthestFromBoundary: the mesh has no boundary");
  std::vector<double> dist;
  std::vector<int> par;
  dijkstra(M, sources, {}, dist, par);
  int best = -1;
  for (int v = 0; v < int(dist.size()); ++v)
    if (std::isfinite(dist[size_t(v)]) && (best < 0 || dist[size_t(v)] > dist[size_t(best)])) best = v;
  return toEigen(M.point(VertexHandle(best)));
}

std::vector<std::vector<HalfedgeHandle>> cornersRightOfPath(const TriMesh& M, const std::vector<VertexHandle>& path) {
  const bool closed = path.size() > 2 && path.front() == path.back();
  const size_t n = closed ? path.size() - 1 : path.size();
  std::vector<std::vector<HalfedgeHandle>> out(n);
  for (size_t i = 0; i < n; ++i) {
    const VertexHandle v = path[i];
    const bool has_prev = closed || i > 0, has_next = closed || i + 1 < n;
    const VertexHandle prev = has_prev ? path[(i + n - 1) % n] : VertexHandle();
    const VertexHandle next = has_next ? path[(i + 1) % n] : VertexHandle();
    HalfedgeHandle boundary_out = M.halfedge_handle(v);  // OpenMesh: the outgoing boundary half-edge
    HalfedgeHandle start = has_prev ? M.find_halfedge(v, prev) : ccwRotated(M, boundary_out);
    HalfedgeHandle stop = has_next ? M.find_halfedge(v, next) : boundary_out;
    if (!start.is_valid() || !stop.is_valid()) throw InternalError("path is not an edge path of the mesh");
    HalfedgeHandle h = start;
    size_t guard = 0;
    while (h != stop) {
      if (M.is_boundary(h)) throw InternalError("path side sweep reached a boundary");
      out[i].push_back(M.prev_halfedge_handle(h));  // corner of face(h) at v
      h = ccwRotated(M, h);
      if (++guard > 100000) throw InternalError("path side sweep does not terminate");
    }
  }
  return out;
}

std::vector<VertexHandle> shortestPath(const TriMesh& M, const std::vector<VertexHandle>& sources,
                                       const std::vector<char>& is_target, const std::vector<char>& passable) {
  const size_t n = M.n_vertices();
  std::vector<double> dist(n, std::numeric_limits<double>::infinity());
  std::vector<int> parent(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  std::vector<char> is_source(n, 0);
  for (auto s : sources) { dist[size_t(s.idx())] = 0; is_source[size_t(s.idx())] = 1; pq.push({0.0, s.idx()}); }
  while (!pq.empty()) {
    auto [d, v] = pq.top();
    pq.pop();
    if (d > dist[size_t(v)]) continue;
    if (is_target[size_t(v)]) {
      std::vector<VertexHandle> path;
      for (int w = v; w >= 0; w = parent[size_t(w)]) path.push_back(VertexHandle(w));
      std::reverse(path.begin(), path.end());
      return path;
    }
    if (!is_source[size_t(v)] && !passable[size_t(v)]) continue;
    for (auto h : M.voh_range(VertexHandle(v))) {
      const int w = h.to().idx();
      if (is_source[size_t(w)]) continue;
      if (!passable[size_t(w)] && !is_target[size_t(w)]) continue;
      const double nd = d + edgeLength(M, h);
      if (nd < dist[size_t(w)]) {
        dist[size_t(w)] = nd;
        parent[size_t(w)] = v;
        pq.push({nd, w});
      }
    }
  }
  return {};
}

namespace {

// The steps of prepareTopology, in order, each recording its edits in R.modifications.

// 1. Handle cuts: cut along a non-separating loop until the genus is 0.
void cutHandles(TriMesh& M, const std::string& file, TopologyResult& R) {
  for (int g = R.genus_in; g > 0; --g) {
    auto cycle = findHandleLoop(M);
    if (cycle.empty())
      throw InputError(fileMessage(file, "genus " + std::to_string(R.genus_in) +
                                             " surface: no interior handle loop found to cut along"));
    Modification mod;
    mod.kind = "handle_cut";
    mod.position = toEigen(M.point(cycle.front()));
    double len = 0;
    for (size_t i = 0; i + 1 < cycle.size(); ++i)
      len += (M.point(cycle[i + 1]) - M.point(cycle[i])).norm();
    std::ostringstream ss;
    ss << "cut along a non-separating handle loop of " << cycle.size() - 1 << " edges (length " << len
       << ") through " << formatPoint(mod.position) << ": genus " << g << " -> " << g - 1 << ", two new boundary loops";
    mod.detail = ss.str();
    cutAlongPath(M, cycle);
    const int gnew = genus(M);
    if (gnew != g - 1) throw InternalError(fileMessage(file, "handle cut did not reduce the genus"));
    R.modifications.push_back(mod);
  }

}

// 2a. The user's punctures (--puncture): the puncturable vertex nearest to each point.
void punctureAtUserPoints(TriMesh& M, const TopologyOptions& opt, const std::string& file, TopologyResult& R) {
  for (const auto& target : opt.punctures) {
    VertexHandle best;
    for (bool strict : {true, false}) {
      double bd = std::numeric_limits<double>::infinity();
      for (auto v : M.vertices()) {
        if (!puncturable(M, v, strict)) continue;
        const double d = (toEigen(M.point(v)) - target).squaredNorm();
        if (d < bd) { bd = d; best = v; }
      }
      if (best.is_valid()) break;
    }
    if (!best.is_valid()) throw InputError(fileMessage(file, "no interior vertex can be punctured near " + formatPoint(target)));
    Modification mod;
    mod.kind = "puncture";
    mod.position = punctureVertex(M, best, R);
    mod.detail = "punctured the one-ring of the vertex nearest to " + formatPoint(target) + " at " + formatPoint(mod.position);
    R.modifications.push_back(mod);
  }
}

// 2d. --outer far: the two ends of a double sweep (a longest geodesic, approximately) are
//     punctured whatever holes the surface has; their loops become gamma_0 and gamma_1 and
//     every hole of the input a slit. On a surface with many small holes (plane_holes: 27
//     windows) the two longest loops can be two windows side by side, and the rectangle
//     between them crushes the rest; a closed surface is punctured the same way (igea).
void punctureFarPair(TriMesh& M, const std::string& file, TopologyResult& R) {
  auto farthest = [&](VertexHandle from) {
    std::vector<double> dist;
    std::vector<int> par;
    dijkstra(M, {from}, {}, dist, par);
    VertexHandle best;
    for (bool strict : {true, false}) {
      double bd = -1;
      for (auto v : M.vertices())
        if (std::isfinite(dist[size_t(v.idx())]) && dist[size_t(v.idx())] > bd && puncturable(M, v, strict))
          bd = dist[size_t(v.idx())], best = v;
      if (best.is_valid()) break;
    }
    return best;
  };
  const VertexHandle a = farthest(VertexHandle(0));
  if (!a.is_valid()) throw InputError(fileMessage(file, "--outer far: no interior vertex away from the boundary to puncture"));
  const VertexHandle b = farthest(a);
  if (!b.is_valid() || b == a) throw InputError(fileMessage(file, "--outer far: no second vertex to puncture"));
  const Eigen::Vector3d pb = toEigen(M.point(b));
  for (int k = 0; k < 2; ++k) {
    VertexHandle v = a;
    if (k == 1) {  // indices moved with the first puncture: the vertex at b's position
      double bd = std::numeric_limits<double>::infinity();
      for (auto w : M.vertices())
        if (const double d = (toEigen(M.point(w)) - pb).squaredNorm(); d < bd && puncturable(M, w, false)) bd = d, v = w;
      if (!v.is_valid()) throw InputError(fileMessage(file, "--outer far: no second vertex to puncture"));
    }
    Modification mod;
    mod.kind = "puncture";
    mod.position = punctureVertex(M, v, R);
    mod.detail = std::string("--outer far: punctured the one-ring of a vertex at ") + (k == 0 ? "one" : "the other") +
                 " end of a longest geodesic, " + formatPoint(mod.position) + (k == 0 ? " (gamma_0)" : " (gamma_1)");
    R.modifications.push_back(mod);
    R.far_poles.push_back(mod.position);
  }
}

// 2c. Seam cuts (after the punctures, so every surface has a boundary): from the interior
//     vertex nearest to each point, the shortest edge path through interior vertices to
//     the boundary is cut open. The loop it reaches runs along both sides of the cut, so it
//     stays one loop (a slit or gamma_0/gamma_1 of the map); the atlas layout can then open
//     a crushed limb along the cut instead of squeezing it inside its attaching circle.
void cutAtUserPoints(TriMesh& M, const TopologyOptions& opt, const std::string& file, TopologyResult& R) {
  for (const auto& target : opt.cuts) {
    std::vector<char> passable(M.n_vertices(), 0), is_target(M.n_vertices(), 0);
    for (auto v : M.vertices()) (M.is_boundary(v) ? is_target : passable)[size_t(v.idx())] = 1;
    VertexHandle best;
    double bd = std::numeric_limits<double>::infinity();
    for (auto v : M.vertices()) {
      if (M.is_boundary(v) || M.valence(v) < 3) continue;
      const double d = (toEigen(M.point(v)) - target).squaredNorm();
      if (d < bd) { bd = d; best = v; }
    }
    if (!best.is_valid()) throw InputError(fileMessage(file, "no interior vertex to cut from near " + formatPoint(target)));
    std::vector<VertexHandle> path = shortestPath(M, {best}, is_target, passable);
    if (path.size() < 2) throw InputError(fileMessage(file, "no path to the boundary to cut along from " + formatPoint(target)));
    if (path.front() == best) std::reverse(path.begin(), path.end());
    double len = 0;
    for (size_t i = 0; i + 1 < path.size(); ++i) len += (M.point(path[i + 1]) - M.point(path[i])).norm();
    Modification mod;
    mod.kind = "seam_cut";
    mod.position = toEigen(M.point(best));
    std::ostringstream ss;
    ss << "cut a seam of " << path.size() - 1 << " edges (length " << len << ") from " << formatPoint(mod.position)
       << " to the boundary";
    mod.detail = ss.str();
    cutAlongPath(M, path);
    R.modifications.push_back(mod);
  }
}

// 2b. Automatic punctures up to two boundary loops: a disk at the vertex farthest from its
//     boundary along the surface, a closed surface at the two ends of a double sweep.
void punctureUpToTwoLoops(TriMesh& M, const std::string& file, TopologyResult& R) {
  for (int guard = 0; guard < 2; ++guard) {
    const auto loops = boundaryLoops(M);
    if (loops.size() >= 2) break;
    std::vector<VertexHandle> sources;
    std::string why;
    if (loops.size() == 1) {
      sources = loops[0].vertices;
      why = "disk: punctured the vertex farthest from the boundary along the surface";
    } else {
      // Closed: double sweep from vertex 0 for a far-apart pair; this is the first.
      std::vector<double> d0;
      std::vector<int> par;
      dijkstra(M, {VertexHandle(0)}, {}, d0, par);
      sources = {VertexHandle(int(std::max_element(d0.begin(), d0.end()) - d0.begin()))};
      why = "closed surface: punctured a vertex far from the other puncture";
    }
    std::vector<double> dist;
    std::vector<int> par;
    dijkstra(M, sources, {}, dist, par);
    VertexHandle best;
    for (bool strict : {true, false}) {
      double bd = -1;
      for (auto v : M.vertices())
        if (std::isfinite(dist[size_t(v.idx())]) && dist[size_t(v.idx())] > bd && puncturable(M, v, strict)) {
          bd = dist[size_t(v.idx())];
          best = v;
        }
      if (best.is_valid()) break;
    }
    if (loops.empty() && best.is_valid()) {
      // First puncture of a closed surface: the far end of the double sweep.
      Modification mod;
      mod.kind = "puncture";
      VertexHandle a = sources[0];
      if (!puncturable(M, a)) a = best;
      mod.position = punctureVertex(M, a, R);
      mod.detail = "closed surface: punctured the one-ring of a vertex at one end of a longest geodesic, " + formatPoint(mod.position);
      R.modifications.push_back(mod);
      continue;
    }
    if (!best.is_valid()) throw InputError(fileMessage(file, "mesh too small to puncture (no interior vertex away from the boundary)"));
    Modification mod;
    mod.kind = "puncture";
    mod.position = punctureVertex(M, best, R);
    mod.detail = why + ", " + formatPoint(mod.position);
    R.modifications.push_back(mod);
  }
}

// 3. Interior edges whose endpoints lie on one boundary loop (ears, bridges, chords) are split.
void splitSameLoopChords(TriMesh& M, TopologyResult& R) {
  R.edges_split = splitSameLoopEdges(M, R.splits);
  if (R.edges_split > 0) {
    Modification mod;
    mod.kind = "edge_split";
    mod.count = R.edges_split;
    mod.detail = "split " + std::to_string(R.edges_split) +
                 " interior edges whose endpoints lie on one boundary loop (ears, bridges, chords)";
    R.modifications.push_back(mod);
  }
}

// 4. Non-Delaunay edges (cot alpha + cot beta < 0) break the discrete maximum principle:
//    at a boundary they make the flux of u negative at a vertex, and the boundary image
//    folds back. Split such edges at their midpoints (splitting halves the large opposite
//    angles) for a few rounds.
void splitNonDelaunayNearBoundary(TriMesh& M, TopologyResult& R) {
  long delaunay_splits = 0;
  for (int round = 0; round < 6; ++round) {
    std::vector<std::pair<int, int>> bad;
    for (auto e : M.edges()) {
      if (M.is_boundary(e)) continue;
      auto h0 = M.halfedge_handle(e, 0), h1 = M.halfedge_handle(e, 1);
      const auto a = M.from_vertex_handle(h0), b = M.to_vertex_handle(h0);
      if (!touchesBoundary(M, a, b)) continue;
      double w = 0;
      for (auto h : {h0, h1}) {
        const auto& p = M.point(M.from_vertex_handle(h));
        const auto& q = M.point(M.to_vertex_handle(h));
        const auto& c = M.point(M.to_vertex_handle(M.next_halfedge_handle(h)));
        const double cr = ((p - c) % (q - c)).norm();
        if (cr > 0) w += ((p - c) | (q - c)) / cr;
      }
      if (w < 0) bad.emplace_back(a.idx(), b.idx());
    }
    if (bad.empty()) break;
    delaunay_splits += splitEdges(M, bad, &R.splits);
  }
  if (delaunay_splits > 0) {
    Modification mod;
    mod.kind = "delaunay_split";
    mod.count = delaunay_splits;
    mod.detail = "split " + std::to_string(delaunay_splits) +
                 " non-Delaunay edges near the boundary (negative cotan weight) so the boundary image stays monotone";
    R.modifications.push_back(mod);
  }
}

// 5. Each puncture's loop is the link of the removed vertex: the loop that holds its fan's
//    ring (a seam cut may have joined it to more), or without a fan the loop whose farthest
//    vertex is nearest to the removed position.
void findPoles(const TriMesh& M, TopologyResult& R) {
  for (auto& pole : R.poles) {
    if (!pole.fan.empty()) {
      const Eigen::Vector3d& ring = pole.fan.front().ring_position[0];
      for (size_t l = 0; l < R.loops.size() && pole.loop < 0; ++l)
        for (auto v : R.loops[l].vertices)
          if (toEigen(M.point(v)) == ring) { pole.loop = int(l); break; }
      if (pole.loop >= 0) continue;
    }
    double best = std::numeric_limits<double>::infinity();
    for (size_t l = 0; l < R.loops.size(); ++l) {
      double far = 0;
      for (auto v : R.loops[l].vertices) far = std::max(far, (toEigen(M.point(v)) - pole.position).norm());
      if (far < best) { best = far; pole.loop = int(l); }
    }
  }
  R.poles.erase(std::remove_if(R.poles.begin(), R.poles.end(), [](const Pole& p) { return p.loop < 0; }), R.poles.end());
}

}  // namespace

TopologyResult prepareTopology(TriMesh& M, const TopologyOptions& opt, const std::string& file) {
  TopologyResult R;
  R.boundaries_in = int(boundaryLoops(M).size());
  R.genus_in = (2 - eulerCharacteristic(M) - R.boundaries_in) / 2;
  if (R.genus_in < 0) throw InternalError(fileMessage(file, "negative genus after cleaning"));
  cutHandles(M, file, R);                                  // 1.
  punctureAtUserPoints(M, opt, file, R);                   // 2.
  if (opt.far_poles) punctureFarPair(M, file, R);
  punctureUpToTwoLoops(M, file, R);
  cutAtUserPoints(M, opt, file, R);
  if (boundaryLoops(M).size() < 2) throw InputError(fileMessage(file, "could not bring the mesh to two boundary loops"));
  splitSameLoopChords(M, R);                               // 3.
  splitNonDelaunayNearBoundary(M, R);                      // 4.
  R.loops = boundaryLoops(M);
  findPoles(M, R);                                         // 5.
  for (const auto& pos : R.far_poles)
    for (const auto& pole : R.poles)
      if ((pole.position - pos).norm() == 0) R.far_loops.push_back(pole.loop);
  if (opt.far_poles && (R.far_loops.size() != 2 || R.far_loops[0] == R.far_loops[1]))
    throw InputError(fileMessage(file, "--outer far: the two punctures did not leave two loops of their own"));
  return R;
}

}  // namespace slitmap
