// Mesh cleaning (see mesh_clean.h). Works on index arrays, because the input may be
// non-manifold, and builds the OpenMesh mesh only from the cleaned, manifold result.
#include "slitmap/repair/mesh_clean.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>

#include "slitmap/util/error.h"

namespace slitmap {
namespace {

struct UnionFind {
  std::vector<int> p;
  explicit UnionFind(size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int x) {
    while (p[x] != x) { p[x] = p[p[x]]; x = p[x]; }
    return x;
  }
  void unite(int a, int b) {
    a = find(a); b = find(b);
    if (a == b) return;
    if (a < b) p[b] = a; else p[a] = b;  // smallest index is the root: deterministic
  }
};

// Counting sort: the items 0..n-1 grouped by key(i) in [0, nkeys), in index order inside a
// group; start[k]..start[k+1] is group k. Linear, where a comparison sort of 60M half-edges
// took seconds (issue 11); callers sort the few items of each group themselves.
template <class Key>
void groupByKey(size_t n, size_t nkeys, Key key, std::vector<int>& start, std::vector<int>& items) {
  start.assign(nkeys + 1, 0);
  for (size_t i = 0; i < n; ++i) ++start[size_t(key(i)) + 1];
  for (size_t k = 0; k < nkeys; ++k) start[k + 1] += start[k];
  items.resize(n);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (size_t i = 0; i < n; ++i) items[size_t(fill[size_t(key(i))]++)] = int(i);
}

}  // namespace

std::vector<int> weldVertices(const std::vector<Eigen::Vector3d>& P, double eps) {
  const int n = int(P.size());
  std::vector<int> rep(n);
  if (eps <= 0) {
    // Sorted by value (positions copied beside their index), not through an index array:
    // the comparisons then read contiguous memory (2x faster at 10M vertices).
    struct Key {
      double x, y, z;
      int i;
    };
    std::vector<Key> keys(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) keys[size_t(i)] = {P[size_t(i)].x(), P[size_t(i)].y(), P[size_t(i)].z(), i};
    std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
      if (a.x != b.x) return a.x < b.x;
      if (a.y != b.y) return a.y < b.y;
      if (a.z != b.z) return a.z < b.z;
      return a.i < b.i;
    });
    auto same = [](const Key& a, const Key& b) { return a.x == b.x && a.y == b.y && a.z == b.z; };
    for (int i = 0; i < n;) {
      int j = i;
      while (j < n && same(keys[size_t(j)], keys[size_t(i)])) ++j;
      for (int k = i; k < j; ++k) rep[size_t(keys[size_t(k)].i)] = keys[size_t(i)].i;  // the smallest index
      i = j;
    }
    return rep;
  }
  // Tolerance weld: hash grid of cell eps, union within eps (transitively).
  UnionFind uf{size_t(n)};
  struct KeyHash {
    size_t operator()(const std::array<long long, 3>& k) const {
      return size_t(k[0] * 73856093LL ^ k[1] * 19349663LL ^ k[2] * 83492791LL);
    }
  };
  std::unordered_map<std::array<long long, 3>, std::vector<int>, KeyHash> grid;
  grid.reserve(size_t(n));
  auto key = [&](const Eigen::Vector3d& p) {
    return std::array<long long, 3>{(long long)std::floor(p.x() / eps), (long long)std::floor(p.y() / eps),
                                    (long long)std::floor(p.z() / eps)};
  };
  for (int i = 0; i < n; ++i) grid[key(P[i])].push_back(i);
  const double eps2 = eps * eps;
  for (int i = 0; i < n; ++i) {
    auto k = key(P[i]);
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy)
        for (long long dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({k[0] + dx, k[1] + dy, k[2] + dz});
          if (it == grid.end()) continue;
          for (int j : it->second)
            if (j > i && (P[i] - P[j]).squaredNorm() <= eps2) uf.unite(i, j);
        }
  }
  for (int i = 0; i < n; ++i) rep[i] = uf.find(i);
  return rep;
}


double boundingBoxDiagonal(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0;
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  return (hi - lo).norm();
}

CleanMesh cleanMesh(const SourceMesh& src, const CleanOptions& opt) {
  CleanMesh out;
  cleanMesh(src, opt, out);
  return out;
}

namespace {

// The steps of cleanMesh, in order; each reads what the steps before it produced.
// F: the faces (welded vertex indices), src_face: the source triangle of each,
// mate: the paired half-edge of half-edge 3f+k (edge F[f][k] -> F[f][k+1]) or -1,
// G: per corner, its fan (the vertex it becomes).

// 2a. Faces with a repeated vertex or zero area are dropped.
void dropDegenerateFaces(const SourceMesh& src, const std::vector<int>& rep, CleanReport& R,
                         std::vector<std::array<int, 3>>& F, std::vector<int>& src_face) {
  const std::vector<Eigen::Vector3d>& P = src.positions;
  const double diag = boundingBoxDiagonal(P);
  const double area_eps = 1e-12 * diag * diag;
  F.reserve(src.triangles.size());
  for (size_t f = 0; f < src.triangles.size(); ++f) {
    std::array<int, 3> t{rep[src.triangles[f][0]], rep[src.triangles[f][1]], rep[src.triangles[f][2]]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) { ++R.repeated_index_faces; continue; }
    const double area = 0.5 * (P[t[1]] - P[t[0]]).cross(P[t[2]] - P[t[0]]).norm();
    if (!(area > area_eps)) { ++R.zero_area_faces; continue; }
    F.push_back(t);
    src_face.push_back(int(f));
  }
}

// 2b. Faces with the same three vertices (in any order) are kept once, the first in file order.
void dropDuplicateFaces(CleanReport& R, std::vector<std::array<int, 3>>& F, std::vector<int>& src_face) {
  std::vector<std::array<int, 3>> keys(F.size());
  int nv = 0;
  for (size_t f = 0; f < F.size(); ++f) {
    keys[f] = F[f];
    std::sort(keys[f].begin(), keys[f].end());
    nv = std::max(nv, keys[f][2] + 1);
  }
  // Grouped by smallest vertex, then sorted by (key, file order) inside each group: the
  // first of equal keys is the one kept.
  std::vector<int> start, order;
  groupByKey(F.size(), size_t(nv), [&](size_t f) { return keys[f][0]; }, start, order);
  std::vector<char> keep(F.size(), 1);
  for (size_t g = 0; g + 1 < start.size(); ++g) {
    auto b = order.begin() + start[g], e = order.begin() + start[g + 1];
    if (e - b < 2) continue;
    std::sort(b, e, [&](int x, int y) { return keys[size_t(x)] != keys[size_t(y)] ? keys[size_t(x)] < keys[size_t(y)] : x < y; });
    for (auto it = b + 1; it != e; ++it)
      if (keys[size_t(*it)] == keys[size_t(*(it - 1))]) { keep[size_t(*it)] = 0; ++R.duplicate_faces; }
  }
  size_t w = 0;
  for (size_t f = 0; f < F.size(); ++f)
    if (keep[f]) { F[w] = F[f]; src_face[w] = src_face[f]; ++w; }
  F.resize(w);
  src_face.resize(w);
}

// 3. Pair faces across edges; on an edge of 3+ faces, opposite-oriented half-edges are paired
//    in face order and the rest detached.
std::vector<int> pairHalfEdges(const std::vector<std::array<int, 3>>& F, CleanReport& R) {
  const int nf = int(F.size());
  std::vector<int> mate(size_t(3 * nf), -1);
  // Half-edges grouped by their smaller vertex, each group sorted by (larger vertex, id):
  // the order of a sort by (edge key, id), in linear time.
  int nv = 0;
  for (const auto& t : F) nv = std::max({nv, t[0] + 1, t[1] + 1, t[2] + 1});
  auto lo = [&](size_t h) { return std::min(F[h / 3][h % 3], F[h / 3][(h + 1) % 3]); };
  auto hi = [&](size_t h) { return std::max(F[h / 3][h % 3], F[h / 3][(h + 1) % 3]); };
  std::vector<int> start, order;
  groupByKey(size_t(3 * nf), size_t(nv), lo, start, order);
  std::vector<std::pair<unsigned long long, int>> edges(static_cast<size_t>(3 * nf));
  for (size_t g = 0; g + 1 < start.size(); ++g) {
    for (int i = start[g]; i < start[g + 1]; ++i) {
      const size_t h = size_t(order[size_t(i)]);
      edges[size_t(i)] = {(static_cast<unsigned long long>(unsigned(lo(h))) << 32) | unsigned(hi(h)), int(h)};
    }
    std::sort(edges.begin() + start[g], edges.begin() + start[g + 1]);
  }
  order = std::vector<int>();
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    const size_t cnt = j - i;
    if (cnt == 2) {
      mate[edges[i].second] = edges[i + 1].second;
      mate[edges[i + 1].second] = edges[i].second;
    } else if (cnt > 2) {
      ++R.nonmanifold_edges;
      // Pair opposite-oriented half-edges in face order; detach the rest.
      std::vector<int> hs;
      for (size_t k = i; k < j; ++k) hs.push_back(edges[k].second);
      std::vector<char> used(hs.size(), 0);
      for (size_t a = 0; a < hs.size(); ++a) {
        if (used[a]) continue;
        const int fa = hs[a] / 3, ka = hs[a] % 3;
        for (size_t b = a + 1; b < hs.size(); ++b) {
          if (used[b]) continue;
          const int fb = hs[b] / 3, kb = hs[b] % 3;
          if (F[fa][ka] == F[fb][(kb + 1) % 3]) {
            used[a] = used[b] = 1;
            mate[hs[a]] = hs[b];
            mate[hs[b]] = hs[a];
            break;
          }
        }
      }
      for (size_t a = 0; a < hs.size(); ++a) R.detached_faces += used[a] ? 0 : 1;
    }
    i = j;
  }
  return mate;
}

// 4. Orient each edge-connected component consistently (BFS from its lowest face); a
//    non-orientable loop is cut where it closes. Mates are re-indexed for the flipped faces.
void orientComponents(std::vector<std::array<int, 3>>& F, std::vector<int>& mate, CleanReport& R) {
  const int nf = int(F.size());
  std::vector<char> flipped(size_t(nf), 0), seen(size_t(nf), 0);
  auto vert = [&](int h) {  // source vertex of half-edge h in the current orientation
    const int f = h / 3, k = h % 3;
    return flipped[f] ? F[f][(k + 1) % 3] : F[f][k];
  };
  for (int s = 0; s < nf; ++s) {
    if (seen[s]) continue;
    std::vector<int> queue{s};
    seen[s] = 1;
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const int f = queue[qi];
      for (int k = 0; k < 3; ++k) {
        const int h = 3 * f + k, m = mate[h];
        if (m < 0) continue;
        const int g = m / 3;
        const bool consistent_now = vert(h) != vert(m);  // opposite directions
        if (!seen[g]) {
          seen[g] = 1;
          if (!consistent_now) flipped[g] = 1;
          queue.push_back(g);
        } else if (!consistent_now) {
          // Non-orientable loop closes here: cut the pairing.
          mate[h] = mate[m] = -1;
          ++R.orientation_conflicts;
        }
      }
    }
  }
  for (int f = 0; f < nf; ++f)
    if (flipped[f]) {
      ++R.reoriented_faces;
      std::swap(F[f][1], F[f][2]);
    }
  // Re-index mates after flipping: corner k of a flipped face moved. Rebuild from vertices.
  // Half-edge (f,k) was F[f][k]->F[f][k+1]; after swapping corners 1 and 2 the same edge is
  // the half-edge whose endpoints match. Map old k to new k per flipped face.
  {
    // old edge k=0: (v0,v1) -> new edge (v0,v2')... compute by endpoint lookup.
    std::vector<int> newid(static_cast<size_t>(3 * nf));
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        if (!flipped[f]) { newid[size_t(3 * f + k)] = 3 * f + k; continue; }
        // old edge k joined old corners k and k+1; old corners (0,1,2) are new (0,2,1).
        static const int oldToNewCorner[3] = {0, 2, 1};
        const int a = oldToNewCorner[k], b = oldToNewCorner[(k + 1) % 3];
        // new half-edge joining new corners a,b (either direction) is the one starting at
        // min-cyclic: edge j joins j and j+1.
        int j = ((a + 1) % 3 == b) ? a : b;
        newid[size_t(3 * f + k)] = 3 * f + j;
      }
    std::vector<int> m2(size_t(3 * nf), -1);
    for (int h = 0; h < 3 * nf; ++h)
      if (mate[h] >= 0) m2[size_t(newid[h])] = newid[size_t(mate[h])];
    mate.swap(m2);
  }

}

// 5. Split non-manifold vertices: corners (3f+k at F[f][k]) joined across paired edges
//    form the fans; each fan becomes its own vertex. Where fans joined through different
//    pairs at one edge (an edge of 4+ faces whose sheets touch around a vertex), an edge of
//    the result would still carry more than two faces: cut the extra pairs and repeat.
std::vector<std::array<int, 3>> splitNonManifoldVertices(const std::vector<std::array<int, 3>>& F, int nv_in,
                                                         const std::string& path, std::vector<int>& mate,
                                                         CleanReport& R) {
  const int nf = int(F.size());
  std::vector<std::array<int, 3>> G(F.size());  // corner -> fan id (its union-find root)
  UnionFind fan{size_t(3 * nf)};
  for (int pass = 0;; ++pass) {
    fan = UnionFind{size_t(3 * nf)};
    for (int h = 0; h < 3 * nf; ++h) {
      const int m = mate[size_t(h)];
      if (m < h) continue;
      const int f = h / 3, k = h % 3, g = m / 3, l = m % 3;
      // h: F[f][k] -> F[f][k+1]; m: F[g][l] -> F[g][l+1] with F[g][l] == F[f][k+1].
      fan.unite(3 * f + k, 3 * g + (l + 1) % 3);
      fan.unite(3 * f + (k + 1) % 3, 3 * g + l);
    }
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) G[size_t(f)][size_t(k)] = fan.find(3 * f + k);
    // With no edge of 3+ faces and one fan per vertex, the result is manifold as it is.
    if (R.nonmanifold_edges == 0) {
      std::vector<int> first_fan(size_t(nv_in), -1);
      bool single = true;
      for (int c = 0; c < 3 * nf && single; ++c) {
        int& ff = first_fan[size_t(F[size_t(c / 3)][size_t(c % 3)])];
        const int root = G[size_t(c / 3)][size_t(c % 3)];
        if (ff < 0) ff = root;
        else single = ff == root;
      }
      if (single) break;
    }
    std::vector<std::pair<unsigned long long, int>> edges(static_cast<size_t>(3 * nf));
    for (int f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const unsigned a = unsigned(G[size_t(f)][size_t(k)]), b = unsigned(G[size_t(f)][size_t((k + 1) % 3)]);
        edges[size_t(3 * f + k)] = {(static_cast<unsigned long long>(std::min(a, b)) << 32) | std::max(a, b), 3 * f + k};
      }
    std::sort(edges.begin(), edges.end());
    bool changed = false;
    for (size_t i = 0; i < edges.size();) {
      size_t j = i;
      while (j < edges.size() && edges[j].first == edges[i].first) ++j;
      if (j - i > 2 || (j - i == 2 && mate[size_t(edges[i].second)] != edges[i + 1].second)) {
        // Keep the first pair of this edge, detach the others.
        int kept = -1;
        for (size_t k = i; k < j; ++k) {
          const int h = edges[k].second, m = mate[size_t(h)];
          if (m < 0) continue;
          if (kept < 0 && m != kept) { kept = h; continue; }
          if (m == kept) continue;
          mate[size_t(h)] = -1;
          mate[size_t(m)] = -1;
          ++R.detached_faces;
          changed = true;
        }
        if (!changed && j - i > 2) {
          // Unpaired faces that share this edge through merged fans: separate them all.
          for (size_t k = i; k < j; ++k) {
            const int h = edges[k].second, m = mate[size_t(h)];
            if (m >= 0) { mate[size_t(h)] = -1; mate[size_t(m)] = -1; changed = true; }
          }
        }
      }
      i = j;
    }
    if (!changed) break;
    if (pass > 64) throw InternalError(fileMessage(path, "could not separate non-manifold edges"));
  }
  // Count vertices split once (a vertex with 3 fans counts once).
  {
    std::vector<int> fans(size_t(nv_in), 0);
    for (int c = 0; c < 3 * nf; ++c)
      if (fan.find(c) == c) ++fans[size_t(F[c / 3][c % 3])];
    R.nonmanifold_vertices = 0;
    for (int v = 0; v < nv_in; ++v) R.nonmanifold_vertices += fans[size_t(v)] > 1 ? 1 : 0;
  }

  return G;
}

// 6. Components over paired edges, ordered by decreasing face count (stable); the report
//    gets their sizes and areas. Fills comp and returns the root face of each, in that order.
std::vector<int> orderComponents(const SourceMesh& src, const std::vector<std::array<int, 3>>& F, const std::vector<int>& mate,
                                 const std::vector<std::array<int, 3>>& G, CleanReport& R, UnionFind& comp) {
  const int nf = int(F.size());
  for (int h = 0; h < 3 * nf; ++h)
    if (mate[h] > h) comp.unite(h / 3, mate[h] / 3);
  std::vector<int> comp_faces(size_t(nf), 0);
  for (int f = 0; f < nf; ++f) ++comp_faces[size_t(comp.find(f))];
  std::vector<int> roots;
  for (int f = 0; f < nf; ++f)
    if (comp.find(f) == f) roots.push_back(f);
  std::stable_sort(roots.begin(), roots.end(), [&](int a, int b) { return comp_faces[a] > comp_faces[b]; });
  std::vector<int> root_rank(size_t(nf), -1);
  for (size_t r = 0; r < roots.size(); ++r) root_rank[size_t(roots[r])] = int(r);
  R.components.assign(roots.size(), {});
  std::vector<int> stamp(size_t(3 * nf), -1);
  const auto& P = src.positions;
  for (int f = 0; f < nf; ++f) {
    const int r = root_rank[size_t(comp.find(f))];
    ComponentInfo& C = R.components[size_t(r)];
    ++C.faces;
    const auto& t = F[size_t(f)];
    C.area += 0.5 * (P[size_t(t[1])] - P[size_t(t[0])]).cross(P[size_t(t[2])] - P[size_t(t[0])]).norm();
    for (int k = 0; k < 3; ++k) {
      const int c = G[size_t(f)][size_t(k)];
      if (stamp[size_t(c)] != r) { stamp[size_t(c)] = r; ++C.vertices; }
    }
  }
  return roots;
}

// 7. Unreferenced vertices (in the whole cleaned mesh, before choosing a component).
long countUnreferencedVertices(const std::vector<std::array<int, 3>>& F, const std::vector<int>& rep, int nv_in) {
  long count = 0;
  std::vector<char> used(size_t(nv_in), 0);
  for (const auto& t : F) used[size_t(t[0])] = used[size_t(t[1])] = used[size_t(t[2])] = 1;
  for (int v = 0; v < nv_in; ++v)
    if (!used[size_t(v)] && rep[size_t(v)] == v) ++count;
  return count;
}

// 8. The OpenMesh mesh of the chosen component (vertices in first-use order), with the
//    source colours and corner UVs carried over.
void buildChosenComponent(const SourceMesh& src, const std::vector<int>& rep, const std::vector<std::array<int, 3>>& F,
                          const std::vector<int>& src_face, const std::vector<std::array<int, 3>>& G,
                          UnionFind& comp, int chosen_root, CleanReport& R, CleanMesh& out) {
  const int nf = int(F.size());
  const std::vector<Eigen::Vector3d>& P = src.positions;
  const bool has_uv = !src.corner_uv.empty();
  const bool has_color = !src.vertex_colors.empty();
  FaceSoup soup;
  std::vector<int> new_index(size_t(3 * nf), -1);
  for (int f = 0; f < nf; ++f) {
    if (comp.find(f) != chosen_root) { ++R.dropped_faces_other_components; continue; }
    std::array<int, 3> t;
    for (int k = 0; k < 3; ++k) {
      const int c = G[size_t(f)][size_t(k)];
      if (new_index[size_t(c)] < 0) {
        const int sv = F[size_t(f)][size_t(k)];
        new_index[size_t(c)] = int(soup.points.size());
        soup.points.push_back(P[size_t(sv)]);
        soup.point_origin.push_back(sv);
        if (has_color) soup.colors.push_back(src.vertex_colors[size_t(sv)]);
      }
      t[size_t(k)] = new_index[size_t(c)];
    }
    soup.faces.push_back(t);
    soup.face_origin.push_back(src_face[size_t(f)]);
    if (has_uv) {
      // Corner k of the cleaned face is the source corner with the same (welded) vertex.
      const auto& st = src.triangles[size_t(src_face[size_t(f)])];
      const auto& uv = src.corner_uv[size_t(src_face[size_t(f)])];
      std::array<Eigen::Vector2f, 3> c;
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j)
          if (rep[size_t(st[size_t(j)])] == F[size_t(f)][size_t(k)]) c[size_t(k)] = uv[size_t(j)];
      soup.corner_uv.push_back(c);
    }
  }
  buildFromSoup(soup, out.mesh);
}

}  // namespace

namespace {

// Steps 1-7, shared by one part and every part: the faces, their pairing and fans, the
// components (roots in decreasing size).
struct CleanSteps {
  std::vector<int> rep;
  std::vector<std::array<int, 3>> F, G;
  std::vector<int> src_face, mate, roots;
  UnionFind comp{0};
};

void cleanSteps(const SourceMesh& src, const CleanOptions& opt, CleanReport& R, CleanSteps& S) {
  R.input_vertices = long(src.positions.size());
  R.input_faces = src.polygons_read;
  R.polygons_triangulated = src.polygons_triangulated;
  const int nv_in = int(src.positions.size());
  // 1. Weld.
  S.rep = weldVertices(src.positions, opt.weld_eps);
  for (size_t i = 0; i < S.rep.size(); ++i)
    if (S.rep[i] != int(i)) ++R.welded_vertices;
  // 2. Faces: repeated index, zero area, duplicates.
  dropDegenerateFaces(src, S.rep, R, S.F, S.src_face);
  dropDuplicateFaces(R, S.F, S.src_face);
  if (S.F.empty())
    throw InputError(fileMessage(src.path, "every face is degenerate (zero area or repeated vertices); nothing to map"));
  // 3.-5. Pairing, orientation, non-manifold vertices.
  S.mate = pairHalfEdges(S.F, R);
  orientComponents(S.F, S.mate, R);
  S.G = splitNonManifoldVertices(S.F, nv_in, src.path, S.mate, R);
  // 6.-7. Components, unreferenced vertices.
  S.comp = UnionFind{S.F.size()};
  S.roots = orderComponents(src, S.F, S.mate, S.G, R, S.comp);
  R.unreferenced_vertices = countUnreferencedVertices(S.F, S.rep, nv_in);
}

// 8. The mesh of component k.
void buildPart(const SourceMesh& src, CleanSteps& S, int k, CleanMesh& out) {
  out.source_path = src.path;
  out.materials = src.materials;
  out.face_material = src.face_material;
  out.report.chosen_component = k;
  out.report.dropped_faces_other_components = 0;
  buildChosenComponent(src, S.rep, S.F, S.src_face, S.G, S.comp, S.roots[size_t(k)], out.report, out);
  out.has_uv = !src.corner_uv.empty();
  out.has_color = !src.vertex_colors.empty();
}

}  // namespace

void cleanMesh(const SourceMesh& src, const CleanOptions& opt, CleanMesh& out) {
  out.report = CleanReport();
  CleanSteps S;
  cleanSteps(src, opt, out.report, S);
  const int chosen = opt.component < 0 ? 0 : opt.component;
  if (chosen >= int(S.roots.size()))
    throw InputError(fileMessage(src.path, "--component " + std::to_string(opt.component) + " is out of range (mesh has " +
                                               std::to_string(S.roots.size()) + " components)"));
  buildPart(src, S, chosen, out);
  out.position_rep = std::move(S.rep);
}

bool isPart(const CleanReport& R, size_t k, const PartRule& rule) {
  if (rule.keep_fragments) return true;
  if (R.total_area < 0) {  // totals once (a scan can have 1e5 fragments)
    double area = 0;
    long faces = 0;
    for (const auto& c : R.components) area += c.area, faces += c.faces;
    R.total_area = area;
    R.total_faces = faces;
  }
  const double area = R.total_area, faces = double(R.total_faces);
  const ComponentInfo& c = R.components[k];
  if (c.faces < rule.min_faces) return false;
  return c.area >= rule.min_share * area || double(c.faces) >= rule.min_share * faces;
}

std::vector<CleanMesh> cleanMeshParts(const SourceMesh& src, const CleanOptions& opt, const PartRule& rule) {
  CleanReport R;
  CleanSteps S;
  cleanSteps(src, opt, R, S);
  std::vector<CleanMesh> parts;
  for (size_t k = 0; k < S.roots.size(); ++k) {
    if (k > 0 && !isPart(R, k, rule)) continue;  // the largest is always a part
    parts.emplace_back();
    parts.back().report = R;
    buildPart(src, S, int(k), parts.back());
  }
  for (auto& p : parts) p.position_rep = S.rep;
  return parts;
}

}  // namespace slitmap
