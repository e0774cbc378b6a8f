// Topology: loop order and orientation, punctures, handle cuts, ear splits.
#include <Eigen/Geometry>
#include <cmath>

#include "slitmap/util/error.h"
#include "slitmap/io/generate.h"
#include "slitmap/repair/mesh_clean.h"
#include "slitmap/repair/topology.h"
#include "test_util.h"

using namespace slitmap;

namespace {
TriMesh build(const SourceMesh& s) { return cleanMesh(s).mesh; }

double signedAreaXY(const TriMesh& M, const BoundaryLoop& L) {
  double a = 0;
  for (size_t i = 0; i < L.vertices.size(); ++i) {
    const auto& p = M.point(L.vertices[i]);
    const auto& q = M.point(L.vertices[(i + 1) % L.vertices.size()]);
    a += 0.5 * (p[0] * q[1] - q[0] * p[1]);
  }
  return a;
}
}  // namespace

TEST(Topology, AnnulusLoopsAreOrderedAndKeepTheSurfaceOnTheLeft) {
  TriMesh M = build(meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0.1, 0}, 0.3)}, 0.08));
  auto loops = boundaryLoops(M);
  ASSERT_EQ(loops.size(), 2u);
  EXPECT_GT(loops[0].length, loops[1].length);
  EXPECT_NEAR(loops[0].length, 2 * M_PI, 0.02);
  EXPECT_GT(signedAreaXY(M, loops[0]), 0);  // outer: counter-clockwise
  EXPECT_LT(signedAreaXY(M, loops[1]), 0);  // hole: clockwise
  EXPECT_NEAR(loops[1].centroid.x(), 0.1, 1e-3);
  EXPECT_EQ(genus(M), 0);
}

TEST(Topology, DiskIsPuncturedFarFromItsBoundary) {
  TriMesh M = build(meshPlanarDomain(circleCurve({0, 0}, 1.0), {}, 0.08));
  TopologyResult r = prepareTopology(M, {}, "disk");
  EXPECT_EQ(r.boundaries_in, 1);
  ASSERT_EQ(r.loops.size(), 2u);
  ASSERT_FALSE(r.modifications.empty());
  EXPECT_EQ(r.modifications[0].kind, "puncture");
  EXPECT_LT(r.modifications[0].position.norm(), 0.15);  // near the centre
}

TEST(Topology, ExplicitPunctureUsesTheNearestVertex) {
  TriMesh M = build(meshPlanarDomain(circleCurve({0, 0}, 1.0), {}, 0.08));
  TopologyOptions o;
  o.punctures = {Eigen::Vector3d(0.5, 0.2, 0)};
  TopologyResult r = prepareTopology(M, o, "disk");
  ASSERT_EQ(r.loops.size(), 2u);
  EXPECT_LT((r.modifications[0].position - Eigen::Vector3d(0.5, 0.2, 0)).norm(), 0.08);
}

TEST(Topology, SeamCutLengthensTheLoopItReachesAndKeepsTheTopology) {
  // A cut from (0.75, 0) goes to the outer circle (0.25 away; the hole is 0.45 away): the
  // outer loop then runs along both sides of the seam, the counts of loops and the genus stay.
  TriMesh M = build(meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0, 0}, 0.3)}, 0.05));
  const int chi = eulerCharacteristic(M);
  const long nv = long(M.n_vertices());
  TopologyOptions o;
  o.cuts = {Eigen::Vector3d(0.75, 0.0, 0)};
  TopologyResult r = prepareTopology(M, o, "annulus");
  ASSERT_EQ(r.loops.size(), 2u);
  EXPECT_EQ(genus(M), 0);
  EXPECT_EQ(eulerCharacteristic(M), chi);
  ASSERT_FALSE(r.modifications.empty());
  EXPECT_EQ(r.modifications[0].kind, "seam_cut");
  EXPECT_LT((r.modifications[0].position - Eigen::Vector3d(0.75, 0, 0)).norm(), 0.05);
  EXPECT_GT(long(M.n_vertices()), nv);
  // The outer loop: 2 pi plus both sides of an edge path at least 0.25 long (and not much more).
  EXPECT_GT(r.loops[0].length, 2 * M_PI + 2 * 0.24);
  EXPECT_LT(r.loops[0].length, 2 * M_PI + 2 * 0.40);
  EXPECT_NEAR(r.loops[1].length, 2 * M_PI * 0.3, 0.02);
  // The tip is on the boundary once: its one fan is kept, every other seam vertex doubled.
  bool tip_on_loop = false;
  for (auto v : r.loops[0].vertices)
    if ((toEigen(M.point(v)) - r.modifications[0].position).norm() < 1e-12) tip_on_loop = true;
  EXPECT_TRUE(tip_on_loop);
}

TEST(Topology, SeamCutOnAClosedSurfaceReachesAPuncture) {
  TriMesh M = build(meshSphere(1.0, 3));
  TopologyOptions o;
  o.cuts = {Eigen::Vector3d(1, 0, 0)};
  TopologyResult r = prepareTopology(M, o, "sphere");
  ASSERT_EQ(r.loops.size(), 2u);
  EXPECT_EQ(genus(M), 0);
  EXPECT_EQ(r.modifications[2].kind, "seam_cut");
}

TEST(Topology, OuterFarPuncturesBothEndsOfALongestGeodesic) {
  // A 6 x 2 ellipse with two small holes near its centre: the ends of a longest geodesic are
  // near the ends of the major axis, and their loops are the ones reported for gamma_0/1.
  TriMesh M = build(meshPlanarDomain(ellipseCurve({0, 0}, 3.0, 1.0),
                                     {circleCurve({-0.5, 0}, 0.2), circleCurve({0.5, 0}, 0.2)}, 0.08));
  TopologyOptions o;
  o.far_poles = true;
  TopologyResult r = prepareTopology(M, o, "ellipse");
  ASSERT_EQ(r.loops.size(), 5u);
  ASSERT_EQ(r.far_loops.size(), 2u);
  ASSERT_EQ(r.far_poles.size(), 2u);
  EXPECT_NE(r.far_loops[0], r.far_loops[1]);
  EXPECT_GT(std::abs(r.far_poles[0].x()), 2.5);
  EXPECT_GT(std::abs(r.far_poles[1].x()), 2.5);
  EXPECT_LT(r.far_poles[0].x() * r.far_poles[1].x(), 0);  // opposite ends
  for (int k = 0; k < 2; ++k)  // each loop is the link of its punctured vertex
    EXPECT_LT((r.loops[size_t(r.far_loops[size_t(k)])].centroid - r.far_poles[size_t(k)]).norm(), 0.1);
  EXPECT_EQ(genus(M), 0);
}

TEST(Topology, ClosedSphereGetsTwoFarApartPunctures) {
  TriMesh M = build(meshSphere(1.0, 3));
  TopologyResult r = prepareTopology(M, {}, "sphere");
  EXPECT_EQ(r.boundaries_in, 0);
  ASSERT_EQ(r.loops.size(), 2u);
  ASSERT_GE(r.modifications.size(), 2u);
  EXPECT_GT((r.modifications[0].position - r.modifications[1].position).norm(), 1.8);
}

TEST(Topology, TorusIsCutAlongAHandleLoop) {
  TriMesh M = build(meshTorus(1.0, 0.4, 0.1));
  EXPECT_EQ(genus(M), 1);
  TopologyResult r = prepareTopology(M, {}, "torus");
  EXPECT_EQ(r.genus_in, 1);
  EXPECT_EQ(genus(M), 0);
  ASSERT_EQ(r.loops.size(), 2u);
  EXPECT_EQ(r.modifications[0].kind, "handle_cut");
  // The cut is a meridian-like loop (a meridian has length 2 pi 0.4 = 2.51; the shortest
  // longitude 2 pi 0.6 = 3.77): the shortest tree-cotree generator, not the shortest loop.
  EXPECT_GT(r.loops[0].length, 2 * M_PI * 0.4 - 1e-9);
  EXPECT_LT(r.loops[0].length, 1.2 * 2 * M_PI * 0.4);
  EXPECT_NEAR(r.loops[0].length, r.loops[1].length, 1e-9);
}

TEST(Topology, EarsAreSplit) {
  // A 6x6 grid square with a 2x2 hole; all cells split along the anti-diagonal, so two
  // outer corner triangles have all three vertices on the outer loop.
  SourceMesh s;
  const int n = 6;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) s.positions.emplace_back(i, j, 0);
  auto id = [&](int i, int j) { return j * (n + 1) + i; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if (i >= 2 && i < 4 && j >= 2 && j < 4) continue;
      s.triangles.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
      s.triangles.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  s.polygons_read = long(s.triangles.size());
  TriMesh M = build(s);
  TopologyResult r = prepareTopology(M, {}, "grid");
  EXPECT_GE(r.edges_split, 2);
  std::vector<int> loop_of(M.n_vertices(), -1);
  for (size_t k = 0; k < r.loops.size(); ++k)
    for (auto v : r.loops[k].vertices) loop_of[size_t(v.idx())] = int(k);
  for (auto f : M.faces()) {
    std::vector<int> l;
    for (auto v : M.fv_range(f)) l.push_back(loop_of[size_t(v.idx())]);
    EXPECT_FALSE(l[0] >= 0 && l[0] == l[1] && l[1] == l[2]) << "face " << f.idx() << " lies on one loop";
  }
}
