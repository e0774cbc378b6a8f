// Every texture and material of the user's asset is baked (issue 23): multi-material OBJ,
// UDIM tiles (Meshroom's one material per tile, a <UDIM> pattern, a tile-numbered file),
// multi-primitive glTF with KHR_texture_transform, each part with its own colour transform so
// a wrong image shows; the generated textured scan against its analytic colour; a missing tile
// is exit 2 naming the file. Colour is measured at area-weighted random points of the asset
// the atlas wrote (every face, in the input's order), against what the point's own image
// shows there.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <random>
#include <set>

#include "slitmap/image/image_io.h"
#include "slitmap/io/generate.h"
#include "slitmap/jobs/atlas_job.h"
#include "slitmap/jobs/textured_scan_job.h"
#include "test_util.h"
#include <nlohmann/json.hpp>

using namespace slitmap;
using namespace slitmap::test;
namespace fs = std::filesystem;

namespace {

// The expected linear colour at a point: (source triangle, position, source UV of the point).
using Expected = std::function<Eigen::Vector3f(int, const Eigen::Vector3d&, const Eigen::Vector2d&)>;

AtlasResult bake(const std::string& mesh, const std::string& out, int size = 1024) {
  AtlasRequest req;
  req.map.input = mesh;
  req.out_dir = out;
  req.layout.size = size;
  req.bake.bakes = {"color"};
  Progress p(true);
  return runAtlas(req, p);
}

// PSNR (8-bit sRGB scale) of the written colour atlas against `expected`, at 20000
// area-weighted random points of the asset. With part_of (source triangle -> part), faces that
// share a vertex with a face of another part are left out: the parts' images differ there by
// design, and no finite atlas holds a jump between two texels.
double psnrOf(const AtlasResult& r, const std::string& color_png, const Expected& expected,
              const std::function<int(int)>& part_of = nullptr) {
  const TriMesh& M = r.asset.mesh;
  const Image atl = readColorTexture({color_png, {}, ""}, "test");
  std::vector<char> skip(M.n_faces(), 0);
  if (part_of) {
    std::vector<int> vertex_part(M.n_vertices(), -1);
    for (auto f : M.faces())
      for (auto v : M.fv_range(f)) {
        int& vp = vertex_part[size_t(v.idx())];
        const int p = part_of(r.asset.face_map[size_t(f.idx())]);
        vp = vp == -1 || vp == p ? p : -2;
      }
    for (auto f : M.faces())
      for (auto v : M.fv_range(f)) skip[size_t(f.idx())] |= vertex_part[size_t(v.idx())] == -2;
  }
  std::vector<double> cum;
  double total = 0;
  for (auto f : M.faces()) {
    Eigen::Vector3d p[3];
    int k = 0;
    for (auto v : M.fv_range(f)) p[k++] = toEigen(M.point(v));
    if (!skip[size_t(f.idx())]) total += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    cum.push_back(total);
  }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0, 1);
  double se = 0;
  long n = 0;
  for (int s = 0; s < 20000; ++s) {
    const int f = int(std::lower_bound(cum.begin(), cum.end(), U(rng) * total) - cum.begin());
    double a = U(rng), b = U(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const double w[3] = {1 - a - b, a, b};
    Eigen::Vector2d st(0, 0), uv(0, 0);
    Eigen::Vector3d pos(0, 0, 0);
    int k = 0;
    for (auto h : M.fh_range(FaceHandle(f))) {
      const auto& t = M.texcoord2D(h);
      st += w[k] * Eigen::Vector2d(t[0], t[1]);
      uv += w[k] * r.asset.layout.uv[size_t(h.idx())];
      pos += w[k] * toEigen(M.point(M.to_vertex_handle(h)));
      ++k;
    }
    const Eigen::Vector3f want = expected(r.asset.face_map[size_t(f)], pos, st);
    float got[3];
    sampleBilinear(atl, uv.x(), uv.y(), Wrap::Repeat, Wrap::Clamp, got);
    for (int c = 0; c < 3; ++c) {
      const double d = linearToSrgb(want[c]) - linearToSrgb(got[c]);
      se += d * d;
    }
    n += 3;
  }
  return 10 * std::log10(1.0 / std::max(se / double(n), 1e-12));
}

// The colour transforms that tell the parts apart (on linear values).
Eigen::Vector3f transformColor(int k, const Eigen::Vector3f& c) {
  switch (k % 4) {
    case 0: return c;
    case 1: return Eigen::Vector3f::Ones() - c;
    case 2: return Eigen::Vector3f(c.z(), c.x(), c.y());
    default: return 0.5f * c + Eigen::Vector3f::Constant(0.25f);
  }
}

Image transformed(const Image& img, int k) {
  Image out(img.width, img.height, 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Eigen::Vector3f c = transformColor(k, Eigen::Vector3f(img.at(x, y)[0], img.at(x, y)[1], img.at(x, y)[2]));
      std::copy(c.data(), c.data() + 3, out.at(x, y));
    }
  return out;
}

// A 4x box-downsampled copy (the banana's 4096^2 texture to 1024^2: fast files, same test).
Image shrink(const Image& img, int f) {
  Image out(img.width / f, img.height / f, 3);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x)
      for (int c = 0; c < 3; ++c) {
        float s = 0;
        for (int dy = 0; dy < f; ++dy)
          for (int dx = 0; dx < f; ++dx) s += img.at(f * x + dx, f * y + dy)[c];
        out.at(x, y)[c] = s / float(f * f);
      }
  return out;
}

void writeObj(const std::string& path, const SourceMesh& m, const std::vector<Material>& materials, const std::string& mtl) {
  SourceMesh w = m;
  w.materials = materials;
  writeSourceMtl((fs::path(path).parent_path() / mtl).string(), materials);
  writeSourceObj(path, w, mtl);
}

Material material(const std::string& name, const std::string& file) {
  Material m;
  m.name = name;
  m.base_color.path = file;
  return m;
}

}  // namespace

TEST(Materials, GeneratedScanMatchesItsAnalyticColourInEveryUdimLayout) {
  // Meshroom's layout (a material per tile), one material with a <UDIM> pattern, and one
  // naming tile 1001's file while its faces use all four: the same colour, >= 40 dB.
  auto dir = tempDir("materials_scan");
  const std::string obj = (dir / "scan.obj").string();
  ASSERT_EQ(runCli("generate scan -o " + obj + " --faces 30000 --tiles 4 --tile-size 512").exit_code, 0);
  const Expected analytic = [](int, const Eigen::Vector3d& p, const Eigen::Vector2d&) { return scanColor(p.x(), p.y()); };
  const SourceMesh scan = readMesh(obj);
  ASSERT_EQ(scan.materials.size(), 4u);
  SourceMesh one = scan;
  std::fill(one.face_material.begin(), one.face_material.end(), 0);
  writeObj((dir / "pattern.obj").string(), one, {material("udim", "texture_<UDIM>.png")}, "pattern.mtl");
  writeObj((dir / "named.obj").string(), one, {material("udim", "texture_1001.png")}, "named.mtl");
  for (const char* f : {"scan.obj", "pattern.obj", "named.obj"}) {
    const SourceMesh m = readMesh((dir / f).string());
    if (std::string(f) != "scan.obj") {
      EXPECT_TRUE(m.materials.at(0).udim) << f;
    }
    const AtlasResult r = bake((dir / f).string(), (dir / (std::string(f) + "_a")).string());
    const double psnr = psnrOf(r, (dir / (std::string(f) + "_a") / "color.png").string(), analytic);
    std::printf("%s: %zu materials, colour from %s, PSNR against the analytic colour %.2f dB\n", f, m.materials.size(),
                r.color_source.c_str(), psnr);
    EXPECT_EQ(r.color_source, "texture") << f;
    EXPECT_GE(psnr, 40.0) << f;
  }
  // A plain texture whose name holds a number like a tile's (wood_1024.png on UVs in [0, 1])
  // stays a plain texture.
  SourceMesh flat = scan;
  for (auto& t : flat.corner_uv)
    for (auto& c : t) c = Eigen::Vector2f(c.x() - std::floor(c.x()), c.y() - std::floor(c.y()));
  std::fill(flat.face_material.begin(), flat.face_material.end(), 0);
  fs::copy_file(dir / "texture_1001.png", dir / "wood_1024.png");
  writeObj((dir / "wood.obj").string(), flat, {material("wood", "wood_1024.png")}, "wood.mtl");
  const SourceMesh wood = readMesh((dir / "wood.obj").string());
  EXPECT_FALSE(wood.materials.at(0).udim);
  EXPECT_EQ(fs::path(wood.materials.at(0).base_color.path).filename(), "wood_1024.png");
  // A missing tile: exit 2, one line naming the file, nothing written.
  fs::remove(dir / "texture_1003.png");
  RunResult bad = runCli("atlas " + obj + " -o " + (dir / "missing").string() + " --size 256 --quiet");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("texture_1003.png"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "missing"));
  RunResult bad_pattern = runCli("atlas " + (dir / "pattern.obj").string() + " -o " + (dir / "missing").string() + " --size 256 --quiet");
  EXPECT_EQ(bad_pattern.exit_code, 2);
  EXPECT_NE(bad_pattern.err.find("texture_1003.png"), std::string::npos) << bad_pattern.err;
}

TEST(Materials, CorpusScanSplitIntoMaterialsTilesAndPrimitivesBakesEachFromItsOwnImage) {
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  auto dir = tempDir("materials_corpus");
  SourceMesh src = readMesh(corpus("ycb_banana/textured_simple_reoriented.obj"));
  const Image tex = shrink(readColorTexture(src.materials.at(0).base_color, "test"), 4);
  writeImage((dir / "t0.png").string(), tex, ImageEncoding::Png8Srgb);
  const Image t0 = readColorTexture({(dir / "t0.png").string(), {}, ""}, "test");  // as quantized
  // Parts: 4 by the face centroid's quadrant in x, z (about the median).
  std::vector<double> xs, zs;
  std::vector<int> part(src.triangles.size());
  for (const auto& t : src.triangles) {
    const Eigen::Vector3d c = (src.positions[size_t(t[0])] + src.positions[size_t(t[1])] + src.positions[size_t(t[2])]) / 3;
    xs.push_back(c.x()), zs.push_back(c.z());
  }
  std::vector<double> sx = xs, sz = zs;
  std::nth_element(sx.begin(), sx.begin() + long(sx.size() / 2), sx.end());
  std::nth_element(sz.begin(), sz.begin() + long(sz.size() / 2), sz.end());
  for (size_t t = 0; t < part.size(); ++t) part[t] = (xs[t] > sx[sx.size() / 2] ? 1 : 0) + (zs[t] > sz[sz.size() / 2] ? 2 : 0);
  std::vector<Image> images;
  for (int k = 0; k < 4; ++k) {
    writeImage((dir / ("t" + std::to_string(k) + ".png")).string(), transformed(t0, k), ImageEncoding::Png8Srgb);
    images.push_back(readColorTexture({(dir / ("t" + std::to_string(k) + ".png")).string(), {}, ""}, "test"));
  }
  auto expectedWith = [&](std::function<int(int)> image_of, std::function<Eigen::Vector2d(int, const Eigen::Vector2d&)> to_uv) {
    return Expected([&, image_of, to_uv](int t, const Eigen::Vector3d&, const Eigen::Vector2d& st) {
      const Eigen::Vector2d q = to_uv(t, st);
      float c[3];
      sampleBilinear(images[size_t(image_of(t))], q.x(), q.y(), Wrap::Repeat, Wrap::Repeat, c);
      return Eigen::Vector3f(c[0], c[1], c[2]);
    });
  };
  const auto same = [](int, const Eigen::Vector2d& st) { return st; };
  struct Case { std::string name; double psnr = 0; };
  std::vector<Case> cases;
  // Every case measured away from the parts' borders (the same faces for all).
  const auto part_of = [&](int t) { return part[size_t(t)]; };
  auto run = [&](const std::string& name, const std::string& file, const Expected& e, std::function<int(int)> parts) {
    const AtlasResult r = bake(file, (dir / (name + "_a")).string());
    cases.push_back({name, psnrOf(r, (dir / (name + "_a") / "color.png").string(), e, parts)});
    std::printf("%s: colour from %s (%s), PSNR %.2f dB\n", name.c_str(), r.color_source.c_str(), r.texture_used.c_str(),
                cases.back().psnr);
  };
  // 1. The single texture.
  SourceMesh m = src;
  m.face_material.assign(m.triangles.size(), 0);
  writeObj((dir / "single.obj").string(), m, {material("m0", "t0.png")}, "single.mtl");
  run("single", (dir / "single.obj").string(), expectedWith([](int) { return 0; }, same), part_of);
  // 2. Two materials: the x > median half from the inverted image.
  for (size_t t = 0; t < m.triangles.size(); ++t) m.face_material[t] = part[t] & 1;
  writeObj((dir / "two.obj").string(), m, {material("m0", "t0.png"), material("m1", "t1.png")}, "two.mtl");
  run("two materials", (dir / "two.obj").string(), expectedWith([&](int t) { return part[size_t(t)] & 1; }, same), part_of);
  // 3. Meshroom's UDIM layout: part k's UVs moved into tile 1001 + k, a material per tile.
  SourceMesh u = src;
  for (size_t t = 0; t < u.triangles.size(); ++t) {
    u.face_material[t] = part[t];
    for (auto& c : u.corner_uv[t]) c.x() += float(part[t]);
  }
  std::vector<Material> tiles;
  for (int k = 0; k < 4; ++k) {
    fs::copy_file(dir / ("t" + std::to_string(k) + ".png"), dir / ("texture_" + std::to_string(1001 + k) + ".png"));
    tiles.push_back(material("TextureAtlas_" + std::to_string(1001 + k), "texture_" + std::to_string(1001 + k) + ".png"));
  }
  writeObj((dir / "udim.obj").string(), u, tiles, "udim.mtl");
  const auto untile = [&](int t, const Eigen::Vector2d& st) { return Eigen::Vector2d(st.x() - part[size_t(t)], st.y()); };
  run("UDIM tiles", (dir / "udim.obj").string(), expectedWith([&](int t) { return part[size_t(t)]; }, untile), part_of);
  // 4. glTF with two primitives: the second's image is the inverted one in the right half of a
  //    canvas twice as wide, reached through KHR_texture_transform (offset 0.5, scale 0.5).
  {
    Image canvas(2 * images[1].width, images[1].height, 3, 0.f);
    for (int y = 0; y < canvas.height; ++y)
      for (int x = 0; x < images[1].width; ++x) std::copy(images[1].at(x, y), images[1].at(x, y) + 3, canvas.at(images[1].width + x, y));
    writeImage((dir / "canvas.png").string(), canvas, ImageEncoding::Png8Srgb);
    std::string bin;
    auto put = [&](const void* p, size_t n) { bin.append(static_cast<const char*>(p), n); };
    std::string prims, accessors, views;
    int view = 0;
    for (int half = 0; half < 2; ++half) {
      std::vector<float> pos, uv;
      std::vector<uint32_t> idx;
      for (size_t t = 0; t < src.triangles.size(); ++t) {
        if ((part[t] & 1) != half) continue;
        for (int k = 0; k < 3; ++k) {
          const auto& p = src.positions[size_t(src.triangles[t][size_t(k)])];
          pos.insert(pos.end(), {float(p.x()), float(p.y()), float(p.z())});
          uv.insert(uv.end(), {src.corner_uv[t][size_t(k)].x(), 1.f - src.corner_uv[t][size_t(k)].y()});
          idx.push_back(uint32_t(idx.size()));
        }
      }
      Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
      for (size_t i = 0; i < pos.size(); i += 3)
        for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], pos[i + size_t(c)]), hi[c] = std::max(hi[c], pos[i + size_t(c)]);
      const size_t o0 = bin.size();
      put(pos.data(), pos.size() * 4);
      const size_t o1 = bin.size();
      put(uv.data(), uv.size() * 4);
      const size_t o2 = bin.size();
      put(idx.data(), idx.size() * 4);
      char buf[1024];
      std::snprintf(buf, sizeof buf,
                    R"(%s{"byteOffset":%zu,"byteLength":%zu,"buffer":0},{"byteOffset":%zu,"byteLength":%zu,"buffer":0},{"byteOffset":%zu,"byteLength":%zu,"buffer":0})",
                    half ? "," : "", o0, o1 - o0, o1, o2 - o1, o2, bin.size() - o2);
      views += buf;
      std::snprintf(buf, sizeof buf,
                    R"(%s{"bufferView":%d,"componentType":5126,"count":%zu,"type":"VEC3","min":[%g,%g,%g],"max":[%g,%g,%g]},{"bufferView":%d,"componentType":5126,"count":%zu,"type":"VEC2"},{"bufferView":%d,"componentType":5125,"count":%zu,"type":"SCALAR"})",
                    half ? "," : "", view, pos.size() / 3, lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z(), view + 1,
                    uv.size() / 2, view + 2, idx.size());
      accessors += buf;
      std::snprintf(buf, sizeof buf, R"(%s{"attributes":{"POSITION":%d,"TEXCOORD_0":%d},"indices":%d,"material":%d})", half ? "," : "",
                    view, view + 1, view + 2, half);
      prims += buf;
      view += 3;
    }
    writeText(dir / "two.bin", bin);
    writeText(dir / "two.gltf",
              R"({"asset":{"version":"2.0"},"extensionsUsed":["KHR_texture_transform"],"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],)"
              R"("meshes":[{"primitives":[)" + prims + R"(]}],"buffers":[{"uri":"two.bin","byteLength":)" + std::to_string(bin.size()) +
                  R"(}],"bufferViews":[)" + views + R"(],"accessors":[)" + accessors +
                  R"(],"images":[{"uri":"t0.png"},{"uri":"canvas.png"}],"textures":[{"source":0},{"source":1}],)"
                  R"("materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}},)"
                  R"({"pbrMetallicRoughness":{"baseColorTexture":{"index":1,"extensions":{"KHR_texture_transform":{"offset":[0.5,0],"scale":[0.5,1]}}}}}]})");
    // The glTF's triangles are in primitive order: the expected image by the triangle's half.
    std::vector<int> half_of;
    for (int half = 0; half < 2; ++half)
      for (size_t t = 0; t < src.triangles.size(); ++t)
        if ((part[t] & 1) == half) half_of.push_back(half);
    // (the glTF's triangles are in primitive order: its parts by that order)
    std::vector<int> gltf_part;
    for (int half = 0; half < 2; ++half)
      for (size_t t = 0; t < src.triangles.size(); ++t)
        if ((part[t] & 1) == half) gltf_part.push_back(part[t]);
    run("glTF primitives", (dir / "two.gltf").string(), expectedWith([half_of](int t) { return half_of[size_t(t)]; }, same),
        [gltf_part](int t) { return gltf_part[size_t(t)]; });
  }
  for (const auto& c : cases) EXPECT_GE(c.psnr, cases[0].psnr - 1.0) << c.name;
  EXPECT_GE(cases[0].psnr, 40.0);
}

TEST(Parts, EveryPartOfAMultiPartAssetInOneAtlas) {
  // Two parts side by side (the banana and, 0.3 to its right, a copy with the inverted image):
  // both are mapped, packed into one atlas at one texel density, every face of both in the
  // asset, each baked from its own image; and a 5-face fragment is dropped and listed.
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  auto dir = tempDir("parts");
  SourceMesh a = readMesh(corpus("ycb_banana/textured_simple_reoriented.obj"));
  const Image tex = shrink(readColorTexture(a.materials.at(0).base_color, "test"), 4);
  writeImage((dir / "t0.png").string(), tex, ImageEncoding::Png8Srgb);
  const Image t0 = readColorTexture({(dir / "t0.png").string(), {}, ""}, "test");
  writeImage((dir / "t1.png").string(), transformed(t0, 1), ImageEncoding::Png8Srgb);
  std::vector<Image> images = {t0, readColorTexture({(dir / "t1.png").string(), {}, ""}, "test")};
  SourceMesh two = a;
  const size_t n = a.triangles.size(), nv = a.positions.size();
  two.face_material.assign(n, 0);
  for (size_t v = 0; v < nv; ++v) two.positions.push_back(a.positions[v] + Eigen::Vector3d(0.3, 0, 0));
  for (size_t t = 0; t < n; ++t) {
    two.triangles.push_back({a.triangles[t][0] + int(nv), a.triangles[t][1] + int(nv), a.triangles[t][2] + int(nv)});
    two.corner_uv.push_back(a.corner_uv[t]);
    two.face_material.push_back(1);
  }
  // a fragment: a little fan of 5 faces far away
  const int base = int(two.positions.size());
  two.positions.push_back(Eigen::Vector3d(5, 5, 5));
  for (int k = 0; k < 5; ++k) {
    const double a0 = 2 * M_PI * k / 5;
    two.positions.push_back(Eigen::Vector3d(5 + 0.001 * std::cos(a0), 5 + 0.001 * std::sin(a0), 5));
  }
  for (int k = 0; k < 5; ++k) {
    two.triangles.push_back({base, base + 1 + k, base + 1 + (k + 1) % 5});
    two.corner_uv.push_back({Eigen::Vector2f(0.5f, 0.5f), Eigen::Vector2f(0.5f, 0.5f), Eigen::Vector2f(0.5f, 0.5f)});
    two.face_material.push_back(0);
  }
  writeObj((dir / "two.obj").string(), two, {material("m0", "t0.png"), material("m1", "t1.png")}, "two.mtl");
  const AtlasResult r = bake((dir / "two.obj").string(), (dir / "a").string());
  ASSERT_EQ(r.parts.size(), 2u);
  EXPECT_EQ(r.asset.mesh.n_faces(), 2 * n);  // every face of both parts (the banana is closed: no edit adds one)
  const auto report = atlasReport(r, Progress(true));
  EXPECT_EQ(report["atlas"]["parts"]["dropped"].size(), 1u) << report["atlas"]["parts"].dump();
  EXPECT_EQ(report["atlas"]["parts"]["dropped_faces"].get<long>(), 5);
  // Each part in its own rectangle, at one density (area-weighted median per part within 1.25x).
  const double d0 = r.parts[0].texel_density, d1 = r.parts[1].texel_density;
  std::printf("parts: %d x %d at (%d, %d) and %d x %d at (%d, %d); density %.4g vs %.4g; atlas efficiency %.3f\n", r.parts[0].rect.w,
              r.parts[0].rect.h, r.parts[0].rect.x, r.parts[0].rect.y, r.parts[1].rect.w, r.parts[1].rect.h, r.parts[1].rect.x,
              r.parts[1].rect.y, d0, d1, r.asset.layout.stretch.efficiency);
  EXPECT_LE(std::max(d0, d1) / std::min(d0, d1), 1.25);
  EXPECT_EQ(r.asset.layout.stretch.flipped, 0);
  for (const auto& uv : r.asset.layout.uv) {
    EXPECT_GE(uv.x(), 0.0);
    EXPECT_LE(uv.x(), 1.0);
  }
  // Colour: each part from its own image, >= 40 dB away from the parts' borders.
  const double psnr = psnrOf(r, (dir / "a" / "color.png").string(),
                             [&](int t, const Eigen::Vector3d&, const Eigen::Vector2d& st) {
                               float c[3];
                               sampleBilinear(images[size_t(t) < n ? 0 : 1], st.x(), st.y(), Wrap::Repeat, Wrap::Repeat, c);
                               return Eigen::Vector3f(c[0], c[1], c[2]);
                             });
  std::printf("two parts: colour round trip %.2f dB\n", psnr);
  EXPECT_GE(psnr, 40.0);
  // --component 1: the copy alone, the other part listed as not asked for.
  AtlasRequest one;
  one.map.input = (dir / "two.obj").string();
  one.map.clean.component = 1;
  one.layout.size = 256;
  one.bake.bakes = {"checker"};
  Progress p(true);
  const AtlasResult c = computeAtlas(one, p);
  EXPECT_TRUE(c.parts.empty());
  EXPECT_EQ(c.asset.mesh.n_faces(), n);
}

TEST(Parts, CorpusCharacterAndRangeScanKeepEveryPart) {
  // ogre: 44 components (eyes, teeth, nails); lato000: a range scan with fragments. Every
  // component the rule keeps is in the atlas (face counts against the input's components),
  // the others listed; the GLB of every part passes the validator.
  if (!haveCorpus()) GTEST_SKIP() << "../shared/meshes not found: corpus tests skipped";
  auto dir = tempDir("parts_corpus");
  for (const char* f : {"ogre.obj", "meshlab_rangemap_lato000.ply"}) {
    const AtlasResult r = bake(corpus(f), (dir / (std::string(f) + "_a")).string(), 1024);
    const CleanReport& C = r.map.surface.clean.report;
    const PartRule rule;
    long want_parts = 0, want_dropped = 0;
    for (size_t k = 0; k < C.components.size(); ++k) (k == 0 || isPart(C, k, rule) ? want_parts : want_dropped) += 1;
    const auto j = atlasReport(r, Progress(true));
    const auto& parts = j["atlas"]["parts"];
    std::printf("%s: %zu components, %zu parts mapped, %zu dropped (%ld faces, %.4f of the area); atlas %dx%d efficiency %.3f\n", f,
                C.components.size(), parts["mapped"].size(), parts["dropped"].size(), parts["dropped_faces"].get<long>(),
                parts["dropped_area_share"].get<double>(), r.asset.layout.width, r.asset.layout.height,
                r.asset.layout.stretch.efficiency);
    EXPECT_EQ(long(parts["mapped"].size()), want_parts) << f;
    EXPECT_EQ(long(parts["dropped"].size()), want_dropped) << f;
    // Each part's faces: its component's, plus what its own edits added (splits kept).
    long faces = 0;
    for (size_t k = 0; k < r.parts.size(); ++k) {
      EXPECT_GE(r.parts[k].faces, C.components[size_t(r.parts[k].component)].faces) << f << " part " << k;
      faces += r.parts[k].faces;
    }
    EXPECT_EQ(long(r.asset.mesh.n_faces()), faces) << f;
    // Every input face of every mapped component is in the asset (its source triangles).
    std::set<int> origins(r.asset.face_map.begin(), r.asset.face_map.end());
    long component_faces = 0;
    for (const auto& p : r.parts) component_faces += C.components[size_t(p.component)].faces;
    EXPECT_EQ(long(origins.size()), component_faces) << f;
    EXPECT_EQ(r.asset.layout.stretch.flipped, 0) << f;
    if (std::string(f) != "ogre.obj") continue;  // (lato000's even layout alone takes 18 s: one GLB is enough)
    // Quads: every part remeshed (its share of the count), one OBJ group per part.
    const std::string qobj = (dir / "ogre_quads.obj").string();
    RunResult q = runCli("quad " + corpus(f) + " -o " + qobj + " --quads 6000 --quiet --json " + qobj + ".json");
    ASSERT_EQ(q.exit_code, 0) << q.err;
    const auto qj = nlohmann::json::parse(readBytes(qobj + ".json"));
    EXPECT_EQ(long(qj["parts"]["mapped"].size()), want_parts);
    long groups = 0, quads = 0;
    for (const auto& p : qj["parts"]["mapped"]) {
      EXPECT_GT(p["quads"].get<long>(), 0);
      EXPECT_EQ(p["flipped"].get<long>(), 0) << p.dump();
      quads += p["quads"].get<long>();
    }
    const std::string qtext = readBytes(qobj);
    for (size_t at = qtext.find("\no part_"); at != std::string::npos; at = qtext.find("\no part_", at + 1)) ++groups;
    EXPECT_EQ(groups, want_parts);
    EXPECT_EQ(qj["parts"]["quads"].get<long>(), quads);
    std::printf("%s: %ld quads in %ld groups\n", f, quads, groups);
    const std::string glb = (dir / (std::string(f) + ".glb")).string();
    ASSERT_EQ(runCli("export " + corpus(f) + " -o " + glb + " --size 1024 --quiet").exit_code, 0) << f;
    const std::string cmd = "node " + std::string(SLITMAP_SOURCE_DIR) + "/tools/clients/validate.mjs " + glb + " > " + glb + ".v 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << readBytes(glb + ".v");
    EXPECT_NE(readBytes(glb + ".v").find("\"errors\":0"), std::string::npos) << readBytes(glb + ".v");
    EXPECT_EQ(long(readMesh(glb).triangles.size()), faces) << f;
  }
}
