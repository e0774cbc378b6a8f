// Quad remesh: exact grids on conformally trivial domains, irregular vertices only at slit
// ends, manifold and unflipped on the samples and the corpus, bad densities refused.
#include <algorithm>
#include <cmath>

#include "map_fixture.h"
#include "slitmap/map/domain_locator.h"
#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/jobs/pipeline.h"
#include "slitmap/quad/quad_io.h"
#include "slitmap/quad/quad_quality.h"
#include "slitmap/quad/quad_remesh.h"
#include "test_util.h"
#include <set>

using namespace slitmap;
using namespace slitmap::test;

namespace {
struct Remeshed {
  QuadMesh q;
  QuadQuality quality;
};
Remeshed remesh(const Mapped& m, long quads) {
  DomainLocator loc(m.mesh, m.map);
  QuadOptions o;
  o.quads = quads;
  Remeshed r;
  r.q = quadRemesh(m.mesh, m.map, loc, o);
  r.quality = measureQuads(r.q, m.mesh, loc);
  return r;
}
// Boundary loops of a quad mesh (edges used by one quad, grouped by connectivity).
int boundaryLoopCount(const QuadMesh& q) {
  std::map<std::pair<int, int>, int> edges;
  for (const auto& f : q.quads)
    for (int k = 0; k < 4; ++k) ++edges[std::minmax(f[size_t(k)], f[size_t((k + 1) % 4)])];
  std::map<int, std::vector<int>> adj;
  for (const auto& [e, c] : edges)
    if (c == 1) { adj[e.first].push_back(e.second); adj[e.second].push_back(e.first); }
  std::set<int> seen;
  int loops = 0;
  for (const auto& [v, n] : adj) {
    if (seen.count(v)) continue;
    ++loops;
    std::vector<int> stack{v};
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      if (!seen.insert(x).second) continue;
      for (int y : adj[x]) stack.push_back(y);
    }
  }
  return loops;
}

// V - E + F of a quad mesh.
long eulerCharacteristic(const QuadMesh& q) {
  std::set<std::pair<int, int>> edges;
  std::set<int> verts;
  for (const auto& f : q.quads)
    for (int k = 0; k < 4; ++k) {
      edges.insert(std::minmax(f[size_t(k)], f[size_t((k + 1) % 4)]));
      verts.insert(f[size_t(k)]);
    }
  return long(verts.size()) - long(edges.size()) + long(q.quads.size());
}
// A corpus scan through the whole map job with default options.
MapResult mapCorpus(const char* file) {
  MapRequest req;
  req.input = corpus(file);
  Progress p(true);
  return runSlitMap(req, p);
}
}  // namespace

TEST(Quad, CylinderGivesAPerfectGrid) {
  auto m = mapMesh(meshCylinder(1.0, 2.0, 0.05));
  Remeshed r = remesh(m, 4000);
  std::printf("cylinder: %ld quads, angles %.3f/%.3f/%.3f, aspect max %.3f\n", r.quality.quads, r.quality.angle_min,
              r.quality.angle_mean, r.quality.angle_max, r.quality.aspect_max);
  EXPECT_EQ(r.quality.irregular_vertices, 0);
  EXPECT_GT(r.quality.angle_min, 89.0);
  EXPECT_LT(r.quality.angle_max, 91.0);
  EXPECT_EQ(r.quality.flipped, 0);
  EXPECT_EQ(r.quality.nonmanifold, 0);
  EXPECT_NEAR(double(r.quality.quads), 4000, 400);
  EXPECT_LT(r.quality.aspect_max, 1.1);
}

TEST(Quad, AnnulusGivesAGridWithoutIrregularVertices) {
  auto m = mapMesh(meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0, 0}, 0.4)}, 0.03));
  Remeshed r = remesh(m, 2000);
  EXPECT_EQ(r.quality.irregular_vertices, 0);
  // The discrete map of a jittered planar mesh is log z to O(h^2); corner angles measured
  // 86.8-93.5 deg at h = 0.03 (the cylinder, structured, is the +-1 deg case).
  EXPECT_GT(r.quality.angle_min, 85.0);
  EXPECT_LT(r.quality.angle_max, 95.0);
  EXPECT_NEAR(r.quality.angle_mean, 90.0, 0.1);
  EXPECT_EQ(r.quality.flipped, 0);
}

TEST(Quad, ClosedSurfaceGivesAClosedQuadMesh) {
  // A sphere is punctured twice to be mapped; the quad mesh closes both punctures again with
  // pole caps: no boundary, Euler characteristic 2, and exactly the eight valence-3 cap
  // corners as irregular vertices (as on a cube).
  auto m = mapMesh(meshSphere(1.0, 4));
  ASSERT_EQ(m.topo.poles.size(), 2u);
  DomainLocator loc(m.mesh, m.map);
  for (double grading : {0.0, 1.0}) {
    QuadOptions o;
    o.quads = 1500;
    o.grading = grading;
    o.poles = m.topo.poles;
    const QuadMesh q = quadRemesh(m.mesh, m.map, loc, o);
    const QuadQuality qq = measureQuads(q, m.mesh, loc);
    EXPECT_EQ(boundaryLoopCount(q), 0) << grading;
    EXPECT_EQ(eulerCharacteristic(q), 2) << grading;
    EXPECT_EQ(qq.irregular_vertices, 8) << grading;
    EXPECT_EQ(qq.flipped, 0) << grading;
    EXPECT_EQ(qq.nonmanifold, 0) << grading;
    EXPECT_EQ(qq.degenerate, 0) << grading;
    EXPECT_GT(qq.angle_min, 10.0) << grading;
    EXPECT_LT(qq.angle_max, 170.0) << grading;
    EXPECT_NEAR(double(q.quads.size()), 1500, 300) << grading;
    // Every vertex, cap vertices included, lies on the input (a polyhedron in the unit sphere).
    for (const auto& p : q.points) {
      EXPECT_LE(p.norm(), 1 + 1e-12);
      EXPECT_GT(p.norm(), 0.99);
    }
  }
}

TEST(Quad, CircleDomainHasTwoIrregularVerticesPerSlit) {
  auto m = mapMesh(makePlanarThreeHoles(0.04));
  Remeshed r = remesh(m, 3000);
  EXPECT_EQ(r.quality.irregular_vertices, 4);  // two slits
  EXPECT_EQ(r.quality.flipped, 0);
  EXPECT_EQ(r.quality.nonmanifold, 0);
  EXPECT_LT(r.quality.hausdorff, 1e-9);  // planar input: the quads stay in the plane
  // Columns pass through both ends of each slit: one vertex sits exactly at each slit tip.
  EXPECT_EQ(r.q.slit_ends_exact, 4);
  EXPECT_EQ(r.q.slit_ends_snapped, 0);
  for (size_t k = 0; k < m.map.role.size(); ++k) {
    if (m.map.role[k] != LoopRole::Slit) continue;
    for (double v : {m.map.v_min[k], m.map.v_max[k]}) {
      const double w = v - 2 * M_PI * std::floor(v / (2 * M_PI));
      long at_tip = 0;
      for (const auto& t : r.q.tau) at_tip += t.x() == m.map.level[k] && t.y() == w ? 1 : 0;
      EXPECT_EQ(at_tip, 1) << "slit " << k << " end v = " << v;
    }
  }
  // Every hole survives: boundary loops of the quad mesh = loops of the input.
  EXPECT_EQ(boundaryLoopCount(r.q), 4);
}

TEST(Quad, SlitsAtAlmostTheSameLevelShareOneSnappedRow) {
  // Two mirrored holes (the eyes of a face scan): their slit levels differ only by the
  // discretization, far less than a row. They share one row, each slit keeps its own level
  // (exact holes), and no sliver band appears between the two levels.
  auto m = mapMesh(meshPlanarDomain(circleCurve({0, 0}, 1.0),
                                    {circleCurve({0, 0}, 0.25), circleCurve({0.6, 0}, 0.1), circleCurve({-0.6, 0}, 0.1)},
                                    0.03));
  std::vector<double> slit_levels;
  for (size_t k = 0; k < m.map.role.size(); ++k)
    if (m.map.role[k] == LoopRole::Slit) slit_levels.push_back(m.map.level[k]);
  ASSERT_EQ(slit_levels.size(), 2u);
  const double gap = std::abs(slit_levels[0] - slit_levels[1]);
  Remeshed r = remesh(m, 3000);
  const double dv = 2 * M_PI / r.q.columns;
  ASSERT_GT(gap, 1e-12);
  ASSERT_LT(gap, 0.25 * dv);
  EXPECT_EQ(r.quality.irregular_vertices, 4);
  EXPECT_EQ(r.quality.flipped, 0);
  EXPECT_EQ(r.quality.nonmanifold, 0);
  EXPECT_LT(r.quality.hausdorff, 1e-9);
  // Each slit has its vertices at its own level; the rows are at least half a column apart.
  for (double level : slit_levels) {
    long on = 0;
    for (const auto& t : r.q.tau) on += t.x() == level ? 1 : 0;
    EXPECT_GE(on, 3) << level;
  }
  std::set<double> rows;
  for (const auto& t : r.q.tau)
    if (t.x() != std::min(slit_levels[0], slit_levels[1])) rows.insert(t.x());
  EXPECT_EQ(long(rows.size()), long(r.q.rows));
  double prev = -1e300, min_gap = 1e300;
  for (double u : rows) { min_gap = std::min(min_gap, u - prev); prev = u; }
  EXPECT_GT(min_gap, 0.5 * dv);
}

TEST(Quad, NonManifoldQuadMeshesAreCounted) {
  // The quality check must catch what the remesh must never produce: three quads on one
  // edge, and a quad whose orientation disagrees with its neighbour's (OpenMesh refuses both).
  auto m = mapMesh(makePlanarThreeHoles(0.08));
  DomainLocator loc(m.mesh, m.map);
  QuadMesh q;
  for (int i = 0; i < 8; ++i) {
    q.points.emplace_back(i % 4, i / 4, 0);
    q.tau.emplace_back(-0.1 * (i / 4), 0.1 * (i % 4));
  }
  q.points.emplace_back(1.5, 0.5, 1);
  q.tau.emplace_back(-0.05, 0.15);
  q.quads = {{0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}};
  q.grid_quads = q.quads.size();
  EXPECT_EQ(measureQuads(q, m.mesh, loc).nonmanifold, 0);
  QuadMesh three = q;
  three.quads.push_back({1, 8, 6, 5});  // a third quad on edge 1-5... and 5-6
  three.grid_quads = three.quads.size();
  EXPECT_GT(measureQuads(three, m.mesh, loc).nonmanifold, 0);
  QuadMesh flipped = q;
  flipped.quads[1] = {5, 6, 2, 1};  // reversed against both neighbours
  EXPECT_GT(measureQuads(flipped, m.mesh, loc).nonmanifold, 0);
}

TEST(Quad, SameInputGivesByteIdenticalQuadsCagesAndLimits) {
  auto dir = tempDir("quad_det");
  const std::string in = std::string(SLITMAP_SOURCE_DIR) + "/samples/face_shell.obj";
  for (int run = 0; run < 2; ++run) {
    const std::string tag = std::to_string(run);
    RunResult q = runCli("quad " + in + " -o " + (dir / ("q" + tag + ".obj")).string() + " --quads 1500 --quiet");
    RunResult c = runCli("cage " + in + " -o " + (dir / ("c" + tag + ".obj")).string() + " --limit " +
                         (dir / ("l" + tag + ".obj")).string() + " --level 2 --quiet");
    ASSERT_EQ(q.exit_code, 0) << q.err;
    ASSERT_EQ(c.exit_code, 0) << c.err;
  }
  for (const char* f : {"q", "c", "l"})
    EXPECT_EQ(readBytes(dir / (std::string(f) + "0.obj")), readBytes(dir / (std::string(f) + "1.obj"))) << f;
}

TEST(Quad, EdgeLengthGivesThatMeanEdge) {
  // --edge-length L: the mean quad edge on the surface is L (within 10%), on a planar domain
  // with slits and on the bumpy face shell.
  for (int which = 0; which < 2; ++which) {
    auto m = mapMesh(which == 0 ? makePlanarThreeHoles(0.03) : makeFaceShell(20000, 7));
    DomainLocator loc(m.mesh, m.map);
    QuadOptions o;
    o.edge_length = which == 0 ? 0.05 : 0.02;
    const QuadMesh q = quadRemesh(m.mesh, m.map, loc, o);
    double sum = 0;
    long n = 0;
    for (const auto& f : q.quads)
      for (int k = 0; k < 4; ++k, ++n) sum += (q.points[size_t(f[size_t(k)])] - q.points[size_t(f[size_t((k + 1) % 4)])]).norm();
    EXPECT_NEAR(sum / n, o.edge_length, 0.1 * o.edge_length) << which;
  }
}

TEST(Quad, BadDensitiesAreRefused) {
  auto m = mapMesh(makePlanarThreeHoles(0.08));
  DomainLocator loc(m.mesh, m.map);
  QuadOptions o;
  o.quads = -5;
  EXPECT_THROW(quadRemesh(m.mesh, m.map, loc, o), InputError);
  o.quads = 1000000000;
  EXPECT_THROW(quadRemesh(m.mesh, m.map, loc, o), InputError);
  auto dir = tempDir("quad_cli");
  for (const char* args : {"--quads 0", "--edge-length -1", "--quads 1000000000", "--quads 10 --edge-length 0.1",
                           "--grade -1", "--grade 5", "--grade x", "--adapt yes", "--adapt", "--max-edge 0",
                           "--max-edge -2", "--max-edge nan", "--max-edge x", "--max-edge 0.1 --adapt none"}) {
    RunResult r = runCli("quad " + std::string(SLITMAP_SOURCE_DIR) + "/samples/planar_three_holes.obj -o " +
                         (dir / "q.obj").string() + " --quiet " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "q.obj"));
  }
  for (const char* args : {"--quads 0", "--quads -3", "--grade 9", "--grade abc", "--level 7", "--adapt 1", "--max-edge -1"}) {
    RunResult r = runCli("cage " + std::string(SLITMAP_SOURCE_DIR) + "/samples/planar_three_holes.obj -o " +
                         (dir / "c.obj").string() + " --quiet " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "c.obj"));
  }
  // An unmappable mesh (one triangle: no vertex to puncture) is refused by name, no output.
  writeText(dir / "tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  for (const char* cmd : {"quad", "cage"}) {
    const std::string out = (dir / (std::string(cmd) + ".obj")).string();
    RunResult r = runCli(std::string(cmd) + " " + (dir / "tri.obj").string() + " -o " + out + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("tri.obj"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out));
  }
}

TEST(Quad, CorpusScansGiveManifoldUnflippedQuads) {
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  for (const char* f : {"stanford_bun_zipper.ply", "ict_face_head_derived.obj", "camelhead.off", "laurana50k_vcolor.ply",
                        "beetle.off", "igea.ply"}) {
    const MapResult r = mapCorpus(f);
    DomainLocator loc(r.surface.clean.mesh, r.map);
    QuadOptions o;
    o.poles = r.surface.topology.poles;
    for (long density : {2000L, 8000L}) {
    o.quads = density;
    QuadMesh q = quadRemesh(r.surface.clean.mesh, r.map, loc, o);
    QuadQuality qq = measureQuads(q, r.surface.clean.mesh, loc);
    std::printf("%-28s %6ld quads, irregular %ld (slits %zu), angles %.1f/%.1f/%.1f, flipped %ld, degenerate %ld, "
                "RMS %.2e Hausdorff %.2e\n",
                f, qq.quads, qq.irregular_vertices, r.surface.topology.loops.size() - 2, qq.angle_min, qq.angle_mean,
                qq.angle_max, qq.flipped, qq.degenerate, qq.rms_distance, qq.hausdorff);
    EXPECT_EQ(qq.nonmanifold, 0) << f;
    // Slit ends (two per slit) and the four corners of each pole cap, plus at most two per
    // corner template where the grid is refined (the bunny); holes kept, punctures closed.
    const long poles = long(r.surface.topology.poles.size()), slits = long(r.surface.topology.loops.size()) - 2;
    if (q.adapt.adapted) {
      EXPECT_GE(qq.irregular_vertices, 2 * slits + 4 * poles) << f;
      EXPECT_LE(qq.irregular_vertices, 2 * slits + 4 * poles + 2 * q.adapt.turns) << f;
    } else {
      EXPECT_EQ(qq.irregular_vertices, 2 * slits + 4 * poles) << f;
    }
    EXPECT_EQ(q.adapt.adapted, std::string(f) == "stanford_bun_zipper.ply") << f << " spread " << q.adapt.spread_before;
    EXPECT_EQ(boundaryLoopCount(q), long(r.surface.topology.loops.size()) - poles) << f;
    EXPECT_EQ(qq.flipped, 0) << f << " at " << density;
    EXPECT_EQ(qq.degenerate, 0) << f << " at " << density;
    }
  }
}

TEST(Quad, LocalRefinementBringsTheBunnyOntoTheScan) {
  // The bunny's conformal map crushes its body and ears: square quads there span a large part
  // of the surface (max deviation 0.12 of the diagonal at 8000 quads). Local refinement puts
  // quads where they miss the surface. The bars (QuadriFlow's max 3.1e-2, RMS 8e-4,
  // at most 40 irregular vertices, corner angles >= 25 deg) are measured against QuadriFlow
  // by tools/bench_quad.sh (nearest-point distances); here the same properties by the
  // remesher's own measure (along the normal at the same slit coordinates).
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  const MapResult r = mapCorpus("stanford_bun_zipper.ply");
  const TriMesh& M = r.surface.clean.mesh;
  DomainLocator loc(M, r.map);
  QuadOptions o;
  o.quads = 8000;
  o.poles = r.surface.topology.poles;
  const QuadRemeshResult rr = quadRemeshFewestFlips(M, r.map, loc, o, kAutoQuadGradings);
  const QuadMesh& q = rr.quads;
  const QuadQuality& qq = rr.quality;
  o.adapt = QuadOptions::Adapt::None;
  const QuadMesh plain = quadRemesh(M, r.map, loc, o);
  const QuadQuality pq = measureQuads(plain, M, loc);
  std::printf("bunny 8000: adapted %ld quads, irregular %ld (turns %ld), angle %.1f, aspect %.2f, RMS %.2e max %.2e; "
              "tensor grid RMS %.2e max %.2e; spread %.1f -> %.1f\n",
              qq.quads, qq.irregular_vertices, q.adapt.turns, qq.angle_min, qq.aspect_mean, qq.rms_distance, qq.hausdorff,
              pq.rms_distance, pq.hausdorff, q.adapt.spread_before, q.adapt.spread_after);
  ASSERT_TRUE(q.adapt.adapted);
  EXPECT_NEAR(double(qq.quads), 8000.0, 400.0);
  EXPECT_LT(qq.hausdorff, 0.3 * pq.hausdorff);
  EXPECT_LT(qq.rms_distance, 0.85 * pq.rms_distance);
  EXPECT_LE(qq.irregular_vertices, 40);
  EXPECT_GE(qq.angle_min, 25.0);
  EXPECT_EQ(qq.flipped, 0);
  EXPECT_EQ(qq.nonmanifold, 0);
  EXPECT_EQ(qq.degenerate, 0);
  EXPECT_EQ(boundaryLoopCount(q), long(r.surface.topology.loops.size()));
  // Deterministic.
  o.adapt = QuadOptions::Adapt::Auto;
  const QuadRemeshResult again = quadRemeshFewestFlips(M, r.map, loc, o, kAutoQuadGradings);
  EXPECT_EQ(again.quads.quads, q.quads);
  EXPECT_EQ(again.quads.points, q.points);
}

TEST(Quad, MaxEdgeRefinesLongQuads) {
  // --max-edge L: quads longer than L are split (up to 16x), so the long tail goes; the
  // result stays manifold with its holes.
  auto m = mapMesh(makeFaceShell(20000, 7));
  DomainLocator loc(m.mesh, m.map);
  QuadOptions o;
  o.quads = 600;
  o.adapt = QuadOptions::Adapt::None;
  const QuadMesh plain = quadRemesh(m.mesh, m.map, loc, o);
  o.adapt = QuadOptions::Adapt::Auto;
  o.max_edge = 0.5 * plain.adapt.edge_p95_before;
  const QuadMesh q = quadRemesh(m.mesh, m.map, loc, o);
  const QuadQuality qq = measureQuads(q, m.mesh, loc);
  EXPECT_TRUE(q.adapt.adapted);
  EXPECT_GT(q.adapt.refined, 0);
  double longest = 0;
  for (size_t f = 0; f < q.grid_quads; ++f)
    for (int k = 0; k < 4; ++k)
      longest = std::max(longest, (q.points[size_t(q.quads[f][size_t(k)])] - q.points[size_t(q.quads[f][size_t((k + 1) % 4)])]).norm());
  EXPECT_LT(q.adapt.edge_p95_after, q.adapt.edge_p95_before);
  EXPECT_LE(longest, 1.5 * o.max_edge);  // a refined square's sides: at most its longest/diagonal bound
  EXPECT_EQ(qq.nonmanifold, 0);
  EXPECT_EQ(qq.flipped, 0);
  EXPECT_EQ(boundaryLoopCount(q), boundaryLoopCount(plain));
}

TEST(Quad, CrowdedScansGetUnflippedQuadsByGrading) {
  // Where a square quad would span a fold of a crowded map (range scans with many holes,
  // genus-3 cuts), the automatic choice grades rows and columns onto it: no flipped quads.
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  for (const char* f : {"meshlab_rangemap_lato000.ply", "ycb_scissors/textured_simple_reoriented.obj", "plane_holes.obj",
                        "stanford_bun_zipper_res2.ply", "ogre.obj"}) {
    const MapResult r = mapCorpus(f);
    DomainLocator loc(r.surface.clean.mesh, r.map);
    QuadOptions o;
    o.poles = r.surface.topology.poles;
    for (long density : {2000L, 8000L}) {
      o.quads = density;
      const QuadRemeshResult rr = quadRemeshFewestFlips(r.surface.clean.mesh, r.map, loc, o, kAutoQuadGradings);
      std::printf("%-28s %6ld quads, grading %.1f, flipped %ld, angles %.1f/%.1f\n", f, rr.quality.quads, rr.grading,
                  rr.quality.flipped, rr.quality.angle_min, rr.quality.angle_max);
      EXPECT_EQ(rr.quality.flipped, 0) << f << " at " << density;
      EXPECT_EQ(rr.quality.nonmanifold, 0) << f << " at " << density;
    }
  }
}

#include "slitmap/cage/cage.h"

namespace {
// Reads the cage OBJ slitmap wrote (v and 4-index f lines).
void readCage(const std::string& path, std::vector<Eigen::Vector3d>& P, std::vector<std::array<int, 4>>& F) {
  std::istringstream in(readBytes(path));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string k;
    ss >> k;
    if (k == "v") { Eigen::Vector3d p; ss >> p.x() >> p.y() >> p.z(); P.push_back(p); }
    else if (k == "f") { std::array<int, 4> f; for (auto& i : f) { ss >> i; --i; } F.push_back(f); }
  }
}
}  // namespace

TEST(Cage, FittingBringsTheLimitSurfaceOntoTheCylinder) {
  auto m = mapMesh(meshCylinder(1.0, 2.0, 0.05));
  DomainLocator loc(m.mesh, m.map);
  QuadOptions o;
  o.quads = 500;
  QuadMesh q = quadRemesh(m.mesh, m.map, loc, o);
  Cage c = buildCage(m.mesh, m.map, loc, q, CageOptions{});
  std::printf("cylinder cage: fitted RMS %.2e max %.2e, unfitted RMS %.2e max %.2e, residual %.1e\n", c.fitted.rms, c.fitted.max,
              c.unfitted.rms, c.unfitted.max, c.solve_residual);
  EXPECT_LT(c.fitted.rms * 5, c.unfitted.rms);
  EXPECT_LT(c.fitted.rms, 1e-3);
  EXPECT_LT(c.solve_residual, 1e-10);
}

TEST(Cage, ClosedSurfaceGivesAClosedLimitSurface) {
  // The capped quad mesh of a sphere as a cage: the fitted limit surface is closed (every
  // tessellation edge shared by two triangles once coincident points are merged) and fits.
  auto m = mapMesh(meshSphere(1.0, 4));
  DomainLocator loc(m.mesh, m.map);
  QuadOptions o;
  o.quads = 1000;
  o.poles = m.topo.poles;
  Cage c = buildCageChoosingGrading(m.mesh, m.map, loc, o, kDefaultCageGradings, CageOptions{});
  std::printf("sphere cage: %zu faces, grading %.0f, fitted RMS %.2e max %.2e, unfitted RMS %.2e max %.2e\n",
              c.quads.quads.size(), c.grading, c.fitted.rms, c.fitted.max, c.unfitted.rms, c.unfitted.max);
  EXPECT_EQ(c.grading, 0.0);  // smooth: the square quads fit better
  EXPECT_LT(c.fitted.rms * 5, c.unfitted.rms);
  // The cap corners are extraordinary vertices: the patch-table path (Gregory end caps)
  // agrees with the limit stencils there too.
  const CageDeviation by_patches = limitDeviationByPatches(c.quads, c.points, m.mesh, loc);
  EXPECT_NEAR(by_patches.rms, c.fitted.rms, 1e-4 * c.fitted.rms);
  EXPECT_NEAR(by_patches.max, c.fitted.max, 1e-4 * c.fitted.max);
  const Tessellation T = limitTessellation(c.quads, c.points, 2);
  // Merge points closer than 1e-6 (cells of that size, searching the 27 around each point).
  std::map<std::array<long, 3>, std::vector<int>> cells;
  std::vector<int> id(T.points.size());
  int reps = 0;
  for (size_t i = 0; i < T.points.size(); ++i) {
    const Eigen::Vector3d& x = T.points[i];
    const std::array<long, 3> c{std::lround(x.x() * 1e6), std::lround(x.y() * 1e6), std::lround(x.z() * 1e6)};
    id[i] = -1;
    for (long dx = -1; dx <= 1 && id[i] < 0; ++dx)
      for (long dy = -1; dy <= 1 && id[i] < 0; ++dy)
        for (long dz = -1; dz <= 1 && id[i] < 0; ++dz) {
          auto it = cells.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == cells.end()) continue;
          for (int j : it->second)
            if ((T.points[size_t(j)] - x).norm() < 1e-6) { id[i] = id[size_t(j)]; break; }
        }
    if (id[i] < 0) id[i] = reps++;
    cells[c].push_back(int(i));
  }
  std::map<std::pair<int, int>, int> edges;
  for (const auto& t : T.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = id[size_t(t[size_t(k)])], b = id[size_t(t[size_t((k + 1) % 3)])];
      if (a != b) ++edges[std::minmax(a, b)];
    }
  long open = 0;
  for (const auto& [e, n] : edges) open += n == 1 ? 1 : 0;
  EXPECT_EQ(open, 0);
  for (const auto& p : T.points) EXPECT_NEAR(p.norm(), 1.0, 0.01);
  // The written limit OBJ is that closed surface as one mesh (no welding needed to read it).
  auto dir = tempDir("closed_limit");
  writeLimitObj((dir / "limit.obj").string(), c.quads, c.points, 2, m.map.log_rho);
  const CleanMesh read = cleanMesh(readMesh((dir / "limit.obj").string()));
  EXPECT_EQ(boundaryLoops(read.mesh).size(), 0u);
  EXPECT_EQ(eulerCharacteristic(read.mesh), 2);
}

TEST(Cage, WrittenCageReproducesTheReportedDeviation) {
  // Round trip through OpenSubdiv: the cage written as OBJ, read back, evaluated again.
  auto dir = tempDir("cage_rt");
  auto m = mapMesh(makeFaceShell(6000, 7));
  DomainLocator loc(m.mesh, m.map);
  QuadOptions o;
  o.quads = 800;
  QuadMesh q = quadRemesh(m.mesh, m.map, loc, o);
  Cage c = buildCage(m.mesh, m.map, loc, q, CageOptions{});
  writeCageObj((dir / "cage.obj").string(), c.quads, c.points);
  std::vector<Eigen::Vector3d> P;
  std::vector<std::array<int, 4>> F;
  readCage((dir / "cage.obj").string(), P, F);
  ASSERT_EQ(P.size(), c.points.size());
  ASSERT_EQ(F.size(), c.quads.quads.size());
  for (size_t i = 0; i < F.size(); ++i) EXPECT_EQ(F[i], c.quads.quads[i]);
  const CageDeviation again = limitDeviation(c.quads, P, m.mesh, loc);
  EXPECT_NEAR(again.rms, c.fitted.rms, 1e-12);
  EXPECT_NEAR(again.max, c.fitted.max, 1e-12);
  // And through the other OpenSubdiv evaluation path: Far::PatchTable + Far::PatchMap in
  // double precision (the limit stencils carry float weights: agreement to float precision).
  const CageDeviation by_patches = limitDeviationByPatches(c.quads, P, m.mesh, loc);
  std::printf("round trip: stencils RMS %.9e max %.9e, patch table RMS %.9e max %.9e\n", again.rms, again.max,
              by_patches.rms, by_patches.max);
  EXPECT_NEAR(by_patches.rms, c.fitted.rms, 1e-4 * c.fitted.rms);
  EXPECT_NEAR(by_patches.max, c.fitted.max, 1e-4 * c.fitted.max);
  EXPECT_LT(c.fitted.rms, c.unfitted.rms);
  writeLimitObj((dir / "limit.obj").string(), c.quads, c.points, 2, m.map.log_rho);
  EXPECT_TRUE(std::filesystem::exists(dir / "limit.obj"));
}
