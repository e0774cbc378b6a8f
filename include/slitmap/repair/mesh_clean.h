// Cleaning of scanned meshes into one manifold, consistently oriented component.
//
// Steps, each counted in CleanReport: merge coincident vertices (exactly, or within
// weld_eps); drop faces with a repeated vertex, zero area (< 1e-12 diag^2) or the same
// vertex set as an earlier face; pair faces across edges (an edge with more than two faces
// keeps opposite-oriented pairs and detaches the rest); orient every component
// consistently; split non-manifold vertices (one copy per face fan); drop unreferenced
// vertices; pick one connected component. Each corner keeps its source UV.
#pragma once

#include <string>
#include <vector>

#include "slitmap/util/mesh.h"
#include "slitmap/io/mesh_io.h"

namespace slitmap {

struct CleanOptions {
  double weld_eps = 0.0;  // 0: merge only bit-identical positions
  int component = -1;     // -1: the largest (by face count); else index in decreasing size
};

struct ComponentInfo {
  long faces = 0;
  long vertices = 0;
  double area = 0;
};

struct CleanReport {
  long input_vertices = 0, input_faces = 0;
  long polygons_triangulated = 0;
  long welded_vertices = 0;         // vertices merged into another
  long repeated_index_faces = 0;    // faces using one vertex twice after welding
  long zero_area_faces = 0;
  long duplicate_faces = 0;
  long nonmanifold_edges = 0;       // edges with more than two faces
  long detached_faces = 0;          // faces detached at those edges
  long reoriented_faces = 0;        // faces flipped to match their component
  long orientation_conflicts = 0;   // edges cut because the surface is not orientable there
  long nonmanifold_vertices = 0;    // vertices split into one copy per fan
  long unreferenced_vertices = 0;
  std::vector<ComponentInfo> components;  // decreasing face count
  mutable double total_area = -1;         // of the components (isPart's cache)
  mutable long total_faces = 0;
  int chosen_component = 0;
  long dropped_faces_other_components = 0;
};

struct CleanMesh {
  TriMesh mesh;                // the chosen component; halfedge texcoords = source UVs; origins (util/mesh.h)
  bool has_uv = false;         // mesh.has_halfedge_texcoords2D()
  bool has_color = false;      // mesh.has_vertex_colors()
  // The source's materials and, per source triangle (a face's origin), its material.
  std::vector<Material> materials;
  std::vector<int> face_material;
  std::string source_path;
  // Per source position, the position it was welded into (itself if none): the vertex
  // origin (util/mesh.h) of every input corner.
  std::vector<int> position_rep;
  CleanReport report;
};

// Throws InputError when nothing usable remains (all faces degenerate, bad --component).
void cleanMesh(const SourceMesh& source, const CleanOptions& options, CleanMesh& out);
CleanMesh cleanMesh(const SourceMesh& source, const CleanOptions& options = {});

// Which components of a multi-part asset are parts (mapped) rather than fragments (dropped
// and listed): the largest always; another if it has at least min_faces faces and at least
// min_share of the surface area or of the faces (--min-part); every one with keep_fragments.
struct PartRule {
  double min_share = 0.001;
  long min_faces = 32;
  bool keep_fragments = false;
};
bool isPart(const CleanReport& report, size_t component, const PartRule& rule);

// The cleaning above, once, then one CleanMesh per part in decreasing size (the report's
// chosen_component says which; each has the whole report).
std::vector<CleanMesh> cleanMeshParts(const SourceMesh& source, const CleanOptions& options, const PartRule& rule);

// Length of the bounding-box diagonal of a point set.
// Representative index for every point after welding: bit-identical positions (eps <= 0)
// or, transitively, points within eps (hash grid of cell eps).
std::vector<int> weldVertices(const std::vector<Eigen::Vector3d>& points, double eps);

double boundingBoxDiagonal(const std::vector<Eigen::Vector3d>& points);

}  // namespace slitmap
