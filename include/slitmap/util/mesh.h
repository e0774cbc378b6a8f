// The triangle mesh type shared by every module: an OpenMesh half-edge mesh with double
// precision positions. Per-corner data lives on half-edges (a half-edge h is the corner of
// face(h) at to_vertex(h)); per-vertex data on vertices.
//
// Properties the pipeline uses:
//   halfedge texcoords2D  the source UV of each corner (from the input file), if any
//   vertex colors (Vec4f) the source vertex colour, linear 0..1 RGBA as stored, if any
//   "slitmap:origin"      per face and per vertex: where it came from in the input (below)
#pragma once

#include <OpenMesh/Core/IO/MeshIO.hh>  // must precede the kernel headers
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace slitmap {

struct MeshTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
  typedef OpenMesh::Vec2f TexCoord2D;
  typedef OpenMesh::Vec4f Color;
  VertexAttributes(OpenMesh::Attributes::Status);
  FaceAttributes(OpenMesh::Attributes::Status);
  EdgeAttributes(OpenMesh::Attributes::Status);
  HalfedgeAttributes(OpenMesh::Attributes::Status | OpenMesh::Attributes::PrevHalfedge);
};

using TriMesh = OpenMesh::TriMesh_ArrayKernelT<MeshTraits>;
using VertexHandle = TriMesh::VertexHandle;
using FaceHandle = TriMesh::FaceHandle;
using HalfedgeHandle = TriMesh::HalfedgeHandle;
using EdgeHandle = TriMesh::EdgeHandle;

}  // namespace slitmap

#include <Eigen/Core>
#include <array>
#include <vector>

namespace slitmap {

// An index-array copy of a TriMesh with its per-corner UVs and vertex colours. Topology edits
// that rebuild the mesh (cutting, splitting) go through it, so every attribute survives.
struct FaceSoup {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector4f> colors;  // per point, or empty
  std::vector<std::array<int, 3>> faces;
  std::vector<std::array<Eigen::Vector2f, 3>> corner_uv;  // per face, or empty
  std::vector<int> face_origin, point_origin;  // OriginProperties per face / point, or empty
};

FaceSoup toSoup(const TriMesh& mesh);
// Rebuilds `mesh` in place from the soup (OpenMesh meshes copy on assignment, so callers
// never assign whole meshes); throws InternalError if the soup is not manifold.
void buildFromSoup(const FaceSoup& soup, TriMesh& mesh);

// Where each element came from in the input (the SourceMesh the pipeline read): per face the
// index of its source triangle, per vertex its (welded) source position; -1 for an element
// the pipeline made (a split edge's midpoint). Set by cleaning and carried through every
// edit (toSoup / buildFromSoup, edge splits, the garbage collection of a puncture), so an
// output can be mapped back onto the caller's own faces and vertices.
struct OriginProperties {
  OpenMesh::FPropHandleT<int> face;
  OpenMesh::VPropHandleT<int> vertex;
};
// The mesh's origin properties, added (all -1) if it has none.
OriginProperties requireOrigins(TriMesh& mesh);
// False when the mesh carries no origins (a mesh not made from an input).
bool findOrigins(const TriMesh& mesh, OriginProperties& out);

inline Eigen::Vector3d toEigen(const TriMesh::Point& p) { return Eigen::Vector3d(p[0], p[1], p[2]); }

}  // namespace slitmap
