// The even layout (stretch-optimized slit domain): exact levels, one level per slit, no
// flipped triangle, periodic U, efficiency measured independently from the written atlas.obj
// (its own L2 code, through dP/dU and dP/dV), better than the conformal layout, determinism,
// bad --layout values.
#include <Eigen/Geometry>
#include <cmath>
#include <nlohmann/json.hpp>

#include "map_fixture.h"
#include "slitmap/jobs/atlas_job.h"
#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"
#include "test_util.h"

using namespace slitmap;
using namespace slitmap::test;
namespace fs = std::filesystem;

namespace {

// Sander's normalized L2 stretch and efficiency of a triangle soup with corner UVs, written
// here from the texture -> surface derivatives (not uv_stretch.cpp's surface -> texture
// Jacobian): L2(T)^2 = (|dP/ds|^2 + |dP/dt|^2) / 2 in texel units.
struct Measured {
  double l2 = 0, efficiency = 0;
  long flipped = 0;
};
Measured measure(const std::vector<Eigen::Vector3d>& pos, const std::vector<std::array<int, 3>>& tri,
                 const std::vector<std::array<Eigen::Vector2d, 3>>& uv, double W, double H) {
  double a3 = 0, at = 0, l2 = 0;
  Measured m;
  for (size_t f = 0; f < tri.size(); ++f) {
    const Eigen::Vector3d P0 = pos[size_t(tri[f][0])], P1 = pos[size_t(tri[f][1])], P2 = pos[size_t(tri[f][2])];
    const Eigen::Vector2d t0(uv[f][0].x() * W, uv[f][0].y() * H), t1(uv[f][1].x() * W, uv[f][1].y() * H),
        t2(uv[f][2].x() * W, uv[f][2].y() * H);
    const Eigen::Vector2d d1 = t1 - t0, d2 = t2 - t0;
    const double det = d1.x() * d2.y() - d1.y() * d2.x();
    if (det <= 0) {
      ++m.flipped;
      continue;
    }
    const Eigen::Vector3d e1 = P1 - P0, e2 = P2 - P0;
    const Eigen::Vector3d Ps = (e1 * d2.y() - e2 * d1.y()) / det, Pt = (e2 * d1.x() - e1 * d2.x()) / det;
    const double area3 = 0.5 * e1.cross(e2).norm();
    a3 += area3;
    at += 0.5 * det;
    l2 += area3 * 0.5 * (Ps.squaredNorm() + Pt.squaredNorm());
  }
  m.l2 = std::sqrt(l2 / a3) * std::sqrt(at / a3);
  m.efficiency = at / (W * H) / (m.l2 * m.l2);
  return m;
}

AtlasRequest request(const std::string& mesh, const std::string& out, LayoutKind kind) {
  AtlasRequest req;
  req.map.input = mesh;
  req.out_dir = out;
  req.layout.size = 512;
  req.layout.slit_gap_px = 0;
  req.layout.layout = kind;
  req.bake.bakes = parseBakeList("checker");
  req.all_parts = false;  // the layout of one chart (multi-part assets: test_materials.cpp, Parts.*)
  return req;
}

// gamma_0 at V = 0, gamma_1 at V = 1, each slit one level of its own strictly between, exactly.
template <class Mapped>
void expectExactLevels(const Mapped& m, const AtlasLayout& L) {
  for (size_t k = 0; k < m.topo.loops.size(); ++k) {
    double lo = 1e300, hi = -1e300;
    for (auto v : m.topo.loops[k].vertices)
      for (auto h : m.mesh.vih_range(v))
        if (!m.mesh.is_boundary(h)) {
          lo = std::min(lo, L.uv[size_t(h.idx())].y());
          hi = std::max(hi, L.uv[size_t(h.idx())].y());
        }
    if (m.map.role[k] == LoopRole::Outer) {
      EXPECT_EQ(lo, 0.0);
      EXPECT_EQ(hi, 0.0);
    } else if (m.map.role[k] == LoopRole::Inner) {
      EXPECT_EQ(lo, 1.0);
      EXPECT_EQ(hi, 1.0);
    } else {
      EXPECT_EQ(lo, hi) << "slit " << k << " is not one segment";  // a level of its own, exactly
      EXPECT_GT(lo, 0.0);
      EXPECT_LT(lo, 1.0);
    }
  }
}

}  // namespace

TEST(EvenLayout, HoldsLevelsAndSlitsAndNeverFlips) {
  auto m = mapMesh(makePlanarThreeHoles(0.04));
  AtlasOptions o;
  o.size = 512;
  o.slit_gap_px = 0;
  const AtlasLayout L = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
  ASSERT_EQ(L.kind, LayoutKind::Even) << L.fallback;
  EXPECT_EQ(L.stretch.flipped, 0);
  expectExactLevels(m, L);
  // U periodic with period 1: around gamma_0 the U increments add up to exactly one period.
  const auto& outer = m.topo.loops[size_t(m.map.outer)].vertices;
  double turn = 0;
  for (size_t i = 0; i < outer.size(); ++i) {
    const auto a = outer[i], b = outer[(i + 1) % outer.size()];
    const auto h = m.mesh.find_halfedge(a, b);
    const auto g = m.mesh.is_boundary(h) ? m.mesh.opposite_halfedge_handle(h) : h;
    // the face's corners at a and b
    Eigen::Vector2d ua, ub;
    for (auto c : m.mesh.fh_range(m.mesh.face_handle(g))) {
      if (m.mesh.to_vertex_handle(c) == a) ua = L.uv[size_t(c.idx())];
      if (m.mesh.to_vertex_handle(c) == b) ub = L.uv[size_t(c.idx())];
    }
    turn += ub.x() - ua.x();
  }
  EXPECT_NEAR(std::abs(turn), 1.0, 1e-9);
  AtlasOptions oc = o;
  oc.layout = LayoutKind::Conformal;
  const AtlasLayout C = layoutAtlas(m.mesh, m.map, m.topo.loops, oc);
  std::printf("planar three holes: efficiency conformal %.4f, even %.4f\n", C.stretch.efficiency, L.stretch.efficiency);
  EXPECT_GT(L.stretch.efficiency, C.stretch.efficiency + 0.02);
  EXPECT_GT(L.stretch.efficiency, 0.7);
  EXPECT_LT(L.even.solve_residual, 1e-10);
}

TEST(EvenLayout, NewtonStepsReachALowerEnergyThanSlimAtTheSameCap) {
  // The same layout with and without the projected Newton steps, 30 iterations at most: Newton
  // takes over once SLIM slows down, and ends at a lower energy, with every level exact, no
  // flip, and an efficiency no lower.
  auto m = mapMesh(makePlanarThreeHoles(0.03));
  AtlasOptions o;
  o.size = 512;
  o.slit_gap_px = 0;
  o.even.max_iterations = 30;
  o.even.tolerance = 0;
  o.even.newton = false;
  const AtlasLayout slim = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
  o.even.newton = true;
  const AtlasLayout L = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
  ASSERT_EQ(slim.kind, LayoutKind::Even) << slim.fallback;
  ASSERT_EQ(L.kind, LayoutKind::Even) << L.fallback;
  EXPECT_EQ(slim.even.newton_iterations, 0);
  EXPECT_GT(L.even.newton_iterations, 5);
  EXPECT_EQ(L.stretch.flipped, 0);
  expectExactLevels(m, L);
  std::printf("planar three holes, 30 iterations: SLIM E %.4f efficiency %.4f; with Newton (%d steps) E %.4f efficiency %.4f\n",
              slim.even.energy, slim.stretch.efficiency, L.even.newton_iterations, L.even.energy, L.stretch.efficiency);
  EXPECT_LT(L.even.energy, slim.even.energy);
  EXPECT_GE(L.stretch.efficiency, slim.stretch.efficiency - 1e-3);
  EXPECT_LT(L.even.solve_residual, 1e-10);
}

TEST(EvenLayout, CoarseToFineKeepsLevelsAndEfficiency) {
  // The coarse-to-fine path (layout_coarsen.h) against the solve on the mesh itself: the same
  // structure exactly, no flip, nearly the same efficiency, deterministic.
  auto m = mapMesh(makePlanarThreeHoles(0.012));
  AtlasOptions o;
  o.size = 512;
  o.slit_gap_px = 0;
  o.even.coarse_faces = 0;
  const AtlasLayout fine = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
  const long target = long(m.mesh.n_faces()) / 6;
  ASSERT_GE(target, 500);
  o.even.coarse_faces = target;
  const AtlasLayout L = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
  ASSERT_EQ(fine.kind, LayoutKind::Even) << fine.fallback;
  ASSERT_EQ(L.kind, LayoutKind::Even) << L.fallback;
  EXPECT_EQ(fine.even.coarse_faces, 0);
  EXPECT_LE(L.even.coarse_faces, target);
  EXPECT_GE(L.even.coarse_faces, target - 2);
  EXPECT_EQ(L.stretch.flipped, 0);
  expectExactLevels(m, L);
  std::printf("planar three holes, %zu faces: efficiency fine %.4f, coarse-to-fine (%ld faces) %.4f, coarse level %.4f, %ld relaxed\n",
              m.mesh.n_faces(), fine.stretch.efficiency, L.even.coarse_faces, L.stretch.efficiency,
              L.even.coarse_efficiency, L.even.relaxed_vertices);
  EXPECT_GT(L.stretch.efficiency, 0.97 * fine.stretch.efficiency);
  const AtlasLayout again = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
  EXPECT_EQ(again.uv, L.uv);
}

TEST(EvenLayout, ClosedSurfaceEfficiencyFromTheWrittenAtlas) {
  // A closed sphere is punctured twice: the conformal map crowds the texels toward the two
  // punctures. The even layout, measured from atlas.obj as written, must do far better.
  auto dir = tempDir("even_sphere");
  const std::string mesh = (dir / "sphere.obj").string();
  {
    const SourceMesh s = meshSphere(1.0, 4);
    FILE* f = std::fopen(mesh.c_str(), "wb");
    ASSERT_TRUE(f);
    for (const auto& p : s.positions) std::fprintf(f, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    for (const auto& t : s.triangles) std::fprintf(f, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    std::fclose(f);
  }
  double eff[2] = {0, 0};
  int k = 0;
  for (LayoutKind kind : {LayoutKind::Conformal, LayoutKind::Even}) {
    const std::string out = (dir / layoutKindName(kind)).string();
    Progress p(true);
    const AtlasResult r = runAtlas(request(mesh, out, kind), p);
    EXPECT_EQ(r.layout.kind, kind);
    const SourceMesh w = readMesh(out + "/atlas.obj");
    std::vector<std::array<Eigen::Vector2d, 3>> uv;
    for (const auto& c : w.corner_uv) uv.push_back({c[0].cast<double>(), c[1].cast<double>(), c[2].cast<double>()});
    const Measured m = measure(w.positions, w.triangles, uv, r.layout.width, r.layout.height);
    EXPECT_EQ(m.flipped, 0);
    EXPECT_NEAR(m.efficiency, r.asset.layout.stretch.efficiency, 1e-4 * r.asset.layout.stretch.efficiency);  // the report agrees
    eff[k++] = m.efficiency;
    std::printf("sphere %s: %dx%d, L2 %.4f, efficiency %.4f\n", layoutKindName(kind).c_str(), r.layout.width,
                r.layout.height, m.l2, m.efficiency);
  }
  EXPECT_LT(eff[0], 0.5);
  EXPECT_GT(eff[1], 0.7);
}

TEST(EvenLayout, DerivedUVsFollowTheLayoutMap) {
  // layoutUV at a face's barycentric point is the interpolation of that face's exact UVs.
  auto m = mapMesh(makePlanarThreeHoles(0.05));
  AtlasOptions o;
  o.size = 256;
  const AtlasLayout L = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
  const auto f = *m.mesh.faces().begin();
  Eigen::Vector2d expect = Eigen::Vector2d::Zero();
  for (auto h : m.mesh.fh_range(f)) expect += L.uv_exact[size_t(h.idx())] / 3;
  EXPECT_LT((layoutUV(m.mesh, L, f.idx(), Eigen::Vector3d::Constant(1.0 / 3)) - expect).norm(), 1e-15);
}

TEST(EvenLayout, PowerOfTwoSides) {
  auto m = mapMesh(makePlanarThreeHoles(0.05));
  AtlasOptions o;
  o.size = 1000;
  o.power_of_two = true;
  const AtlasLayout L = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
  EXPECT_EQ(std::max(L.width, L.height), 512);
  EXPECT_EQ(L.width & (L.width - 1), 0);
  EXPECT_EQ(L.height & (L.height - 1), 0);
  EXPECT_EQ(L.stretch.flipped, 0);
}

TEST(EvenLayout, OuterAutoTakesTheBestProbedPair) {
  // --outer auto (loop_choice.h): every pair of the (here 4) loops probed once, the best one
  // mapped and laid out, the trials in the report; --outer auto with --inner is exit 2.
  auto dir = tempDir("even_auto");
  const std::string sample = std::string(SLITMAP_SOURCE_DIR) + "/samples/planar_three_holes.obj";
  const std::string json = (dir / "a.json").string();
  RunResult r = runCli("atlas " + sample + " -o " + (dir / "a").string() + " --size 256 --outer auto --json " + json);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(readBytes(json));
  const auto& trials = j["loop_choice"]["trials"];
  ASSERT_EQ(trials.size(), 6u);
  double best = -1;
  int bo = -1, bi = -1;
  for (const auto& t : trials) {
    EXPECT_GT(t["efficiency"].get<double>(), 0.0);
    if (t["efficiency"].get<double>() > best) best = t["efficiency"], bo = t["outer"], bi = t["inner"];
  }
  EXPECT_EQ(j["outer"].get<int>(), bo);
  EXPECT_EQ(j["inner"].get<int>(), bi);
  EXPECT_EQ(j["atlas"]["layout"], "even");
  EXPECT_EQ(j["atlas"]["flipped_uv"].get<long>(), 0);
  RunResult bad = runCli("atlas " + sample + " -o " + (dir / "b").string() + " --outer auto --inner 1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--outer auto"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "b"));
}

TEST(EvenLayout, CutsOpenAClosedFingerAndKeepOnlySeamsThatHelp) {
  // A ball with a long closed finger (the unit sphere, its cap z > 0.5 stretched 10x along z
  // and thinned to 0.35), punctured on the ball's equator: the finger can only be laid out
  // inside its attaching circle. --cuts 2: the first seam runs from the finger's tip and
  // is kept (the efficiency rises well above 1%); every trial is kept exactly when it beats
  // the layout before it by 1%; the written atlas is the best kept one, flip-free.
  auto dir = tempDir("even_cuts");
  SourceMesh s = meshSphere(1.0, 5);
  for (auto& p : s.positions) {
    if (p.z() > 0.5) {
      p = Eigen::Vector3d(0.35 * p.x(), 0.35 * p.y(), 0.5 + 10 * (p.z() - 0.5));
    } else if (p.z() > 0.2) {
      const double k = 0.35 + (0.5 - p.z()) / 0.3 * 0.65;
      p.x() *= k, p.y() *= k;
    }
  }
  const std::string mesh = (dir / "finger.obj").string();
  writeSourceObj(mesh, s);
  AtlasRequest req = request(mesh, (dir / "a").string(), LayoutKind::Even);
  req.map.topology.punctures = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-1, 0, 0)};
  req.auto_cuts = 2;
  Progress quiet(true);
  const AtlasResult R = runAtlas(req, quiet);
  ASSERT_FALSE(R.seam_trials.empty());
  EXPECT_LE(R.seam_trials.size(), 2u);
  EXPECT_TRUE(R.seam_trials[0].kept);
  EXPECT_GT(R.seam_trials[0].from.z(), 5.0);  // the finger's tip
  double current = R.efficiency_without_cuts;
  long kept = 0;
  for (const auto& t : R.seam_trials) {
    EXPECT_EQ(t.kept, t.efficiency > 1.01 * current);
    if (t.kept) current = t.efficiency, ++kept;
  }
  std::printf("finger: efficiency without seams %.4f, with %ld kept %.4f\n", R.efficiency_without_cuts, kept, current);
  EXPECT_GT(current, R.efficiency_without_cuts + 0.05);
  EXPECT_NEAR(R.layout.stretch.efficiency, current, 1e-12);
  long seams = 0;
  for (const auto& m : R.map.surface.topology.modifications) seams += m.kind == "seam_cut";
  EXPECT_EQ(seams, kept);
  // independently, from the written atlas.obj
  const SourceMesh w = readMesh((dir / "a" / "atlas.obj").string());
  std::vector<std::array<Eigen::Vector2d, 3>> uv(w.triangles.size());
  for (size_t f = 0; f < w.triangles.size(); ++f)
    for (int c = 0; c < 3; ++c) uv[f][size_t(c)] = w.corner_uv[f][size_t(c)].cast<double>();
  const Measured me = measure(w.positions, w.triangles, uv, R.layout.width, R.layout.height);
  EXPECT_EQ(me.flipped, 0);
  EXPECT_NEAR(me.efficiency, current, 0.02);
  RunResult bad = runCli("run " + mesh + " -o " + (dir / "r").string() + " --cuts 1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--cuts"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "r"));
  EXPECT_EQ(runCli("atlas " + mesh + " -o " + (dir / "c").string() + " --cuts 1 --layout conformal").exit_code, 2);
  EXPECT_EQ(runCli("atlas " + mesh + " -o " + (dir / "c").string() + " --cuts 17").exit_code, 2);
}

TEST(EvenLayout, BadLayoutIsExit2WithNoOutput) {
  auto dir = tempDir("even_bad");
  const std::string sample = std::string(SLITMAP_SOURCE_DIR) + "/samples/planar_three_holes.obj";
  RunResult r = runCli("atlas " + sample + " -o " + (dir / "a").string() + " --layout stretchy");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--layout"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "a"));
}

TEST(EvenLayout, CorpusScansFromTheWrittenAtlas) {
  // Efficiency recomputed from atlas.obj: a face scan solved directly, the ogre, whose
  // conformal start is crushed to 1e-9 efficiency, through the metric homotopy, and two scans
  // whose conformal map has flipped triangles (beetle 4, nefertiti 1), untangled first (they
  // fell back to the conformal layout, efficiency 4e-5 and 2e-4, before the untangler).
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  auto dir = tempDir("even_corpus");
  struct Case {
    const char* file;
    double min_efficiency;
  };
  for (const Case c : {Case{"ict_face_head_derived.obj", 0.65}, Case{"ogre.obj", 0.3}, Case{"beetle.off", 0.6},
                       Case{"nefertiti_textured.glb", 0.8}}) {
    const std::string out = (dir / std::to_string(std::hash<std::string>{}(c.file))).string();
    Progress p(true);
    const AtlasResult r = runAtlas(request(corpus(c.file), out, LayoutKind::Even), p);
    ASSERT_EQ(r.layout.kind, LayoutKind::Even) << c.file << ": " << r.layout.fallback;
    const SourceMesh w = readMesh(out + "/atlas.obj");
    std::vector<std::array<Eigen::Vector2d, 3>> uv;
    for (const auto& k : w.corner_uv) uv.push_back({k[0].cast<double>(), k[1].cast<double>(), k[2].cast<double>()});
    const Measured m = measure(w.positions, w.triangles, uv, r.layout.width, r.layout.height);
    std::printf("%s: %dx%d, L2 %.4f, efficiency %.4f, %d iterations\n", c.file, r.layout.width, r.layout.height, m.l2,
                m.efficiency, r.layout.even.iterations);
    EXPECT_EQ(m.flipped, 0) << c.file;
    EXPECT_GE(m.efficiency, c.min_efficiency) << c.file;
    // Slit gap 0: the chart is gap-free but for the pole bands of a punctured scan, whose fan
    // wedges cover half of their band.
    double band = 0;
    for (const auto& b : r.asset.layout.pole_bands) band += b.texels / r.layout.height;
    if (band == 0) {
      EXPECT_EQ(r.bake.coverage, 1.0) << c.file;
    } else {
      EXPECT_LT(r.bake.coverage, 1.0) << c.file;
      EXPECT_GE(r.bake.coverage, 1.0 - band) << c.file;
    }
  }
}
