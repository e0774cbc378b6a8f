// The real scans of ../shared/meshes (MANIFEST.md): every one maps, with exact levels,
// solver residuals and fluxes checked, and its quality printed. Fold counts are bounded by
// the numbers measured when this test was written (docs/limitations.md): the target is
// zero, and a regression above these bounds fails.
#include <cmath>

#include "slitmap/jobs/pipeline.h"
#include "test_util.h"

using namespace slitmap;

namespace {

struct CorpusCase {
  const char* file;
  long max_flipped;
  double max_qc_p95;
  const char* must_modify;  // a modification kind the pipeline must report, or ""
};

const CorpusCase kCases[] = {
    {"stanford_bun_zipper.ply", 0, 1.3, "drop_unreferenced_vertices"},
    {"laurana50k_vcolor.ply", 0, 1.3, "drop_unreferenced_vertices"},
    {"beetle.off", 4, 1.5, "weld"},
    {"ict_face_head_derived.obj", 0, 1.4, "triangulate"},
    {"camelhead.off", 0, 1.4, "puncture"},
    {"plane_holes.obj", 0, 1.6, ""},
    {"meshlab_many_small_holes.ply", 0, 3.6, "split_nonmanifold_vertices"},
    {"meshlab_rangemap_lato000.ply", 8, 1.5, "select_component"},
    {"stanford_bun_zipper_res2.ply", 0, 1.7, "drop_duplicate_faces"},
    {"ogre.obj", 0, 1.5, "select_component"},
    {"nefertiti_textured.glb", 1, 7.0, "weld"},
    {"leeperrysmith.glb", 0, 1.5, "puncture"},
    {"ycb_banana/textured_simple_reoriented.obj", 0, 1.2, "puncture"},
    {"ycb_scissors/textured_simple_reoriented.obj", 4, 1.7, "handle_cut"},
    {"igea.ply", 0, 1.2, "puncture"},
    {"fertility.off", 0, 2.4, "handle_cut"},
};

class Corpus : public ::testing::TestWithParam<CorpusCase> {};
class CorpusAmg : public ::testing::TestWithParam<CorpusCase> {};

void checkScan(const CorpusCase& c, const MapResult& r);

MapResult mapScan(const CorpusCase& c, SolverKind solver) {
  MapRequest req;
  req.input = test::corpus(c.file);
  req.map.solver = solver;
  Progress p(true);
  return runSlitMap(req, p);
}

}  // namespace

TEST_P(Corpus, MapsWithExactLevelsAndBoundedFolds) {
  const CorpusCase& c = GetParam();
  if (!test::haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  checkScan(c, mapScan(c, SolverKind::Auto));
}

// The AMG-PCG path on every scan: the same checks, and the conformal invariants within
// 1e-8 of the direct solver's (issue 11).
TEST_P(CorpusAmg, SameChecksAndFingerprintAsCholmod) {
  const CorpusCase& c = GetParam();
  if (!test::haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  const MapResult a = mapScan(c, SolverKind::Amg), d = mapScan(c, SolverKind::Cholmod);
  EXPECT_EQ(a.map.solver, "hypre-boomeramg-pcg");
  EXPECT_EQ(d.map.solver, "cholmod-supernodal");
  checkScan(c, a);
  auto maxDiff = [](const std::vector<double>& x, const std::vector<double>& y) {
    double worst = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const double diff = std::abs(x[i] - y[i]);
      worst = std::max(worst, std::min(diff, std::abs(2 * M_PI - diff)));  // offsets are angles
    }
    return worst;
  };
  const std::vector<double> fa = fingerprint(a.map), fd = fingerprint(d.map);
  ASSERT_EQ(fa.size(), fd.size());
  const double worst = maxDiff(fa, fd);
  // Where the invariants are not determined to 1e-8 by any solver (fertility: 353
  // degenerate triangles, log rho -17.5, the fold repair moves different vertices when the
  // last digits change), the bound is what CHOLMOD's own two orderings differ by.
  double bound = 1e-8, spread = 0;
  if (worst > bound) {
    MapRequest req;
    req.input = test::corpus(c.file);
    req.map.solver = SolverKind::Cholmod;
    req.map.ordering = Ordering::Metis;
    Progress p(true);
    spread = maxDiff(fingerprint(runSlitMap(req, p).map), fd);
    bound = std::max(bound, 4 * spread);
  }
  std::printf("%-44s AMG %ld iterations, fingerprint max difference to CHOLMOD %.1e (AMD vs METIS: %.1e)\n", c.file,
              a.map.iterations, worst, spread);
  EXPECT_LE(worst, bound);
}

namespace {
void checkScan(const CorpusCase& c, const MapResult& r) {
  const auto& Q = r.quality;
  std::printf("%-44s V %7zu F %7zu loops %2zu log_rho %9.4f flipped %4ld degenerate %5ld qc mean %.4f p95 %.4f "
              "angle %.4f CR %.4f residual %.1e\n",
              c.file, r.surface.clean.mesh.n_vertices(), r.surface.clean.mesh.n_faces(), r.surface.topology.loops.size(),
              r.map.log_rho, Q.flipped_triangles, Q.degenerate_triangles, Q.qc_distortion.mean, Q.qc_distortion.p95,
              Q.angle_distortion_mean, r.cauchy_riemann, std::max(r.map.residual_u, r.map.residual_v));
  EXPECT_LE(r.straightness, 1e-9);
  EXPECT_LE(std::max(r.map.residual_u, r.map.residual_v), 1e-10);
  EXPECT_LE(r.map.flux_error, 1e-8);
  EXPECT_LT(r.map.log_rho, 0);
  // 3n - 6 invariants for n >= 3 loops; the annulus (n = 2) has one, its modulus.
  const size_t n = r.surface.topology.loops.size();
  EXPECT_EQ(fingerprint(r.map).size(), n == 2 ? 1 : 3 * n - 6);
  EXPECT_LE(Q.flipped_triangles, c.max_flipped);
  EXPECT_LT(Q.qc_distortion.p95, c.max_qc_p95);
  if (*c.must_modify) {
    bool found = false;
    const auto& R = r.surface.clean.report;
    const std::string k = c.must_modify;
    for (const auto& m : r.surface.topology.modifications) found |= m.kind == k;
    found |= (k == "weld" && R.welded_vertices > 0) || (k == "drop_unreferenced_vertices" && R.unreferenced_vertices > 0) ||
             (k == "triangulate" && R.polygons_triangulated > 0) || (k == "select_component" && R.components.size() > 1) ||
             (k == "split_nonmanifold_vertices" && R.nonmanifold_vertices > 0) ||
             (k == "drop_duplicate_faces" && R.duplicate_faces > 0);
    EXPECT_TRUE(found) << "expected modification " << k;
  }
}
}  // namespace

namespace {
std::string caseName(const ::testing::TestParamInfo<CorpusCase>& info) {
  std::string n = info.param.file;
  for (auto& ch : n)
    if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
  return n;
}
}  // namespace

INSTANTIATE_TEST_SUITE_P(Scans, Corpus, ::testing::ValuesIn(kCases), caseName);
INSTANTIATE_TEST_SUITE_P(Scans, CorpusAmg, ::testing::ValuesIn(kCases), caseName);
