// Properties of the slit map that hold exactly (to solver precision) on any mesh:
// harmonicity, exact levels, fluxes, the 2 pi period of v on corners, orientation.
#include <Eigen/Dense>
#include <cmath>
#include <map>

#include "map_fixture.h"
#include "slitmap/map/domain_locator.h"
#include "slitmap/util/error.h"
#include "test_util.h"

using namespace slitmap;
using slitmap::test::mapMesh;

namespace {

// Independent cotan Laplacian applied to f: sum over faces of cot-weighted differences.
std::vector<double> laplacian(const TriMesh& M, const std::vector<double>& f) {
  std::vector<double> out(M.n_vertices(), 0.0);
  for (auto fh : M.faces()) {
    std::vector<int> v;
    for (auto vh : M.fv_range(fh)) v.push_back(vh.idx());
    for (int k = 0; k < 3; ++k) {
      const int a = v[size_t(k)], b = v[size_t((k + 1) % 3)], c = v[size_t((k + 2) % 3)];
      const Eigen::Vector3d pa = toEigen(M.point(VertexHandle(a))), pb = toEigen(M.point(VertexHandle(b))),
                            pc = toEigen(M.point(VertexHandle(c)));
      const double cot = (pa - pc).dot(pb - pc) / (pa - pc).cross(pb - pc).norm();
      out[size_t(a)] += 0.5 * cot * (f[size_t(a)] - f[size_t(b)]);
      out[size_t(b)] += 0.5 * cot * (f[size_t(b)] - f[size_t(a)]);
    }
  }
  return out;
}

test::Mapped threeHoles() { return mapMesh(makePlanarThreeHoles(0.05)); }

}  // namespace

TEST(SlitMap, UIsHarmonicWithExactLevelsAndFluxes) {
  auto m = threeHoles();
  const auto& S = m.map;
  ASSERT_EQ(m.topo.loops.size(), 4u);
  EXPECT_EQ(S.level[0], 0.0);
  EXPECT_LT(S.log_rho, 0.0);
  std::vector<int> loop_of(m.mesh.n_vertices(), -1);
  for (size_t k = 0; k < m.topo.loops.size(); ++k)
    for (auto v : m.topo.loops[k].vertices) {
      loop_of[size_t(v.idx())] = int(k);
      EXPECT_EQ(S.u[size_t(v.idx())], S.level[k]);  // exactly, not approximately
    }
  const auto Lu = laplacian(m.mesh, S.u);
  double flux[4] = {0, 0, 0, 0}, interior_max = 0;
  for (size_t i = 0; i < Lu.size(); ++i) {
    if (loop_of[i] < 0) interior_max = std::max(interior_max, std::abs(Lu[i]));
    else flux[loop_of[i]] += Lu[i];
  }
  EXPECT_LT(interior_max, 1e-10);
  EXPECT_NEAR(flux[0], 2 * M_PI, 1e-9);
  EXPECT_NEAR(flux[1], -2 * M_PI, 1e-9);
  EXPECT_NEAR(flux[2], 0.0, 1e-9);
  EXPECT_NEAR(flux[3], 0.0, 1e-9);
  // Slit levels lie strictly between the inner and outer levels (maximum principle).
  EXPECT_LT(S.level[2], 0.0);
  EXPECT_GT(S.level[2], S.log_rho);
  EXPECT_LT(S.residual_u, 1e-12);
  EXPECT_LT(S.residual_v, 1e-12);
}

TEST(SlitMap, VHasPeriodTwoPiOnTheCutAndIsSingleValuedElsewhere) {
  auto m = threeHoles();
  const TriMesh& M = m.mesh;
  std::vector<char> on_cut(M.n_vertices(), 0);
  for (auto v : m.map.cut) on_cut[size_t(v.idx())] = 1;
  for (auto v : M.vertices()) {
    std::vector<double> vals;
    for (auto h : M.vih_range(v))
      if (!M.is_boundary(h)) vals.push_back(m.map.v[size_t(h.idx())]);
    const double lo = *std::min_element(vals.begin(), vals.end()), hi = *std::max_element(vals.begin(), vals.end());
    if (on_cut[size_t(v.idx())]) EXPECT_NEAR(hi - lo, 2 * M_PI, 1e-12);
    else EXPECT_EQ(hi, lo);
  }
  // Going once around gamma_0 with the surface on the left, v increases by exactly 2 pi.
  const auto& outer = m.topo.loops[0].vertices;
  double total = 0;
  for (size_t i = 0; i < outer.size(); ++i) {
    auto h = M.find_halfedge(outer[i], outer[(i + 1) % outer.size()]);
    ASSERT_TRUE(h.is_valid());
    ASSERT_FALSE(M.is_boundary(h));  // the face is on the left of this direction
    const double dv = m.map.v[size_t(h.idx())] - m.map.v[size_t(M.prev_halfedge_handle(h).idx())];
    EXPECT_GT(dv, 0);
    total += dv;
  }
  EXPECT_NEAR(total, 2 * M_PI, 1e-9);
}

TEST(SlitMap, MapIsOrientationPreservingAndNearlyConformal) {
  auto m = threeHoles();
  const auto tau = parallelCoordinates(m.mesh, m.map);
  const MapQuality q = measureMapQuality(m.mesh, tau);
  EXPECT_EQ(q.flipped_triangles, 0);
  EXPECT_EQ(q.degenerate_triangles, 0);
  EXPECT_LT(q.qc_distortion.mean, 1.10);
  EXPECT_LT(q.qc_distortion.p95, 1.20);
  EXPECT_LT(cauchyRiemannResidual(m.mesh, tau), 0.12);
  const MapQuality qc = measureMapQuality(m.mesh, circularCoordinates(m.mesh, m.map));
  EXPECT_EQ(qc.flipped_triangles, 0);
  // Mirroring the mesh reverses its orientation; the map then still preserves it.
  SourceMesh mirrored = makePlanarThreeHoles(0.05);
  for (auto& t : mirrored.triangles) std::swap(t[1], t[2]);
  for (auto& p : mirrored.positions) p.z() = -p.z();
  auto mm = mapMesh(mirrored);
  EXPECT_EQ(measureMapQuality(mm.mesh, parallelCoordinates(mm.mesh, mm.map)).flipped_triangles, 0);
  EXPECT_NEAR(mm.map.log_rho, m.map.log_rho, 1e-9);
}

TEST(SlitMap, SlitsAreHorizontalSegmentsInsideTheRectangle) {
  auto m = threeHoles();
  const auto& S = m.map;
  for (size_t k = 2; k < S.role.size(); ++k) {
    EXPECT_EQ(S.role[k], LoopRole::Slit);
    const double len = S.v_max[k] - S.v_min[k];
    EXPECT_GT(len, 0.05);
    EXPECT_LT(len, 2 * M_PI);
  }
  const auto fp = fingerprint(S);
  EXPECT_EQ(fp.size(), 3u * 4 - 6);
}

TEST(SlitMap, FingerprintIsInvariantUnderRigidMotionAndScaling) {
  SourceMesh a = makePlanarThreeHoles(0.06);
  SourceMesh b = a;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  for (auto& p : b.positions) p = 3.5 * (R * p) + Eigen::Vector3d(1, -2, 4);
  const auto fa = fingerprint(mapMesh(a).map), fb = fingerprint(mapMesh(b).map);
  ASSERT_EQ(fa.size(), fb.size());
  for (size_t i = 0; i < fa.size(); ++i) EXPECT_NEAR(fa[i], fb[i], 1e-9) << i;
}

TEST(SlitMap, OuterAndInnerChoiceIsValidated) {
  auto m = threeHoles();
  Progress p(true);
  SlitMapOptions o;
  o.outer = 1;
  o.inner = 1;
  EXPECT_THROW(computeSlitMap(m.mesh, m.topo.loops, o, p, "x"), InputError);
  o.inner = 9;
  EXPECT_THROW(computeSlitMap(m.mesh, m.topo.loops, o, p, "x"), InputError);
  o.outer = 2;
  o.inner = 3;
  SlitMap s = computeSlitMap(m.mesh, m.topo.loops, o, p, "x");
  EXPECT_EQ(s.role[0], LoopRole::Slit);
  EXPECT_EQ(s.level[2], 0.0);
}

TEST(SlitMap, UntangleRemovesAnInjectedFoldAndKeepsLevelsExact) {
  auto m = threeHoles();
  const TriMesh& M = m.mesh;
  std::vector<char> on_loop(M.n_vertices(), 0);
  for (const auto& L : m.topo.loops)
    for (auto v : L.vertices) on_loop[size_t(v.idx())] = 1;
  std::vector<char> on_cut(M.n_vertices(), 0);
  for (auto v : m.map.cut) on_cut[size_t(v.idx())] = 1;
  // Throw one interior vertex across its neighbour: its star folds.
  VertexHandle p;
  for (auto v : M.vertices()) {
    bool ok = !on_loop[size_t(v.idx())] && !on_cut[size_t(v.idx())];
    for (auto w : M.vv_range(v)) ok = ok && !on_loop[size_t(w.idx())] && !on_cut[size_t(w.idx())];
    if (ok) { p = v; break; }
  }
  ASSERT_TRUE(p.is_valid());
  const VertexHandle q = *M.cvv_begin(p);
  const double du = 2.5 * (m.map.u[size_t(q.idx())] - m.map.u[size_t(p.idx())]);
  m.map.u[size_t(p.idx())] += du;
  ASSERT_GT(measureMapQuality(M, parallelCoordinates(M, m.map)).flipped_triangles, 0);
  const auto levels = m.map.level;
  const long moved = untangleFolds(M, m.topo.loops, m.map);
  EXPECT_GT(moved, 0);
  EXPECT_EQ(measureMapQuality(M, parallelCoordinates(M, m.map)).flipped_triangles, 0);
  for (size_t k = 0; k < m.topo.loops.size(); ++k)
    for (auto v : m.topo.loops[k].vertices) EXPECT_EQ(m.map.u[size_t(v.idx())], levels[k]);
}

TEST(DomainLocator, FindsTheSurfacePointOfEveryVertexAndWrapsInV) {
  auto m = threeHoles();
  DomainLocator loc(m.mesh, m.map);
  double worst = 0;
  long misses = 0;
  for (auto f : m.mesh.faces()) {
    // The centroid of each face in the domain must locate inside that face (or a neighbour
    // sharing the point) and give back the face's 3D centroid.
    Eigen::Vector2d c(0, 0);
    Eigen::Vector3d P(0, 0, 0);
    for (auto h : m.mesh.fh_range(f)) {
      c += Eigen::Vector2d(m.map.u[size_t(m.mesh.to_vertex_handle(h).idx())], m.map.v[size_t(h.idx())]) / 3.0;
      P += toEigen(m.mesh.point(m.mesh.to_vertex_handle(h))) / 3.0;
    }
    const DomainHit hit = loc.locate(c.x(), c.y());
    misses += hit.inside ? 0 : 1;
    worst = std::max(worst, (loc.position(c.x(), c.y()) - P).norm());
    // One period later, the same point.
    EXPECT_LT((loc.position(c.x(), c.y() + 2 * M_PI) - P).norm(), 1e-9);
  }
  EXPECT_EQ(misses, 0);
  EXPECT_LT(worst, 1e-9);
  // Inside a slit there is no triangle: the point snaps to the slit's boundary.
  const size_t k = 2;
  const double mid = 0.5 * (m.map.v_min[k] + m.map.v_max[k]);
  const DomainHit in_slit = loc.locate(m.map.level[k], mid);
  EXPECT_GE(in_slit.face, 0);
}
