#include "slitmap/util/mesh.h"

#include "slitmap/util/error.h"

namespace slitmap {

namespace {
const char* const kOrigin = "slitmap:origin";
}

OriginProperties requireOrigins(TriMesh& M) {
  OriginProperties o;
  if (!M.get_property_handle(o.face, kOrigin)) {
    M.add_property(o.face, kOrigin);
    for (auto f : M.faces()) M.property(o.face, f) = -1;
  }
  if (!M.get_property_handle(o.vertex, kOrigin)) {
    M.add_property(o.vertex, kOrigin);
    for (auto v : M.vertices()) M.property(o.vertex, v) = -1;
  }
  return o;
}

bool findOrigins(const TriMesh& M, OriginProperties& o) {
  return M.get_property_handle(o.face, kOrigin) && M.get_property_handle(o.vertex, kOrigin);
}

FaceSoup toSoup(const TriMesh& M) {
  FaceSoup s;
  OriginProperties o;
  if (findOrigins(M, o)) {
    s.point_origin.reserve(M.n_vertices());
    for (auto v : M.vertices()) s.point_origin.push_back(M.property(o.vertex, v));
    s.face_origin.reserve(M.n_faces());
    for (auto f : M.faces()) s.face_origin.push_back(M.property(o.face, f));
  }
  s.points.reserve(M.n_vertices());
  for (auto v : M.vertices()) s.points.push_back(toEigen(M.point(v)));
  if (M.has_vertex_colors())
    for (auto v : M.vertices()) {
      const auto& c = M.color(v);
      s.colors.emplace_back(c[0], c[1], c[2], c[3]);
    }
  s.faces.reserve(M.n_faces());
  const bool uv = M.has_halfedge_texcoords2D();
  for (auto f : M.faces()) {
    std::array<int, 3> t;
    std::array<Eigen::Vector2f, 3> c;
    int k = 0;
    for (auto h : M.fh_range(f)) {
      t[size_t(k)] = h.to().idx();
      if (uv) {
        const auto& tc = M.texcoord2D(h);
        c[size_t(k)] = Eigen::Vector2f(tc[0], tc[1]);
      }
      ++k;
    }
    s.faces.push_back(t);
    if (uv) s.corner_uv.push_back(c);
  }
  return s;
}

void buildFromSoup(const FaceSoup& s, TriMesh& M) {
  M.clear();
  M.garbage_collection();
  const bool uv = !s.corner_uv.empty();
  const bool col = !s.colors.empty();
  const bool origin = !s.face_origin.empty() && !s.point_origin.empty();
  OriginProperties o;
  if (origin) o = requireOrigins(M);
  else if (findOrigins(M, o)) {  // a soup without origins: the mesh's old ones no longer apply
    M.remove_property(o.face);
    M.remove_property(o.vertex);
  }
  if (uv) M.request_halfedge_texcoords2D();
  if (col) M.request_vertex_colors();
  // Edges: 3F/2 plus half the boundary edges; F/16 covers the boundary of scans (a
  // reallocation of the edge array at 20M faces copied 1 GB and doubled it at the peak).
  M.reserve(s.points.size(), s.faces.size() * 3 / 2 + s.faces.size() / 16 + 16, s.faces.size());
  for (size_t i = 0; i < s.points.size(); ++i) {
    auto vh = M.add_vertex(TriMesh::Point(s.points[i].x(), s.points[i].y(), s.points[i].z()));
    if (col) M.set_color(vh, TriMesh::Color(s.colors[i][0], s.colors[i][1], s.colors[i][2], s.colors[i][3]));
    if (origin) M.property(o.vertex, vh) = s.point_origin[i];
  }
  std::vector<VertexHandle> vh(3);
  for (size_t f = 0; f < s.faces.size(); ++f) {
    for (int k = 0; k < 3; ++k) vh[size_t(k)] = VertexHandle(s.faces[f][size_t(k)]);
    FaceHandle fh = M.add_face(vh);
    if (!fh.is_valid()) throw InternalError("could not build a manifold mesh at face " + std::to_string(f));
    if (origin) M.property(o.face, fh) = s.face_origin[f];
    if (uv) {
      for (auto h : M.fh_range(fh)) {
        const int tv = h.to().idx();
        for (int k = 0; k < 3; ++k)
          if (s.faces[f][size_t(k)] == tv) {
            const auto& t = s.corner_uv[f][size_t(k)];
            M.set_texcoord2D(h, TriMesh::TexCoord2D(t.x(), t.y()));
          }
      }
    }
  }
}

}  // namespace slitmap
