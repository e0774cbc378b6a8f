// The atlas: layout properties, seam continuity, coverage, the checker's squares on an
// analytic annulus, the colour round trip (PSNR against the source texture at random surface
// points), determinism and bad inputs.
#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "map_fixture.h"
#include "slitmap/atlas_job.h"
#include "slitmap/error.h"
#include "slitmap/image_io.h"
#include "test_util.h"

using namespace slitmap;
using namespace slitmap::test;
namespace fs = std::filesystem;

namespace {

AtlasResult atlas(const std::string& mesh, const std::string& out, int size, double gap, const std::string& bakes = "color") {
  AtlasRequest req;
  req.map.input = mesh;
  req.out_dir = out;
  req.layout.size = size;
  req.layout.slit_gap_px = gap;
  req.bake.bakes = parseBakeList(bakes);
  Progress p(true);
  return runAtlas(req, p);
}

// PSNR (8-bit sRGB scale) between the source texture through the source UVs and the
// atlas through the atlas UVs, at random surface points.
double roundTripPsnr(const AtlasResult& r, const std::string& atlas_png) {
  const TriMesh& M = r.map.surface.clean.mesh;
  const Image src = readColorTexture(r.map.surface.clean.texture, "test");
  const Image atl = readColorTexture({atlas_png, {}, ""}, "test");
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(0, 1);
  double se = 0;
  long n = 0;
  std::vector<double> cum;
  double total = 0;
  for (auto f : M.faces()) {
    Eigen::Vector3d p[3];
    int k = 0;
    for (auto v : M.fv_range(f)) p[k++] = toEigen(M.point(v));
    total += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    cum.push_back(total);
  }
  for (int s = 0; s < 20000; ++s) {
    const double pick = U(rng) * total;
    const int f = int(std::lower_bound(cum.begin(), cum.end(), pick) - cum.begin());
    double a = U(rng), b = U(rng);
    if (a + b > 1) { a = 1 - a; b = 1 - b; }
    const double w[3] = {1 - a - b, a, b};
    Eigen::Vector2d st(0, 0), uv(0, 0);
    int k = 0;
    for (auto h : M.fh_range(FaceHandle(f))) {
      const auto& t = M.texcoord2D(h);
      st += w[k] * Eigen::Vector2d(t[0], t[1]);
      uv += w[k] * r.layout.uv[size_t(h.idx())];
      ++k;
    }
    float c0[3], c1[3];
    sampleBilinear(src, st.x(), st.y(), Wrap::Repeat, Wrap::Repeat, c0);
    sampleBilinear(atl, uv.x(), uv.y(), Wrap::Repeat, Wrap::Clamp, c1);
    for (int c = 0; c < 3; ++c) {
      const double d = linearToSrgb(c0[c]) - linearToSrgb(c1[c]);
      se += d * d;
    }
    n += 3;
  }
  return 10 * std::log10(1.0 / (se / double(n)));
}

std::string sample(const std::string& name) { return std::string(SLITMAP_SOURCE_DIR) + "/samples/" + name; }

}  // namespace

TEST(Atlas, FaceSampleRoundTripSeamAndCoverage) {
  auto dir = tempDir("atlas_face");
  AtlasResult r = atlas(sample("face_shell.obj"), (dir / "a").string(), 2048, 4.0, "color,checker");
  EXPECT_EQ(r.color_source, "texture");
  EXPECT_EQ(r.layout.width, 2048);
  // Aspect follows the rectangle: width / height = 2 pi / -log rho.
  EXPECT_NEAR(double(r.layout.width) / r.layout.height, 2 * M_PI / -r.map.map.log_rho, 0.01);
  EXPECT_GE(r.bake.coverage, 0.99);
  EXPECT_LT(r.bake.coverage, 1.0);
  // Seamless wrap: first and last columns differ like neighbouring columns do.
  EXPECT_LT(r.bake.seam_difference, 2.0 * r.bake.adjacent_column_difference + 1e-3);
  const double psnr = roundTripPsnr(r, (dir / "a" / "color.png").string());
  std::printf("face_shell round-trip PSNR %.2f dB\n", psnr);
  EXPECT_GE(psnr, 32.0);
}

TEST(Atlas, ExactLayoutCoversEveryTexel) {
  auto dir = tempDir("atlas_gap0");
  AtlasResult r = atlas(sample("planar_three_holes.obj"), (dir / "a").string(), 512, 0.0, "checker,scale");
  EXPECT_EQ(r.bake.coverage, 1.0);
  EXPECT_EQ(r.bake.dilated_texels, 0);
  EXPECT_EQ(r.color_source, "constant");
}

TEST(Atlas, TexelsAreSquareOnAConformalAnnulus) {
  // On the annulus the slit map is log z: exactly conformal, so with the rectangle's aspect
  // a texel step in U and in V covers the same surface length everywhere.
  auto m = mapMesh(meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0, 0}, 0.4)}, 0.03));
  AtlasOptions o;
  o.size = 1024;
  o.slit_gap_px = 0;
  AtlasLayout L = layoutAtlas(m.mesh, m.map, o);
  double worst = 0;
  for (auto f : m.mesh.faces()) {
    Eigen::Vector3d P[3];
    Eigen::Vector2d T[3];
    int k = 0;
    for (auto h : m.mesh.fh_range(f)) {
      P[k] = toEigen(m.mesh.point(m.mesh.to_vertex_handle(h)));
      T[k] = Eigen::Vector2d(L.uv[size_t(h.idx())].x() * L.width, L.uv[size_t(h.idx())].y() * L.height);
      ++k;
    }
    const Eigen::Vector3d e1 = P[1] - P[0], e2 = P[2] - P[0];
    const Eigen::Vector2d t1 = T[1] - T[0], t2 = T[2] - T[0];
    const double det = t1.x() * t2.y() - t1.y() * t2.x();
    const Eigen::Vector3d dU = (e1 * t2.y() - e2 * t1.y()) / det, dV = (e2 * t1.x() - e1 * t2.x()) / det;
    worst = std::max(worst, std::abs(std::log(dU.norm() / dV.norm())));
    EXPECT_LT(std::abs(dU.normalized().dot(dV.normalized())), 0.12);  // orthogonal
  }
  std::printf("annulus texel aspect: max |log(|dP/dU| / |dP/dV|)| = %.4f\n", worst);
  EXPECT_LT(worst, 0.12);
}

TEST(Atlas, SlitGapWarpNeverFolds) {
  auto m = mapMesh(makePlanarThreeHoles(0.04));
  AtlasOptions o;
  o.size = 1024;
  o.slit_gap_px = 8;
  AtlasLayout L = layoutAtlas(m.mesh, m.map, o);
  EXPECT_EQ(measureMapQuality(m.mesh, L.uv).flipped_triangles, 0);
  // The gap opens: each side of a slit moves away from its level by up to half the gap
  // (the two sides are different vertices of the slit loop).
  double widest = 0;
  for (size_t k = 2; k < m.topo.loops.size(); ++k) {
    const double level = m.map.level[k] / m.map.log_rho;
    for (auto v : m.topo.loops[k].vertices)
      for (auto h : m.mesh.vih_range(v))
        if (!m.mesh.is_boundary(h)) widest = std::max(widest, std::abs(L.uv[size_t(h.idx())].y() - level) * L.height);
  }
  EXPECT_GT(widest, 3.0);
  EXPECT_LE(widest, 4.0 + 1e-9);
}

TEST(Atlas, DeterministicImages) {
  auto dir = tempDir("atlas_det");
  atlas(sample("face_shell.obj"), (dir / "a").string(), 256, 4.0, "color,normal");
  atlas(sample("face_shell.obj"), (dir / "b").string(), 256, 4.0, "color,normal");
  for (const char* f : {"color.png", "normal.png", "atlas.obj", "atlas.mtl"})
    EXPECT_EQ(readBytes(dir / "a" / f), readBytes(dir / "b" / f)) << f;
}

TEST(Atlas, BadInputs) {
  auto dir = tempDir("atlas_bad");
  EXPECT_THROW(parseBakeList("color,sparkle"), InputError);
  EXPECT_THROW(atlas(sample("face_shell.obj"), (dir / "a").string(), 0, 4.0), InputError);
  EXPECT_THROW(atlas(sample("face_shell.obj"), (dir / "a").string(), 100000, 4.0), InputError);
  EXPECT_FALSE(fs::exists(dir / "a"));
  // A mesh whose MTL names a missing texture: refused before any output.
  fs::copy_file(sample("face_shell.obj"), dir / "m.obj");
  writeText(dir / "face_shell.mtl", "newmtl skin\nmap_Kd missing.png\n");
  EXPECT_THROW(atlas((dir / "m.obj").string(), (dir / "b").string(), 256, 4.0), InputError);
  EXPECT_FALSE(fs::exists(dir / "b"));
  // An unreadable texture (not an image).
  writeText(dir / "missing.png", "not a png");
  EXPECT_THROW(atlas((dir / "m.obj").string(), (dir / "c").string(), 256, 4.0), InputError);
  EXPECT_FALSE(fs::exists(dir / "c"));
}

TEST(Atlas, CorpusTexturedScansRoundTrip) {
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  for (const char* f : {"ycb_banana/textured_simple_reoriented.obj", "nefertiti_textured.glb"}) {
    auto dir = tempDir("atlas_corpus");
    AtlasResult r = atlas(corpus(f), (dir / "a").string(), 2048, 4.0);
    ASSERT_EQ(r.color_source, "texture") << f;
    const double psnr = roundTripPsnr(r, (dir / "a" / "color.png").string());
    std::printf("%s: %dx%d coverage %.4f round-trip PSNR %.2f dB\n", f, r.layout.width, r.layout.height, r.bake.coverage, psnr);
    EXPECT_GE(psnr, 32.0) << f;
  }
}

TEST(Diff, CommandReportsAndFails) {
  auto dir = tempDir("diff");
  Image a(16, 16, 3, 0.5f), b = a;
  b.at(3, 4)[1] = 0.9f;
  writeImage((dir / "a.png").string(), a, ImageEncoding::Png8Linear);
  writeImage((dir / "b.png").string(), b, ImageEncoding::Png8Linear);
  RunResult same = runCli("diff " + (dir / "a.png").string() + " " + (dir / "a.png").string());
  EXPECT_EQ(same.exit_code, 0) << same.err;
  RunResult differ = runCli("diff " + (dir / "a.png").string() + " " + (dir / "b.png").string() + " --fail-above 0.1 -o " +
                            (dir / "d.png").string());
  EXPECT_EQ(differ.exit_code, 1) << differ.err;
  EXPECT_NE(differ.out.find("1 of 256 pixels"), std::string::npos) << differ.out;
  EXPECT_TRUE(fs::exists(dir / "d.png"));
  RunResult tolerant = runCli("diff " + (dir / "a.png").string() + " " + (dir / "b.png").string() + " --fail-above 0.5");
  EXPECT_EQ(tolerant.exit_code, 0);
  writeText(dir / "bad.png", "garbage");
  RunResult bad = runCli("diff " + (dir / "a.png").string() + " " + (dir / "bad.png").string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.png"), std::string::npos);
}
