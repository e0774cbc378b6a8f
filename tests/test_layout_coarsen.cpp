// The coarse level of the even layout (layout_coarsen.h), checked on its own: every coarse
// face positively oriented in the slit domain, every boundary on its level with its loop's
// role, coarse vertices at their fine vertices' coordinates, and prolongation exact on the
// layout that is linear in the domain (the domain coordinates themselves): barycentric and
// chord interpolation reproduce a linear map, so every fine vertex must come back to its
// own (U, V) to rounding. On generated meshes of several sizes and shapes and, when the
// corpus is there, on the bunny (five loops, crushed parts) and the ICT face.
#include <gtest/gtest.h>

#include <cmath>

#include "map_fixture.h"
#include "slitmap/atlas/layout_coarsen.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/jobs/pipeline.h"
#include "test_util.h"

using namespace slitmap;
using namespace slitmap::test;

namespace {

// Per corner: the domain's linear layout (U = base v / 2 pi + cut offset, V = u / log rho).
std::vector<Eigen::Vector2d> linearLayout(const TriMesh& M, const SlitMap& S) {
  std::vector<Eigen::Vector2d> uv(M.n_halfedges(), Eigen::Vector2d::Zero());
  for (auto h : M.halfedges())
    if (!M.is_boundary(h)) uv[size_t(h.idx())] = Eigen::Vector2d(S.v[size_t(h.idx())] / (2 * M_PI), S.u[size_t(M.to_vertex_handle(h).idx())] / S.log_rho);
  return uv;
}

void checkCoarsening(const Mapped& m, long target, bool must_build = true) {
  CoarseDomain C;
  const bool built = coarsenDomain(m.mesh, m.map, m.topo.loops, target, C);
  if (!must_build && !built) return;
  ASSERT_TRUE(built);
  const TriMesh& K = C.mesh;
  if (must_build) {  // generated and corpus meshes reach the target; fuzzed ones may stop early
    EXPECT_LE(long(K.n_faces()), target);
    EXPECT_GE(long(K.n_faces()), target - 2);
  }
  ASSERT_EQ(C.loops.size(), m.topo.loops.size());  // no loop lost or merged
  // the coarse map: positive faces, exact levels, the same u as the fine vertex
  long negative = 0;
  for (auto f : K.faces()) {
    Eigen::Vector2d p[3];
    int k = 0;
    for (auto h : K.fh_range(f))
      p[k++] = Eigen::Vector2d(C.map.v[size_t(h.idx())], C.map.u[size_t(K.to_vertex_handle(h).idx())] / C.map.log_rho);
    const double area2 = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[2] - p[0]).x() * (p[1] - p[0]).y();
    if (!(area2 > 0)) ++negative;
  }
  EXPECT_EQ(negative, 0);
  int outer = 0, inner = 0;
  for (size_t k = 0; k < C.loops.size(); ++k) {
    outer += C.map.role[k] == LoopRole::Outer;
    inner += C.map.role[k] == LoopRole::Inner;
    EXPECT_GE(C.loops[k].vertices.size(), 4u);
    for (auto v : C.loops[k].vertices) {
      const int fv = C.fine_vertex[size_t(v.idx())];
      EXPECT_EQ(C.map.u[size_t(v.idx())], m.map.u[size_t(fv)]);
      EXPECT_EQ(toEigen(K.point(v)), toEigen(m.mesh.point(VertexHandle(fv))));
    }
  }
  EXPECT_EQ(outer, 1);
  EXPECT_EQ(inner, 1);
  EXPECT_EQ(C.loops[size_t(C.map.outer)].vertices.size() > 0, true);
  // prolongation of the linear layout is the identity
  std::vector<double> U, V;
  prolongLayout(m.mesh, m.map, m.topo.loops, C, linearLayout(K, C.map), U, V);
  const auto fine = linearLayout(m.mesh, m.map);
  double worst = 0;
  for (auto h : m.mesh.halfedges()) {
    if (m.mesh.is_boundary(h)) continue;
    const int v = m.mesh.to_vertex_handle(h).idx();
    const double base = fine[size_t(h.idx())].x() - (m.map.on_cut_high_side[size_t(h.idx())] ? 1 : 0);
    worst = std::max({worst, std::abs(U[size_t(v)] - base), std::abs(V[size_t(v)] - fine[size_t(h.idx())].y())});
  }
  std::printf("%zu faces -> %zu: prolongation of the linear layout off by %.3g\n", m.mesh.n_faces(), K.n_faces(), worst);
  EXPECT_LT(worst, 1e-9);
}

}  // namespace

TEST(LayoutCoarsen, GeneratedMeshesKeepTheDomainAndProlongExactly) {
  for (double h : {0.04, 0.02}) {
    Mapped m = mapMesh(makePlanarThreeHoles(h));
    untangleFolds(m.mesh, m.topo.loops, m.map);
    for (long div : {3, 10}) checkCoarsening(m, std::max(500L, long(m.mesh.n_faces()) / div));
  }
  Mapped face = mapMesh(makeFaceShell(20000));
  untangleFolds(face.mesh, face.topo.loops, face.map);
  checkCoarsening(face, 3000);
}

TEST(LayoutCoarsen, FuzzFindings) {
  // Inputs fuzz_coarsen found (tests/fuzz/regressions/coarsen): a coarse gamma_0 chord
  // wider than pi was unwrapped the wrong way round; a collapse in a crushed region left a
  // face with edges ~1e-12 long whose area (-4e-29) changed sign with the unit of U. Either
  // no coarse level (start not positive enough) or an exact one.
  const auto dir = std::filesystem::path(SLITMAP_SOURCE_DIR) / "tests/fuzz/regressions/coarsen";
  int cases = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    MapRequest req;
    req.input = entry.path().string();
    Progress p(true);
    MapResult R = runSlitMap(req, p);
    Mapped m{R.surface.clean.mesh, R.surface.topology, R.map};
    checkCoarsening(m, std::max(4L, long(m.mesh.n_faces()) / 3), false);
    ++cases;
  }
  EXPECT_GE(cases, 1);
}

TEST(LayoutCoarsen, CorpusScans) {
  if (!haveCorpus()) GTEST_SKIP() << "corpus not found (../shared/meshes): skipped";
  for (const char* f : {"stanford_bun_zipper.ply", "ict_face_head_derived.obj"}) {
    Mapped m = mapMesh(readMesh(corpus(f)));
    untangleFolds(m.mesh, m.topo.loops, m.map);
    checkCoarsening(m, 5000);
  }
}
