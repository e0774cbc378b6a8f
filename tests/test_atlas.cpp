// The atlas: layout properties, seam continuity, coverage, the checker's squares on an
// analytic annulus, the colour round trip (PSNR against the source texture at random surface
// points), determinism and bad inputs.
#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <set>

#include "map_fixture.h"
#include "slitmap/jobs/atlas_job.h"
#include "slitmap/map/domain_locator.h"
#include "slitmap/util/error.h"
#include "slitmap/image/image_io.h"
#include "test_util.h"
#include <nlohmann/json.hpp>

using namespace slitmap;
using namespace slitmap::test;
namespace fs = std::filesystem;

namespace {

AtlasResult atlas(const std::string& mesh, const std::string& out, int size, double gap, const std::string& bakes = "color",
                  const std::string& texture = "", bool flip = false, int threads = 2,
                  LayoutKind layout = LayoutKind::Even) {
  AtlasRequest req;
  req.layout.layout = layout;
  req.texture = texture;
  req.texture_flip_v = flip;
  req.bake.threads = threads;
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
double roundTripPsnr(const AtlasResult& r, const std::string& atlas_png, bool flip = false) {
  const TriMesh& M = r.map.surface.clean.mesh;
  const Image src = r.texture_used == "embedded" ? readColorTexture(r.map.surface.clean.materials.at(0).base_color, "test")
                                                  : readColorTexture({r.texture_used, {}, ""}, "test");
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
    sampleBilinear(src, st.x(), flip ? 1 - st.y() : st.y(), Wrap::Repeat, Wrap::Repeat, c0);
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
  // Aspect: the even layout's own (chosen by its L2 stretch), texels square on average.
  ASSERT_EQ(r.layout.kind, LayoutKind::Even) << r.layout.fallback;
  EXPECT_NEAR(double(r.layout.width) / r.layout.height, r.layout.even.aspect, 0.01);
  EXPECT_EQ(r.layout.stretch.flipped, 0);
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
  o.layout = LayoutKind::Conformal;
  AtlasLayout L = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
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
  o.layout = LayoutKind::Conformal;
  AtlasLayout L = layoutAtlas(m.mesh, m.map, m.topo.loops, o);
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

TEST(Atlas, DeterministicImagesAtAnyThreadCount) {
  auto dir = tempDir("atlas_det");
  atlas(sample("face_shell.obj"), (dir / "a").string(), 256, 4.0, "color,normal", "", false, 2);
  atlas(sample("face_shell.obj"), (dir / "b").string(), 256, 4.0, "color,normal", "", false, 7);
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
  // 40 dB on every textured scan, and never below the conformal layout's. ycb_scissors, whose
  // genus-3 cuts leave parts of the surface exponentially small in the slit domain, measured
  // 23.3 dB with the conformal layout; the even layout (start folds untangled) gives 46.9 dB.
  struct C { const char* mesh; const char* texture; bool flip; };
  // LeePerrySmith's glb references no image: its jpg is given, sampled at (u, 1 - v) (MANIFEST).
  for (const C& c : {C{"ycb_banana/textured_simple_reoriented.obj", "", false},
                     C{"ycb_scissors/textured_simple_reoriented.obj", "", false},
                     C{"nefertiti_textured.glb", "", false}, C{"leeperrysmith.glb", "leeperrysmith_Map-COL.jpg", true}}) {
    const char* f = c.mesh;
    auto dir = tempDir("atlas_corpus");
    double psnr[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      const LayoutKind kind = k == 0 ? LayoutKind::Even : LayoutKind::Conformal;
      AtlasResult r = atlas(corpus(f), (dir / "a").string(), 2048, 4.0, "color", *c.texture ? corpus(c.texture) : "", c.flip,
                            2, kind);
      ASSERT_EQ(r.color_source, "texture") << f;
      ASSERT_EQ(r.layout.kind, kind) << f << ": " << r.layout.fallback;
      psnr[k] = roundTripPsnr(r, (dir / "a" / "color.png").string(), c.flip);
      std::printf("%s (%s): %dx%d coverage %.4f round-trip PSNR %.2f dB\n", f, k == 0 ? "even" : "conformal", r.layout.width,
                  r.layout.height, r.bake.coverage, psnr[k]);
    }
    EXPECT_GE(psnr[0], 40.0) << f;
    EXPECT_GE(psnr[0], psnr[1]) << f;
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

TEST(Atlas, CliBadInputsLeaveNoOutput) {
  auto dir = tempDir("atlas_cli");
  const std::string mesh = sample("face_shell.obj");
  for (const std::string& args : {std::string("--bake sparkle"), std::string("--size 0"), std::string("--size 99999"),
                                  std::string("--samples 0"), std::string("--depth 12"), std::string("--texture ") + (dir / "none.png").string()}) {
    RunResult r = runCli("atlas " + mesh + " -o " + (dir / "out").string() + " --quiet " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out")) << args;
  }
  RunResult ok = runCli("atlas " + mesh + " -o " + (dir / "out").string() + " --quiet --size 128 --bake color,normal,position");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  for (const char* f : {"atlas.obj", "atlas.mtl", "color.png", "normal.png", "position.exr"}) EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
}

TEST(Atlas, GoldenImages) {
  // Goldens: tests/golden/*_256.png, made by tools/regenerate_goldens.sh (never by a test).
  // Threshold: no channel may differ by more than 2/255 (8-bit rounding of float sums), and
  // the mean error must stay below 1e-3.
  auto dir = tempDir("golden");
  RunResult a = runCli("atlas " + sample("face_shell.obj") + " -o " + (dir / "face").string() +
                       " --size 256 --bake color,normal,checker --quiet");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  RunResult b = runCli("atlas " + sample("planar_three_holes.obj") + " -o " + (dir / "planar").string() +
                       " --size 256 --bake normal_object --slit-gap 0 --quiet");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const std::string golden = std::string(SLITMAP_SOURCE_DIR) + "/tests/golden/";
  const std::pair<std::string, std::string> pairs[] = {
      {"face/color.png", "face_shell_color_256.png"}, {"face/normal.png", "face_shell_normal_256.png"},
      {"face/checker.png", "face_shell_checker_256.png"}, {"planar/normal_object.png", "planar_three_holes_normal_object_256.png"}};
  for (const auto& [made, gold] : pairs) {
    RunResult d = runCli("diff " + (dir / made).string() + " " + golden + gold + " --fail-above 0.0079");
    EXPECT_EQ(d.exit_code, 0) << made << " vs " << gold << ": " << d.out << d.err;
    const ImageComparison c = compareImages((dir / made).string(), golden + gold, 0.0079);
    EXPECT_LT(c.mean_error, 1e-3) << made;
  }
}

namespace {
// Runs the Khronos glTF-Validator (tools/clients) on a file: 0 errors and 0 warnings.
void expectValidGltf(const std::string& file) {
  const std::string cmd = "node " + std::string(SLITMAP_SOURCE_DIR) + "/tools/clients/validate.mjs " + file + " > " + file +
                          ".validator.json 2>&1";
  const int rc = std::system(cmd.c_str());
  EXPECT_EQ(rc, 0) << readBytes(file + ".validator.json");
  EXPECT_NE(readBytes(file + ".validator.json").find("\"errors\":0,\"warnings\":0"), std::string::npos)
      << readBytes(file + ".validator.json");
}
}  // namespace

TEST(Export, GlbAndGltfPassTheKhronosValidator) {
  auto dir = tempDir("export");
  RunResult r = runCli("export " + sample("face_shell.obj") + " -o " + (dir / "face.glb").string() + " --size 512 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  expectValidGltf((dir / "face.glb").string());
  RunResult g = runCli("export " + sample("planar_three_holes.obj") + " -o " + (dir / "planar.gltf").string() + " --size 256 --quiet");
  ASSERT_EQ(g.exit_code, 0) << g.err;
  expectValidGltf((dir / "planar.gltf").string());
  for (const char* f : {"planar.bin", "planar_color.png", "planar_normal.png"}) EXPECT_TRUE(fs::exists(dir / f)) << f;
  // Layout of the GLB: read back with slitmap's own reader.
  SourceMesh back = readMesh((dir / "face.glb").string());
  EXPECT_FALSE(back.corner_uv.empty());
  EXPECT_FALSE(back.materials.at(0).base_color.bytes.empty());
  EXPECT_EQ(back.materials.at(0).base_color.mime, "image/png");
}

TEST(Export, CorpusGlbsPassTheValidator) {
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  auto dir = tempDir("export_corpus");
  for (const char* f : {"stanford_bun_zipper.ply", "nefertiti_textured.glb", "ycb_banana/textured_simple_reoriented.obj",
                        "meshlab_many_small_holes.ply", "fertility.off"}) {
    const std::string out = (dir / (std::to_string(std::hash<std::string>{}(f)) + ".glb")).string();
    RunResult r = runCli("export " + corpus(f) + " -o " + out + " --size 512 --quiet");
    ASSERT_EQ(r.exit_code, 0) << f << ": " << r.err;
    expectValidGltf(out);
  }
}

TEST(Export, ClosedAndDiskModelsComeBackWatertightWithEveryFace) {
  // A puncture is a device of the map: the GLB of a closed model (or a disk) has every input
  // face, the punctures' fans included, and no boundary the input did not have (counted after
  // welding equal positions: the GLB splits vertices along the UV seam).
  auto dir = tempDir("export_closed");
  std::vector<std::string> inputs;
  writeSourceObj((dir / "sphere.obj").string(), meshSphere(1.0, 4));
  writeSourceObj((dir / "disk.obj").string(), meshPlanarDomain(circleCurve({0, 0}, 1.0), {}, 0.06));
  inputs = {(dir / "sphere.obj").string(), (dir / "disk.obj").string()};
  if (haveCorpus())
    for (const char* f : {"igea.ply", "ycb_banana/textured_simple_reoriented.obj"}) inputs.push_back(corpus(f));
  else
    std::printf("../shared/meshes not found: corpus models skipped\n");
  for (const auto& in : inputs) {
    const std::string out = (dir / (std::to_string(std::hash<std::string>{}(in)) + ".glb")).string();
    RunResult r = runCli("export " + in + " -o " + out + " --size 512 --quiet --json " + out + ".json");
    ASSERT_EQ(r.exit_code, 0) << in << ": " << r.err;
    const CleanMesh before = cleanMesh(readMesh(in)), after = cleanMesh(readMesh(out));
    const auto report = nlohmann::json::parse(readBytes(out + ".json"));
    std::printf("%s: %zu -> %zu faces, %zu -> %zu boundary loops, %ld fan faces restored\n", in.c_str(),
                before.mesh.n_faces(), after.mesh.n_faces(), boundaryLoops(before.mesh).size(),
                boundaryLoops(after.mesh).size(), report["atlas"]["restored_pole_faces"].get<long>());
    EXPECT_EQ(boundaryLoops(after.mesh).size(), boundaryLoops(before.mesh).size()) << in;
    EXPECT_EQ(after.report.components.size(), 1u) << in;
    EXPECT_GE(after.mesh.n_faces(), before.mesh.n_faces()) << in;
    EXPECT_GT(report["atlas"]["restored_pole_faces"].get<long>(), 0) << in;
    EXPECT_EQ(report["atlas"]["flipped_uv"].get<long>(), 0) << in;
    EXPECT_FALSE(report["atlas"].contains("unrestored_pole_faces")) << in;  // every fan face found its ring edge
  }
}

TEST(Export, RoundTripRebakesTheSameAtlas) {
  // slitmap reads its own GLB back (welding the seam duplicates) and bakes the atlas again
  // from the embedded texture: the same surface and layout, and with one sample per texel
  // every texel centre lands on the centre of the same texel of the embedded atlas, so the
  // new atlas is identical (measured: max error 0). Allowed: 1/255 for float32 rounding.
  auto dir = tempDir("export_rt");
  ASSERT_EQ(runCli("atlas " + sample("face_shell.obj") + " -o " + (dir / "a").string() + " --size 512 --slit-gap 0 --samples 1 --pot --quiet").exit_code, 0);
  ASSERT_EQ(runCli("export " + sample("face_shell.obj") + " -o " + (dir / "m.glb").string() + " --size 512 --slit-gap 0 --samples 1 --quiet").exit_code, 0);
  expectValidGltf((dir / "m.glb").string());
  RunResult again = runCli("atlas " + (dir / "m.glb").string() + " -o " + (dir / "b").string() + " --size 512 --slit-gap 0 --samples 1 --pot --quiet");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const ImageComparison c = compareImages((dir / "a" / "color.png").string(), (dir / "b" / "color.png").string(), 0.1);
  std::printf("GLB round trip: mean %.5f max %.4f psnr %.2f dB\n", c.mean_error, c.max_error, c.psnr);
  EXPECT_LE(c.max_error, 1.0 / 255 + 1e-6);
}

TEST(Export, BadInputs) {
  auto dir = tempDir("export_bad");
  const std::string m = sample("planar_three_holes.obj");
  struct Bad { std::string args, needle; };
  for (const Bad& b : {Bad{"-o " + (dir / "x.glb").string() + " --surface sphere", "must be original, quad or limit"},
                       Bad{"-o " + (dir / "x.glb").string() + " --surface limit --quads 0", "--quads must be positive"},
                       Bad{"-o " + (dir / "x.glb").string() + " --bake color,position", "color and normal only"},
                       Bad{"-o " + (dir / "x.glb").string() + " --bake sparkle", "unknown bake"},
                       Bad{"-o " + (dir / "nodir" / "x.glb").string(), "folder does not exist"},
                       Bad{"-o " + (dir / "x.obj").string(), ".glb or .gltf"}}) {
    RunResult r = runCli("export " + m + " --quiet " + b.args);
    EXPECT_EQ(r.exit_code, 2) << b.args << ": " << r.err;
    EXPECT_NE(r.err.find(b.needle), std::string::npos) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "x.glb"));
}

TEST(Run, MainJobWritesEveryStage) {
  auto dir = tempDir("run");
  RunResult r = runCli("run " + sample("face_shell.obj") + " -o " + (dir / "out").string() + " --size 512");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* f : {"map.obj", "model.glb", "model_limit.glb", "quad.obj", "cage.obj", "limit.obj", "report.json",
                        "atlas/atlas.obj", "atlas/color.png", "atlas/normal.png"})
    EXPECT_TRUE(fs::exists(dir / "out" / f)) << f;
  EXPECT_NE(r.err.find("bake"), std::string::npos);  // progress lines per stage
  auto j = nlohmann::json::parse(readBytes(dir / "out" / "report.json"));
  for (const char* k : {"boundaries", "fingerprint", "quality", "atlas", "gltf", "quad", "cage", "limit", "timing_s"})
    EXPECT_TRUE(j.contains(k)) << k;
  EXPECT_LT(j["cage"]["deviation_fitted_rms"].get<double>(), j["cage"]["deviation_unfitted_rms"].get<double>());
  expectValidGltf((dir / "out" / "model.glb").string());
  expectValidGltf((dir / "out" / "model_limit.glb").string());
}

TEST(Export, RendersTexturedInThreeJs) {
  // three.js GLTFLoader in headless Chromium renders the exported GLB; the screenshot is
  // compared with a golden (tests/golden/render_face_shell_512.png, made by
  // tools/regenerate_goldens.sh) with `slitmap diff`: at most 1% of pixels may differ by
  // more than 0.25 (rasterization of edges), and the object must cover the expected pixels
  // and show the texture (not blank, not black, not a flat colour).
  auto dir = tempDir("render");
  const std::string glb = (dir / "face.glb").string(), png = (dir / "shot.png").string();
  ASSERT_EQ(runCli("export " + sample("face_shell.obj") + " -o " + glb + " --size 1024 --quiet").exit_code, 0);
  expectValidGltf(glb);
  const std::string cmd = "node " + std::string(SLITMAP_SOURCE_DIR) + "/tools/clients/render.mjs " + glb + " " + png +
                          " 512 > " + png + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << readBytes(png + ".log");
  const std::string golden = std::string(SLITMAP_SOURCE_DIR) + "/tests/golden/render_face_shell_512.png";
  RunResult d = runCli("diff " + png + " " + golden + " --fail-above 0.25 --max-fraction 0.01 -o " + (dir / "d.png").string());
  EXPECT_EQ(d.exit_code, 0) << d.out << d.err;
  const Image shot = readImageRaw(png);
  long object = 0;
  double sum = 0, sum2 = 0;
  for (int y = 0; y < shot.height; ++y)
    for (int x = 0; x < shot.width; ++x) {
      const float* p = shot.at(x, y);
      const double lum = 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
      if (lum < 0.02) continue;  // background (black)
      ++object;
      sum += lum;
      sum2 += lum * lum;
    }
  const double frac = double(object) / (double(shot.width) * shot.height);
  const double mean = sum / std::max(1L, object), sd = std::sqrt(std::max(0.0, sum2 / std::max(1L, object) - mean * mean));
  std::printf("render: object covers %.1f%% of the frame, mean luminance %.3f, sd %.3f\n", 100 * frac, mean, sd);
  EXPECT_GT(frac, 0.20);  // measured 29.5%: the face fills the frame's middle
  EXPECT_LT(frac, 0.60);
  EXPECT_GT(mean, 0.2);   // lit, not black
  EXPECT_GT(sd, 0.04);    // the grid of the texture, not a flat colour
}

TEST(Atlas, SplitVerticesSitOnTheirEdgesAndTheAssetHasTheInputsFaces) {
  // The sample's boundary edges are split for the map (Delaunay repair); the layout puts each
  // split vertex on the middle of its edge (where that folds nothing), so the asset merges
  // the halves back: it has exactly the input's faces, in the input's order, flip-free, each
  // from the input triangle it says, and every merged face covers exactly its halves' texels.
  AtlasRequest req;
  req.map.input = sample("face_shell.obj");
  req.layout.size = 256;
  req.bake.bakes = {"checker"};
  Progress p(true);
  const AtlasResult r = computeAtlas(req, p);
  const TriMesh& M = r.map.surface.clean.mesh;
  const auto& splits = r.map.surface.topology.splits;
  ASSERT_GT(splits.size(), 50u);
  long on_edge = 0;
  for (const auto& sp : splits) {
    const VertexHandle m(sp.vertex), a(sp.a), b(sp.b);
    if (!M.find_halfedge(m, a).is_valid() || !M.find_halfedge(m, b).is_valid()) continue;  // split again
    // a and b relative to m, each in a face beside its half-edge (chart differences)
    HalfedgeHandle ha = M.find_halfedge(a, m), hb = M.find_halfedge(m, b);  // a -> m, m -> b
    if (M.is_boundary(ha) || M.is_boundary(hb)) continue;
    const Eigen::Vector2d um_a = r.layout.uv_exact[size_t(ha.idx())], ua = r.layout.uv_exact[size_t(M.prev_halfedge_handle(ha).idx())];
    const Eigen::Vector2d ub = r.layout.uv_exact[size_t(hb.idx())], um_b = r.layout.uv_exact[size_t(M.prev_halfedge_handle(hb).idx())];
    const Eigen::Vector2d mid = 0.5 * ((ua - um_a) + (ub - um_b));  // a and b relative to m: opposite when m is their middle
    if (mid.norm() <= 1e-12) ++on_edge;
  }
  std::printf("%zu splits, %ld of the single ones on the middle of their edge; asset %zu faces of %zu\n", splits.size(), on_edge,
              r.asset.mesh.n_faces(), r.asset.face_map.size());
  EXPECT_GE(double(on_edge), 0.85 * double(splits.size()));  // the rest: split again, or put back where a snap would fold
  EXPECT_EQ(r.asset.layout.unsplit.flipped_after, 0);
  const SourceMesh in = readMesh(sample("face_shell.obj"));
  ASSERT_EQ(r.asset.mesh.n_faces(), in.triangles.size());
  for (size_t f = 0; f < r.asset.face_map.size(); ++f) ASSERT_EQ(r.asset.face_map[f], int(f));  // the input's order, every face once
  EXPECT_EQ(r.asset.layout.stretch.flipped, 0);
  // Each asset face at the input triangle's corners (welded exactly: the same positions).
  for (auto f : r.asset.mesh.faces()) {
    std::set<int> want(in.triangles[size_t(f.idx())].begin(), in.triangles[size_t(f.idx())].end()), got;
    for (auto v : r.asset.mesh.fv_range(f)) got.insert(r.asset.vertex_map[size_t(v.idx())]);
    ASSERT_EQ(got, want) << f.idx();
  }
}

TEST(Atlas, TransferThroughTheDomainMatchesTheDirectBake) {
  // The same mesh as its own target: baking through a domain lookup must give the image of
  // the direct bake (the API the quad remesh and limit surface use).
  AtlasRequest req;
  req.map.input = sample("face_shell.obj");
  req.layout.size = 256;
  req.bake.bakes = {"color"};
  Progress p(true);
  AtlasResult r = computeAtlas(req, p);
  const TriMesh& M = r.map.surface.clean.mesh;
  MeshEvaluator direct(M, r.layout, r.textures.get());
  DomainLocator loc(M, r.map.map);
  DomainTransferEvaluator transfer(M, r.map.tau, loc, direct);
  BakeRequest b;
  b.bakes = {"color"};
  const BakeOutput a = bakeAtlas(M, r.layout, direct, b), t = bakeAtlas(M, r.layout, transfer, b);
  double worst = 0;
  for (size_t i = 0; i < a.images.at("color").pixels.size(); ++i)
    worst = std::max(worst, double(std::abs(a.images.at("color").pixels[i] - t.images.at("color").pixels[i])));
  std::printf("direct vs domain transfer: max difference %.2e\n", worst);
  EXPECT_LT(worst, 2e-3);
}

TEST(Export, QuadAndLimitSurfacesAreValidAndTextured) {
  auto dir = tempDir("export_derived");
  for (const char* surface : {"quad", "limit"}) {
    const std::string glb = (dir / (std::string(surface) + ".glb")).string();
    RunResult r = runCli("export " + sample("face_shell.obj") + " -o " + glb + " --surface " + surface + " --size 512 --quiet");
    ASSERT_EQ(r.exit_code, 0) << surface << ": " << r.err;
    expectValidGltf(glb);
    // The texture was baked onto the derived surface: reading it back gives UVs and an image.
    SourceMesh back = readMesh(glb);
    EXPECT_FALSE(back.corner_uv.empty()) << surface;
    EXPECT_FALSE(back.materials.at(0).base_color.bytes.empty()) << surface;
  }
}
