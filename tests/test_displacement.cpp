// Displacement maps on the cage's limit surface (displace stage): the nearest-point and
// ray queries the checker rests on against brute force, the limit evaluator against
// OpenSubdiv's stencils, the rebuilt surface against the scan, the written EXR, the
// determinism of the outputs and the refused flags.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <random>

#include "slitmap/displace/displacement_map.h"
#include "slitmap/displace/surface_distance.h"
#include "slitmap/image/image_io.h"
#include "slitmap/io/generate.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/jobs/cage_job.h"
#include "fuzz/distance_properties.h"
#include "test_util.h"

namespace slitmap {
namespace {

using test::corpus;
using test::haveCorpus;
using test::readBytes;
using test::runCli;
using test::tempDir;

const std::string kSample = std::string(SLITMAP_SOURCE_DIR) + "/samples/face_shell.obj";

TEST(SurfaceDistance, ClosestPointOnTriangleIsNoFartherThanAnyPointOfIt) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(-1, 1), B(0, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d a(U(rng), U(rng), U(rng)), b(U(rng), U(rng), U(rng)), c(U(rng), U(rng), U(rng));
    const Eigen::Vector3d q = 2 * Eigen::Vector3d(U(rng), U(rng), U(rng));
    const Eigen::Vector3d x = closestPointOnTriangle(q, a, b, c);
    // x lies in the triangle: its barycentrics are >= 0 and sum to 1.
    Eigen::Matrix<double, 3, 2> E;
    E << b - a, c - a;
    const Eigen::Vector2d w = E.colPivHouseholderQr().solve(x - a);
    EXPECT_GE(w.minCoeff(), -1e-9);
    EXPECT_LE(w.sum(), 1 + 1e-9);
    EXPECT_LT((a + E * w - x).norm(), 1e-9);
    for (int k = 0; k < 50; ++k) {
      double s = B(rng), t = B(rng);
      if (s + t > 1) {
        s = 1 - s;
        t = 1 - t;
      }
      EXPECT_LE((q - x).norm(), (q - (a + s * (b - a) + t * (c - a))).norm() + 1e-12);
    }
  }
}

TEST(SurfaceDistance, BvhQueriesMatchBruteForce) {
  const SourceMesh S = meshSphere(1.0, 3);
  const TriangleBvh bvh(S.positions, S.triangles);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(-1.5, 1.5);
  for (int k = 0; k < 500; ++k) {
    const Eigen::Vector3d q(U(rng), U(rng), U(rng));
    double best = 1e300;
    for (const auto& t : S.triangles)
      best = std::min(best, (q - closestPointOnTriangle(q, S.positions[size_t(t[0])], S.positions[size_t(t[1])],
                                                        S.positions[size_t(t[2])])).norm());
    EXPECT_NEAR(bvh.closest(q).distance, best, 1e-12);
    // The line through q along a random direction: the smallest |h| of all triangle hits.
    const Eigen::Vector3d d = Eigen::Vector3d(U(rng), U(rng), U(rng)).normalized();
    double h_brute = 1e300;
    for (const auto& t : S.triangles) {
      const Eigen::Vector3d a = S.positions[size_t(t[0])], e1 = S.positions[size_t(t[1])] - a, e2 = S.positions[size_t(t[2])] - a;
      Eigen::Matrix3d M;
      M << e1, e2, -d;
      const Eigen::Vector3d x = M.colPivHouseholderQr().solve(q - a);  // a + x0 e1 + x1 e2 = q + x2 d
      if (x[0] >= 0 && x[1] >= 0 && x[0] + x[1] <= 1 && std::abs(x[2]) < std::abs(h_brute)) h_brute = x[2];
    }
    double h = 0;
    const bool hit = bvh.nearestLineHit(q, d, 10.0, h);
    ASSERT_EQ(hit, h_brute < 1e299);
    if (hit) {
      EXPECT_NEAR(std::abs(h), std::abs(h_brute), 1e-9);
    }
  }
}

TEST(SurfaceDistance, FuzzFindingsKeepTheirProperties) {
  // Inputs fuzz_distance found (tests/fuzz/regressions/distance), and its seeds' shapes.
  int cases = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(SLITMAP_SOURCE_DIR) + "/tests/fuzz/regressions/distance")) {
    const std::string bytes = readBytes(e.path());
    const char* what = fuzz::distanceViolation(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    EXPECT_EQ(what, nullptr) << e.path() << ": " << (what ? what : "");
    ++cases;
  }
  EXPECT_GE(cases, 1);
}

// The cage job on the sample with a small map, once per test binary.
struct SampleRun {
  CageRequest request;
  CageJobResult result;
};

const SampleRun& sampleRun(DisplacementMode mode) {
  static std::map<DisplacementMode, SampleRun> runs;
  auto it = runs.find(mode);
  if (it != runs.end()) return it->second;
  SampleRun& s = runs[mode];
  s.request.map.input = kSample;
  s.request.quads.quads = 300;
  s.request.displacement = true;
  s.request.displace.mode = mode;
  s.request.atlas.size = 512;
  Progress progress(true);
  s.result = runCage(s.request, progress);
  return s;
}

TEST(Displacement, LimitSurfaceAgreesWithOpenSubdivStencils) {
  const CageJobResult& r = sampleRun(DisplacementMode::Vector).result;
  const LimitSurface limit(r.cage.quads, r.cage.points);
  const Tessellation T = limitTessellation(r.cage.quads, r.cage.points, 2);
  double diag = 0, worst = 0;
  for (const auto& p : T.points) diag = std::max(diag, p.norm());
  const int n = 5;
  for (size_t k = 0; k < T.points.size(); ++k) {
    const int f = int(k / size_t(n * n)), i = int(k % size_t(n * n)) / n, j = int(k % size_t(n * n)) % n;
    Eigen::Vector3d P, Ps, Pt;
    limit.evaluate(f, i / 4.0, j / 4.0, P, &Ps, &Pt);
    worst = std::max(worst, (P - T.points[k]).norm());
    EXPECT_GT(Ps.cross(Pt).norm(), 0);
  }
  std::printf("patch-table vs limit-stencil points: max %.2e of the radius\n", worst / diag);
  EXPECT_LT(worst, 1e-5 * diag);  // the stencils are float
}

TEST(Displacement, RebuiltSurfaceIsTenTimesCloserToTheScanThanTheLimit) {
  for (DisplacementMode mode : {DisplacementMode::Vector, DisplacementMode::Normal}) {
    const CageJobResult& r = sampleRun(mode).result;
    const ReconstructionError& d = r.displaced_error;
    std::printf("%s: rebuilt RMS %.2e Hausdorff %.2e, limit alone RMS %.2e Hausdorff %.2e\n",
                displacementModeName(mode).c_str(), d.rms, d.hausdorff, r.limit_error.rms, r.limit_error.hausdorff);
    EXPECT_LT(d.rms, 0.1 * r.limit_error.rms);
    EXPECT_LT(d.rms, 1e-4);
    EXPECT_LT(d.hausdorff, 0.5 * r.limit_error.hausdorff);
    EXPECT_EQ(r.displacement.image.channels, mode == DisplacementMode::Vector ? 3 : 1);
    EXPECT_EQ(r.displacement.image.width, r.layout.width);
    EXPECT_GT(r.displacement.coverage, 0.99);
  }
  // The same map baked in the conformal layout rebuilds worse: the even layout is what
  // spreads the map's texels over the surface.
  SampleRun conformal;
  conformal.request = sampleRun(DisplacementMode::Vector).request;
  conformal.request.atlas.layout = LayoutKind::Conformal;
  Progress progress(true);
  conformal.result = runCage(conformal.request, progress);
  EXPECT_GT(conformal.result.displaced_error.rms, 1.5 * sampleRun(DisplacementMode::Vector).result.displaced_error.rms);
}

TEST(Displacement, CliWritesTheSameMapAtAnyThreadCountAndReadsBackBitForBit) {
  const auto dir = tempDir("disp_cli");
  std::string exr[2], cage[2];
  for (int t = 1; t <= 2; ++t) {
    const std::string tag = std::to_string(t);
    exr[t - 1] = (dir / ("d" + tag + ".exr")).string();
    cage[t - 1] = (dir / ("c" + tag + ".obj")).string();
    const test::RunResult r = runCli("cage " + kSample + " -o " + cage[t - 1] + " --quads 300 --size 512 --displacement " +
                                     exr[t - 1] + " --threads " + tag + " --json " + (dir / ("j" + tag + ".json")).string() +
                                     " --displaced " + (dir / ("s" + tag + ".obj")).string() + " --quiet");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(readBytes(exr[0]), readBytes(exr[1]));
  EXPECT_EQ(readBytes(cage[0]), readBytes(cage[1]));
  EXPECT_EQ(readBytes(dir / "s1.obj"), readBytes(dir / "s2.obj"));
  // The file holds the library's bake exactly (32-bit float), and the report its measure.
  const Image img = readImageRaw(exr[0]);
  const DisplacementMap& mem = sampleRun(DisplacementMode::Vector).result.displacement;
  ASSERT_EQ(img.width, mem.image.width);
  ASSERT_EQ(img.channels, 3);
  EXPECT_EQ(img.pixels, mem.image.pixels);
  const auto j = nlohmann::json::parse(readBytes(dir / "j1.json"));
  EXPECT_DOUBLE_EQ(j["cage"]["displaced_rms"].get<double>(), sampleRun(DisplacementMode::Vector).result.displaced_error.rms);
  EXPECT_EQ(j["cage"]["displacement"]["mode"], "vector");
  // The cage OBJ carries the atlas UVs: one vt per face corner, all inside the image.
  const std::string obj = readBytes(cage[0]);
  size_t vt = 0, pos = 0;
  while ((pos = obj.find("\nvt ", pos)) != std::string::npos) ++vt, ++pos;
  EXPECT_EQ(vt, 4 * sampleRun(DisplacementMode::Vector).result.cage.quads.quads.size());
  // slitmap diff compares two maps in their own units: identical, then a cage of 200 faces
  // (the same atlas): differences up to a few hundredths of the sample's size.
  EXPECT_EQ(runCli("diff " + exr[0] + " " + exr[1]).exit_code, 0);
  const std::string other = (dir / "d200.exr").string();
  ASSERT_EQ(runCli("cage " + kSample + " -o " + (dir / "c200.obj").string() + " --quads 200 --size 512 --displacement " + other +
                   " --quiet").exit_code, 0);
  const test::RunResult diff = runCli("diff " + exr[0] + " " + other + " --fail-above 0.001");
  EXPECT_EQ(diff.exit_code, 1) << diff.out << diff.err;
  EXPECT_NE(diff.out.find("over 0.001"), std::string::npos) << diff.out;
}

TEST(Displacement, BadFlagsExitTwoWithOneLineAndNoOutput) {
  const auto dir = tempDir("disp_bad");
  const std::string out = (dir / "c.obj").string();
  const std::string d_exr = (dir / "d.exr").string();
  for (const std::string& flags : std::vector<std::string>{"--displacement " + (dir / "d.exr").string() + " --displacement-mode sideways",
                                  "--displacement " + (dir / "d.png").string(), "--size 512",
                                  "--displacement-mode normal", "--displaced " + (dir / "s.obj").string(),
                                  "--displacement " + (dir / "d.exr").string() + " --size 8",
                                  "--displacement " + (dir / "d.exr").string() + " --layout wavy",
                                  "--displacement " + (dir / "d.exr").string() + " --slit-gap -1"}) {
    const test::RunResult r = runCli("cage " + kSample + " -o " + out + " --quads 100 " + flags + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << flags;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << flags;
    EXPECT_FALSE(std::filesystem::exists(dir / "d.exr")) << flags;
  }
}

// RMS distance of a written mesh's vertices to the sample scan, relative to its diagonal.
double vertexRmsToSample(const std::string& file) {
  const SourceMesh scan = readMesh(kSample), m = readMesh(file);
  const TriangleBvh bvh(scan.positions, scan.triangles);
  double s2 = 0;
  for (const auto& p : m.positions) s2 += std::pow(bvh.closest(p).distance, 2);
  Eigen::Vector3d lo = scan.positions[0], hi = lo;
  for (const auto& p : scan.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return std::sqrt(s2 / double(m.positions.size())) / (hi - lo).norm();
}

TEST(Displacement, RunAndExportWriteTheDisplacedLimitAsValidGltf) {
  const auto dir = tempDir("disp_run");
  const test::RunResult r = runCli("run " + kSample + " -o " + (dir / "run").string() +
                                   " --quads 300 --size 512 --displacement --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"displacement.exr", "cage.obj", "model_limit.glb"}) EXPECT_TRUE(std::filesystem::exists(dir / "run" / f)) << f;
  const auto j = nlohmann::json::parse(readBytes(dir / "run" / "report.json"));
  EXPECT_LT(j["limit"]["displaced_rms"].get<double>(), 0.1 * j["limit"]["limit_only_error"]["rms"].get<double>());
  // export --displaced against the plain limit export, measured on the written GLBs.
  const std::string plain = (dir / "limit.glb").string(), displaced = (dir / "displaced.glb").string();
  ASSERT_EQ(runCli("export " + kSample + " -o " + plain + " --surface limit --quads 300 --size 512 --quiet").exit_code, 0);
  ASSERT_EQ(runCli("export " + kSample + " -o " + displaced + " --surface limit --displaced --quads 300 --size 512 --quiet").exit_code, 0);
  const double rms_plain = vertexRmsToSample(plain), rms_displaced = vertexRmsToSample(displaced);
  std::printf("GLB vertices to the scan: limit %.2e, displaced limit %.2e\n", rms_plain, rms_displaced);
  // (the map is baked with the atlas's slit gap although the GLB keeps the exact layout:
  // 17x here; without the gap texels at a slit mixed its two rims and it was 9x)
  EXPECT_LT(rms_displaced, 0.1 * rms_plain);
  for (const std::string& f : {displaced, (dir / "run" / "model_limit.glb").string()}) {
    const std::string cmd = "node " + std::string(SLITMAP_SOURCE_DIR) + "/tools/clients/validate.mjs " + f + " > " + f + ".json 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << readBytes(f + ".json");
    EXPECT_NE(readBytes(f + ".json").find("\"errors\":0,\"warnings\":0"), std::string::npos) << readBytes(f + ".json");
  }
  // Refused: --displaced on another surface, a mode without the map.
  for (const std::string& bad : {"export " + kSample + " -o " + (dir / "x.glb").string() + " --displaced",
                                 "export " + kSample + " -o " + (dir / "x.glb").string() + " --surface limit --displacement-mode normal",
                                 "run " + kSample + " -o " + (dir / "x").string() + " --displacement-mode normal"}) {
    const test::RunResult b = runCli(bad + " --quiet");
    EXPECT_EQ(b.exit_code, 2) << bad;
    EXPECT_FALSE(std::filesystem::exists(dir / "x.glb"));
    EXPECT_FALSE(std::filesystem::exists(dir / "x"));
  }
}

TEST(Displacement, CorpusScansRebuiltBelowATenThousandthOfTheDiagonal) {
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not present: corpus displacement skipped";
  // The setting: 2000 cage faces, a 2048 map (vector, even layout).
  for (const char* mesh : {"ict_face_head_derived.obj", "stanford_bun_zipper.ply"}) {
    CageRequest req;
    req.map.input = corpus(mesh);
    req.quads.quads = 2000;
    req.displacement = true;
    Progress progress(true);
    const CageJobResult r = runCage(req, progress);
    std::printf("%s: rebuilt RMS %.2e Hausdorff %.2e (to scan max %.2e, from scan max %.2e); limit alone RMS %.2e\n", mesh,
                r.displaced_error.rms, r.displaced_error.hausdorff, r.displaced_error.max_to_scan, r.displaced_error.max_from_scan,
                r.limit_error.rms);
    EXPECT_LE(r.displaced_error.rms, 1e-4) << mesh;
    EXPECT_LT(r.displaced_error.rms, 0.1 * r.limit_error.rms) << mesh;
  }
}

}  // namespace
}  // namespace slitmap
