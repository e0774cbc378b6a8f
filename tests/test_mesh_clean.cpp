// Cleaning: each defect of real scans is fixed and counted.
#include "slitmap/util/error.h"
#include "slitmap/repair/mesh_clean.h"
#include "test_util.h"

using namespace slitmap;

namespace {
SourceMesh soup(std::vector<Eigen::Vector3d> P, std::vector<std::array<int, 3>> F) {
  SourceMesh m;
  m.path = "soup";
  m.positions = std::move(P);
  m.triangles = std::move(F);
  m.polygons_read = long(m.triangles.size());
  return m;
}
}  // namespace

TEST(MeshClean, WeldsExactDuplicatesAndKeepsCornerUv) {
  // Two triangles of a square, each with its own copies of the shared edge (a UV seam).
  SourceMesh m = soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {3, 4, 5}});
  m.corner_uv = {{Eigen::Vector2f(0, 0), Eigen::Vector2f(1, 0), Eigen::Vector2f(1, 1)},
                 {Eigen::Vector2f(0.5f, 0.5f), Eigen::Vector2f(0.7f, 0.7f), Eigen::Vector2f(0, 1)}};
  CleanMesh c = cleanMesh(m);
  EXPECT_EQ(c.report.welded_vertices, 2);
  EXPECT_EQ(c.mesh.n_vertices(), 4u);
  EXPECT_EQ(c.mesh.n_faces(), 2u);
  ASSERT_TRUE(c.has_uv);
  // The second face keeps its own UV at the welded corner (vertex at (0,0,0)): (0.5, 0.5).
  bool found = false;
  for (auto h : c.mesh.fh_range(FaceHandle(1)))
    if (c.mesh.point(h.to()) == TriMesh::Point(0, 0, 0)) {
      EXPECT_FLOAT_EQ(c.mesh.texcoord2D(h)[0], 0.5f);
      found = true;
    }
  EXPECT_TRUE(found);
}

TEST(MeshClean, WeldToleranceMergesNearbyVertices) {
  SourceMesh m = soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {1e-7, 0, 0}, {1, 1, 1e-7}, {0, 1, 0}}, {{0, 1, 2}, {3, 4, 5}});
  EXPECT_EQ(cleanMesh(m).report.components.size(), 2u);
  CleanOptions o;
  o.weld_eps = 1e-6;
  CleanMesh c = cleanMesh(m, o);
  EXPECT_EQ(c.report.welded_vertices, 2);
  EXPECT_EQ(c.report.components.size(), 1u);
}

TEST(MeshClean, DropsDegenerateAndDuplicateFacesAndUnreferencedVertices) {
  SourceMesh m = soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {9, 9, 9}},
                      {{0, 1, 2}, {0, 2, 3}, {2, 1, 0}, {0, 0, 1}, {0, 1, 4}});
  CleanMesh c = cleanMesh(m);
  EXPECT_EQ(c.report.duplicate_faces, 1);       // {2,1,0} repeats {0,1,2}
  EXPECT_EQ(c.report.repeated_index_faces, 1);  // {0,0,1}
  EXPECT_EQ(c.report.zero_area_faces, 1);       // {0,1,4} is collinear
  EXPECT_EQ(c.report.unreferenced_vertices, 2); // 4 (after dropping) and 5
  EXPECT_EQ(c.mesh.n_faces(), 2u);
}

TEST(MeshClean, AllDegenerateIsRefused) {
  SourceMesh m = soup({{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}, {{0, 1, 2}});
  EXPECT_THROW(cleanMesh(m), InputError);
}

TEST(MeshClean, SplitsNonManifoldVertexAndOrientsConsistently) {
  // Bow-tie: two triangles touching at vertex 0, plus a third glued with the wrong winding.
  SourceMesh m = soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}, {0, 1, 0}},
                      {{0, 1, 2}, {0, 3, 4}, {2, 0, 5}});
  // Face {2,0,5} runs edge 2->0 like {0,1,2}: it gets flipped.
  CleanMesh c = cleanMesh(m);
  EXPECT_EQ(c.report.reoriented_faces, 1);
  EXPECT_EQ(c.report.nonmanifold_vertices, 1);
  EXPECT_EQ(c.report.components.size(), 2u);
  EXPECT_EQ(c.mesh.n_faces(), 2u);  // the largest component: the two glued faces
}

TEST(MeshClean, DetachesFacesAtNonManifoldEdges) {
  // Three triangles on edge 0-1 (a fin); two are a consistent pair.
  SourceMesh m = soup({{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}},
                      {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  CleanMesh c = cleanMesh(m);
  EXPECT_EQ(c.report.nonmanifold_edges, 1);
  EXPECT_EQ(c.report.detached_faces, 1);
  EXPECT_EQ(c.report.components[0].faces, 2);
}

TEST(MeshClean, ComponentSelection) {
  SourceMesh m = soup({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {5, 0, 0}, {6, 0, 0}, {5, 1, 0}},
                      {{4, 5, 6}, {0, 1, 2}, {0, 2, 3}});
  CleanMesh big = cleanMesh(m);
  EXPECT_EQ(big.mesh.n_faces(), 2u);
  EXPECT_EQ(big.report.dropped_faces_other_components, 1);
  CleanOptions o;
  o.component = 1;
  EXPECT_EQ(cleanMesh(m, o).mesh.n_faces(), 1u);
  o.component = 2;
  EXPECT_THROW(cleanMesh(m, o), InputError);
}
