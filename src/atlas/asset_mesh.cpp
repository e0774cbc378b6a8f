#include "slitmap/atlas/asset_mesh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>

#include "slitmap/atlas/input_faces.h"
#include "slitmap/util/error.h"

namespace slitmap {

namespace {

using Key = std::tuple<double, double, double, double, double, double>;

Key edgeKey(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return {a.x(), a.y(), a.z(), b.x(), b.y(), b.z()}; }

// Corner arrays of a soup face: (uv, uv_exact) per corner in the soup's corner order.
struct CornerUV {
  std::array<Eigen::Vector2d, 3> uv, exact;
};

// The corners of every face of M in toSoup's order (fh_range).
std::vector<CornerUV> cornerUVs(const TriMesh& M, const AtlasLayout& L) {
  std::vector<CornerUV> out(M.n_faces());
  for (auto f : M.faces()) {
    int k = 0;
    for (auto h : M.fh_range(f)) {
      out[size_t(f.idx())].uv[size_t(k)] = L.uv[size_t(h.idx())];
      out[size_t(f.idx())].exact[size_t(k)] = L.uv_exact[size_t(h.idx())];
      ++k;
    }
  }
  return out;
}

// The fans of the poles appended to the soup (one new point per pole), with their corners.
void appendFans(const TriMesh& M, const AtlasLayout& L, const std::vector<Pole>& poles, FaceSoup& soup,
                std::vector<CornerUV>& corners, AssetMesh& A) {
  const bool uv = !soup.corner_uv.empty(), color = !soup.colors.empty(), origin = !soup.point_origin.empty();
  for (const auto& pole : poles) {
    if (pole.fan.empty()) continue;
    // The loop's boundary half-edges by their end points.
    std::map<Key, HalfedgeHandle> ring;
    for (auto h : M.halfedges())
      if (M.is_boundary(h))
        ring.emplace(edgeKey(toEigen(M.point(M.from_vertex_handle(h))), toEigen(M.point(M.to_vertex_handle(h)))), h);
    const PoleBand* band = nullptr;
    for (const auto& b : L.pole_bands)
      if (b.loop == pole.loop) band = &b;
    const int p = int(soup.points.size());
    soup.points.push_back(pole.position);
    if (color) soup.colors.push_back(pole.color);
    if (origin) soup.point_origin.push_back(pole.vertex_origin);
    for (const auto& pf : pole.fan) {
      const auto it = ring.find(edgeKey(pf.ring_position[0], pf.ring_position[1]));
      if (it == ring.end()) { ++A.unrestored_faces; continue; }
      const HalfedgeHandle h = it->second;             // a -> b, no face: the fan face's own edge
      const HalfedgeHandle across = M.opposite_halfedge_handle(h);  // b -> a in the face across
      const HalfedgeHandle at_a = across, at_b = M.prev_halfedge_handle(across);
      soup.faces.push_back({p, M.from_vertex_handle(h).idx(), M.to_vertex_handle(h).idx()});
      if (uv) soup.corner_uv.push_back(pf.source_uv);
      if (origin) soup.face_origin.push_back(pf.origin);
      CornerUV c;
      for (int k = 0; k < 2; ++k) {
        const std::vector<Eigen::Vector2d>& src = k == 0 ? L.uv : L.uv_exact;
        std::array<Eigen::Vector2d, 3>& dst = k == 0 ? c.uv : c.exact;
        dst[1] = src[size_t(at_a.idx())];
        dst[2] = src[size_t(at_b.idx())];
        dst[0] = 0.5 * (dst[1] + dst[2]);  // on a slit (no band): flat on the ring edge
        if (band) dst[0].y() = band->v_pole;
      }
      corners.push_back(c);
      ++A.restored_faces;
    }
  }
}

// A split input face whose halves stay keeps its split vertices; a face that would merge
// while one of its split vertices is kept stays split too (to a fixpoint), so no merged
// face's edge skips a vertex its neighbour uses.
template <class MadeVertices>
void settleMerges(const std::vector<InputFace>& split, MadeVertices&& madeVertices, std::vector<char>& merge,
                  std::vector<char>& kept) {
  for (bool changed = true; changed;) {
    changed = false;
    for (size_t g = 0; g < split.size(); ++g) {
      if (merge[g]) {
        bool blocked = false;
        madeVertices(split[g], [&](int v) { blocked = blocked || kept[size_t(v)]; });
        if (!blocked) continue;
        merge[g] = 0;
        changed = true;
      }
      madeVertices(split[g], [&](int v) {
        if (!kept[size_t(v)]) kept[size_t(v)] = 1, changed = true;
      });
    }
  }
}

// The prepared mesh's faces, the halves of a split input face merged back into it where they
// tile it exactly in the layout (unsplitLayout put their split vertices on its edges): the
// same texels, the same bake.
void mergeSplitFaces(const TriMesh& M, const AtlasLayout& L, FaceSoup& soup, std::vector<CornerUV>& corners, AssetMesh& A) {
  const FaceSoup prepared = toSoup(M);
  const bool uv = M.has_halfedge_texcoords2D();
  soup.points = prepared.points;
  soup.colors = prepared.colors;
  soup.point_origin = prepared.point_origin;
  const std::vector<CornerUV> face_corners = cornerUVs(M, L);
  auto area = [](const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& d) {
    return (b.x() - a.x()) * (d.y() - a.y()) - (b.y() - a.y()) * (d.x() - a.x());
  };
  // The split input faces and whether each merges (its halves tile it exactly), settled so
  // that no merged face leaves a crack against a neighbour that keeps its halves.
  const std::vector<InputFace> split = splitInputFaces(M, L.uv);
  std::vector<char> merge(split.size(), 0), kept(M.n_vertices(), 0), in_group(M.n_faces(), 0);
  std::vector<CornerUV> merged(split.size());
  OriginProperties o;
  findOrigins(M, o);
  auto madeVertices = [&](const InputFace& F, auto&& fn) {
    for (int f : F.faces)
      for (auto v : M.fv_range(FaceHandle(f)))
        if (M.property(o.vertex, v) < 0) fn(v.idx());
  };
  for (size_t g = 0; g < split.size(); ++g) {
    const InputFace& F = split[g];
    for (int f : F.faces) in_group[size_t(f)] = 1;
    if (!F.whole) continue;
    CornerUV& c = merged[g];
    for (size_t k = 0; k < 3; ++k) {
      c.uv[k] = L.uv[size_t(F.corner[k].idx())] + Eigen::Vector2d(F.u_shift[k], 0);
      c.exact[k] = L.uv_exact[size_t(F.corner[k].idx())] + Eigen::Vector2d(F.u_shift[k], 0);
    }
    const double whole = area(c.exact[0], c.exact[1], c.exact[2]);
    double halves = 0;
    for (int f : F.faces) {
      const auto& q = face_corners[size_t(f)].exact;
      halves += std::abs(area(q[0], q[1], q[2]));
    }
    merge[g] = whole > 0 && area(c.uv[0], c.uv[1], c.uv[2]) > 0 && std::abs(halves - whole) <= 1e-9 * whole;
  }
  settleMerges(split, madeVertices, merge, kept);
  auto keepFace = [&](int f) {
    soup.faces.push_back(prepared.faces[size_t(f)]);
    if (uv) soup.corner_uv.push_back(prepared.corner_uv[size_t(f)]);
    if (!prepared.face_origin.empty()) soup.face_origin.push_back(prepared.face_origin[size_t(f)]);
    corners.push_back(face_corners[size_t(f)]);
  };
  for (auto f : M.faces())
    if (!in_group[size_t(f.idx())]) keepFace(f.idx());
  for (size_t g = 0; g < split.size(); ++g) {
    const InputFace& F = split[g];
    if (!merge[g]) {
      for (int f : F.faces) keepFace(f);
      continue;
    }
    std::array<int, 3> t;
    std::array<Eigen::Vector2f, 3> st;
    for (size_t k = 0; k < 3; ++k) {
      t[k] = M.to_vertex_handle(F.corner[k]).idx();
      if (uv) {
        const auto& tc = M.texcoord2D(F.corner[k]);
        st[k] = Eigen::Vector2f(tc[0], tc[1]);
      }
    }
    soup.faces.push_back(t);
    if (uv) soup.corner_uv.push_back(st);
    if (!prepared.face_origin.empty()) soup.face_origin.push_back(F.origin);
    corners.push_back(merged[g]);
    A.merged_faces += long(F.faces.size()) - 1;
  }
}

// The soup in the input's face order (by source triangle, stable: kept halves of a face side
// by side), without the vertices no face uses any more (merged split vertices); order[f] is
// the soup face of sorted face f.
FaceSoup inInputOrder(const FaceSoup& soup, std::vector<int>& order) {
  order.resize(soup.faces.size());
  std::iota(order.begin(), order.end(), 0);
  if (!soup.face_origin.empty())
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return soup.face_origin[size_t(a)] < soup.face_origin[size_t(b)]; });
  std::vector<int> new_index(soup.points.size(), -1);
  for (const auto& t : soup.faces)
    for (int v : t) new_index[size_t(v)] = 0;
  FaceSoup sorted;
  for (size_t v = 0; v < soup.points.size(); ++v) {
    if (new_index[v] < 0) continue;
    new_index[v] = int(sorted.points.size());
    sorted.points.push_back(soup.points[v]);
    if (!soup.colors.empty()) sorted.colors.push_back(soup.colors[v]);
    if (!soup.point_origin.empty()) sorted.point_origin.push_back(soup.point_origin[v]);
  }
  sorted.faces.reserve(order.size());
  for (int f : order) {
    const auto& t = soup.faces[size_t(f)];
    sorted.faces.push_back({new_index[size_t(t[0])], new_index[size_t(t[1])], new_index[size_t(t[2])]});
  }
  if (!soup.corner_uv.empty())
    for (int f : order) sorted.corner_uv.push_back(soup.corner_uv[size_t(f)]);
  if (!soup.face_origin.empty())
    for (int f : order) sorted.face_origin.push_back(soup.face_origin[size_t(f)]);
  return sorted;
}

}  // namespace

AssetMesh buildAssetMesh(const TriMesh& M, const AtlasLayout& L, const std::vector<Pole>& poles) {
  AssetMesh A;
  FaceSoup soup;
  std::vector<CornerUV> corners;
  mergeSplitFaces(M, L, soup, corners, A);
  appendFans(M, L, poles, soup, corners, A);
  std::vector<int> order;
  FaceSoup sorted = inInputOrder(soup, order);
  buildFromSoup(sorted, A.mesh);

  // The layout on the asset's half-edges (add_face keeps the soup's face order).
  A.layout.kind = L.kind;
  A.layout.width = L.width;
  A.layout.height = L.height;
  A.layout.slit_gap_px = L.slit_gap_px;
  A.layout.slit_gap_px_min = L.slit_gap_px_min;
  A.layout.texel_density = L.texel_density;
  A.layout.even = L.even;
  A.layout.fallback = L.fallback;
  A.layout.pole_bands = L.pole_bands;
  A.layout.unsplit = L.unsplit;
  A.layout.uv.assign(A.mesh.n_halfedges(), Eigen::Vector2d::Zero());
  A.layout.uv_exact.assign(A.mesh.n_halfedges(), Eigen::Vector2d::Zero());
  for (auto f : A.mesh.faces()) {
    const auto& face = sorted.faces[size_t(f.idx())];
    const CornerUV& c = corners[size_t(order[size_t(f.idx())])];
    for (auto h : A.mesh.fh_range(f)) {
      const int v = A.mesh.to_vertex_handle(h).idx();
      const size_t k = face[0] == v ? 0 : face[1] == v ? 1 : 2;
      A.layout.uv[size_t(h.idx())] = c.uv[k];
      A.layout.uv_exact[size_t(h.idx())] = c.exact[k];
    }
  }
  A.layout.stretch = measureUvStretch(A.mesh, A.layout.uv, A.layout.width, A.layout.height);
  A.face_map = sorted.face_origin.empty() ? std::vector<int>(A.mesh.n_faces(), -1) : std::move(sorted.face_origin);
  A.vertex_map = sorted.point_origin.empty() ? std::vector<int>(A.mesh.n_vertices(), -1) : std::move(sorted.point_origin);
  return A;
}

InputFaceUV inputFaceUV(const AssetMesh& A, const std::vector<std::array<int, 3>>& T, const std::vector<int>& rep, double period,
                        int axis) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  InputFaceUV R;
  R.uv.assign(T.size(), {Eigen::Vector2d(nan, nan), Eigen::Vector2d(nan, nan), Eigen::Vector2d(nan, nan)});
  R.mapped.assign(T.size(), 0);
  std::vector<char> found(3 * T.size(), 0), whole(T.size(), 0);
  auto repOf = [&](int p) { return p >= 0 && size_t(p) < rep.size() ? rep[size_t(p)] : p; };
  // A vertex's UV (any of its corners) for triangles without a face of their own.
  std::vector<Eigen::Vector2d> vertex_uv(rep.size(), Eigen::Vector2d(nan, nan));
  const TriMesh& M = A.mesh;
  for (auto f : M.faces()) {
    const int t = A.face_map[size_t(f.idx())];
    int matched = 0;
    for (auto h : M.fh_range(f)) {
      const int o = A.vertex_map[size_t(M.to_vertex_handle(h).idx())];
      if (o < 0) continue;
      const Eigen::Vector2d& uv = A.layout.uv[size_t(h.idx())];
      if (size_t(o) < vertex_uv.size() && std::isnan(vertex_uv[size_t(o)].x())) vertex_uv[size_t(o)] = uv;
      if (t < 0 || size_t(t) >= T.size()) continue;
      for (int k = 0; k < 3; ++k)
        if (!found[3 * size_t(t) + size_t(k)] && repOf(T[size_t(t)][size_t(k)]) == o) {
          R.uv[size_t(t)][size_t(k)] = uv;
          found[3 * size_t(t) + size_t(k)] = 1;
          ++matched;
          break;
        }
    }
    if (t >= 0 && size_t(t) < T.size() && matched == 3) whole[size_t(t)] = 1;  // one face holds all three corners
  }
  for (size_t t = 0; t < T.size(); ++t) {
    bool all = true;
    for (int k = 0; k < 3; ++k) {
      if (found[3 * t + size_t(k)]) continue;
      const int o = repOf(T[t][size_t(k)]);
      if (o >= 0 && size_t(o) < vertex_uv.size() && !std::isnan(vertex_uv[size_t(o)].x())) R.uv[t][size_t(k)] = vertex_uv[size_t(o)];
      else all = false;
    }
    if (!all) {
      R.uv[t] = {Eigen::Vector2d(nan, nan), Eigen::Vector2d(nan, nan), Eigen::Vector2d(nan, nan)};
      ++R.unmapped;
      continue;
    }
    R.mapped[t] = 1;
    if (whole[t]) continue;
    // Pieced together: the corners within half a period of the first one.
    if (period > 0)
      for (int k = 1; k < 3; ++k)
        R.uv[t][size_t(k)][axis] -= period * std::round((R.uv[t][size_t(k)][axis] - R.uv[t][0][axis]) / period);
  }
  return R;
}

}  // namespace slitmap
