// Topology of a cleaned mesh and the edits that bring it to "genus 0 with at least two
// boundary loops", the domain of the slit map:
//  - genus g > 0: cut along g non-separating handle loops (tree-cotree generators, the
//    shortest available each time), each cut adding two boundary loops;
//  - no boundary: puncture two far-apart vertices; one boundary: puncture the vertex
//    farthest from it along the surface (a puncture removes the vertex's one-ring fan);
//  - every interior edge whose two endpoints lie on the same boundary loop is split at its
//    midpoint: such edges (ears, bridges, chords) would collapse onto a straight boundary.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "slitmap/util/mesh.h"

namespace slitmap {

// A boundary loop, its vertices in the order that keeps the surface on the left.
struct BoundaryLoop {
  std::vector<VertexHandle> vertices;
  double length = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // length-weighted
};

// All boundary loops, indexed by decreasing 3D length (ties: smallest vertex index first).
// Each loop starts at its smallest vertex index.
std::vector<BoundaryLoop> boundaryLoops(const TriMesh& mesh);

int eulerCharacteristic(const TriMesh& mesh);
// (2 - chi - b) / 2 for a connected mesh with b boundary loops.
int genus(const TriMesh& mesh);

struct Modification {
  std::string kind;         // "handle_cut", "puncture", "seam_cut", "edge_split"
  std::string detail;       // human-readable
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // where (cut start, punctured vertex)
  long count = 1;
};

struct TopologyOptions {
  std::vector<Eigen::Vector3d> punctures;  // --puncture points (nearest vertex is used)
  std::vector<Eigen::Vector3d> cuts;       // --cut points: a seam from each to the boundary
  bool far_poles = false;                  // --outer far: puncture both ends of a longest geodesic
};

// One face of a punctured vertex's one-ring fan, as it was: (pole, ring[0], ring[1]) in the
// mesh's orientation, so the boundary half-edge ring[0] -> ring[1] of the pole's loop (found
// by its end points' positions, which no later edit moves) is where it sat.
struct PoleFace {
  int origin = -1;                         // its source triangle (util/mesh.h origins)
  std::array<Eigen::Vector3d, 2> ring_position{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::array<Eigen::Vector2f, 3> source_uv{};  // corner UVs (pole, ring[0], ring[1]), if the mesh had any
};

// A puncture: the loop it left (the link of the removed vertex), the removed vertex and its
// fan. A puncture is a device of the computation, not an edit of the user's asset: the
// outputs put the fan back (atlas/asset_mesh.h), remeshes close the loop with a cap, so a
// closed input stays closed.
struct Pole {
  int loop = -1;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  int vertex_origin = -1;
  Eigen::Vector4f color = Eigen::Vector4f::Ones();  // its vertex colour, if the mesh had colours
  std::vector<PoleFace> fan;
};

// A vertex made by splitting the edge (a, b) at its midpoint (vertex indices of the edited
// mesh, which no later edit renumbers).
struct SplitVertex {
  int vertex = -1, a = -1, b = -1;
};

struct TopologyResult {
  int genus_in = 0;
  int boundaries_in = 0;
  std::vector<Modification> modifications;
  long edges_split = 0;
  std::vector<BoundaryLoop> loops;  // of the edited mesh
  std::vector<Pole> poles;          // loops that are punctures (not holes of the input)
  std::vector<Eigen::Vector3d> far_poles;  // --outer far: the two punctured positions
  std::vector<int> far_loops;       // --outer far: their loops (gamma_0, gamma_1 of the map)
  std::vector<SplitVertex> splits;  // every edge split, in the order made (a later one may split a half)
};

// Edits mesh in place as described above. Throws InputError if it cannot.
TopologyResult prepareTopology(TriMesh& mesh, const TopologyOptions& options, const std::string& file);

// Splits the given edges (vertex index pairs) at their midpoints, in rounds so that no face
// is split twice at once; corner UVs and colours are interpolated. Vertex indices of the
// mesh are kept (new vertices are appended). Returns the number of edges split.
long splitEdges(TriMesh& mesh, std::vector<std::pair<int, int>> edges, std::vector<SplitVertex>* record = nullptr);

// The vertex farthest from the boundary along the surface (Dijkstra on edge lengths from every
// boundary vertex): the tip of the longest limb, where a seam cut helps the atlas most.
Eigen::Vector3d farthestFromBoundary(const TriMesh& mesh);

// Faces on the right of a directed edge path through the mesh (path[i] -> path[i+1]), as
// seen at each path vertex: the faces swept counter-clockwise from the incoming edge (or,
// at an end on the boundary, from the boundary) up to the outgoing edge. For a closed path
// (path.front() == path.back()) every vertex has both. Returns, per path vertex, the
// half-edges (corners: to_vertex == the path vertex) of those faces.
std::vector<std::vector<HalfedgeHandle>> cornersRightOfPath(const TriMesh& mesh,
                                                            const std::vector<VertexHandle>& path);

// Shortest edge paths (Dijkstra on edge lengths) from any source to any target vertex that
// pass only through vertices marked passable (sources and targets need not be). Returns
// the path from a source to a target, or empty if none.
std::vector<VertexHandle> shortestPath(const TriMesh& mesh, const std::vector<VertexHandle>& sources,
                                       const std::vector<char>& is_target, const std::vector<char>& passable);

}  // namespace slitmap
