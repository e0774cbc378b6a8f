// slitmap_bench_textures: the texture side of issue 23, measured.
//
//   slitmap_bench_textures psnr ATLAS_DIR      PSNR of ATLAS_DIR/color.png through atlas.obj
//                                               against the generated scan's analytic colour
//                                               (io/generate.h scanColor), 200k area-weighted
//                                               points of the written mesh (8-bit sRGB scale)
//   slitmap_bench_textures lookups IMAGE [N]   ns per filtered lookup: slitmap's TextureImage
//                                               (trilinear, table decode) beside OpenImageIO's
//                                               TextureSystem (same points, same footprint),
//                                               N lookups each (default 4M), one thread
// Prints one line of JSON. Run by tools/bench_textures.sh.
#include <OpenImageIO/texture.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "slitmap/atlas/texture_set.h"
#include "slitmap/image/image_io.h"
#include "slitmap/io/generate.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/util/error.h"

using namespace slitmap;

namespace {

int psnr(const std::string& dir) {
  const SourceMesh m = readMesh(dir + "/atlas.obj");
  const Image atl = readColorTexture({dir + "/color.png", {}, ""}, "bench");
  std::vector<double> cum;
  double total = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d& a = m.positions[size_t(t[0])];
    total += 0.5 * (m.positions[size_t(t[1])] - a).cross(m.positions[size_t(t[2])] - a).norm();
    cum.push_back(total);
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(0, 1);
  double se = 0;
  const int n = 200000;
  for (int s = 0; s < n; ++s) {
    const size_t f = size_t(std::lower_bound(cum.begin(), cum.end(), U(rng) * total) - cum.begin());
    double a = U(rng), b = U(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    const double w[3] = {1 - a - b, a, b};
    Eigen::Vector3d p(0, 0, 0);
    Eigen::Vector2d uv(0, 0);
    for (int k = 0; k < 3; ++k) {
      p += w[k] * m.positions[size_t(m.triangles[f][size_t(k)])];
      uv += w[k] * m.corner_uv[f][size_t(k)].cast<double>();
    }
    const Eigen::Vector3f want = scanColor(p.x(), p.y());
    float got[3];
    sampleBilinear(atl, uv.x(), uv.y(), Wrap::Repeat, Wrap::Clamp, got);
    for (int c = 0; c < 3; ++c) {
      const double d = linearToSrgb(want[c]) - linearToSrgb(got[c]);
      se += d * d;
    }
  }
  std::printf("{\"psnr_db\": %.3f, \"points\": %d, \"faces\": %zu}\n", 10 * std::log10(1.0 / (se / (3.0 * n))), n,
              m.triangles.size());
  return 0;
}

int lookups(const std::string& image, long n) {
  const TextureImage T = readTextureImage({image, {}, ""}, "bench");
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> U(0, 1);
  std::vector<float> s(static_cast<size_t>(n)), t(static_cast<size_t>(n));
  for (long i = 0; i < n; ++i) s[size_t(i)] = U(rng), t[size_t(i)] = U(rng);
  const double footprint = 4.0 / T.width();  // a 4x minification: lod 2
  double sum = 0;
  auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < n; ++i) {
    float c[3];
    T.sample(s[size_t(i)], t[size_t(i)], 2.0, Wrap::Repeat, Wrap::Repeat, c);
    sum += c[0];
  }
  const double ours = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  OIIO::TextureSystem* ts = OIIO::TextureSystem::create(true);
  ts->attribute("automip", 1);
  ts->attribute("max_memory_MB", 4096.0f);
  OIIO::TextureOpt opt;
  opt.swrap = opt.twrap = OIIO::TextureOpt::WrapPeriodic;
  opt.mipmode = OIIO::TextureOpt::MipModeTrilinear;
  const OIIO::ustring name(image);
  OIIO::TextureSystem::Perthread* pt = ts->get_perthread_info();
  OIIO::TextureSystem::TextureHandle* h = ts->get_texture_handle(name, pt);
  float warm[3];
  ts->texture(h, pt, opt, 0.5f, 0.5f, float(footprint), 0, 0, float(footprint), 3, warm);  // builds the MIP levels
  t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < n; ++i) {
    float c[3];
    ts->texture(h, pt, opt, s[size_t(i)], t[size_t(i)], float(footprint), 0, 0, float(footprint), 3, c);
    sum += c[0];
  }
  const double theirs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  OIIO::TextureSystem::destroy(ts);
  std::printf("{\"image\": \"%s\", \"lookups\": %ld, \"slitmap_ns\": %.1f, \"oiio_texturesystem_ns\": %.1f, \"ratio\": %.2f, \"checksum\": %.3f}\n",
              image.c_str(), n, 1e9 * ours / double(n), 1e9 * theirs / double(n), theirs / ours, sum);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string what = argc > 1 ? argv[1] : "";
    if (what == "psnr" && argc == 3) return psnr(argv[2]);
    if (what == "lookups" && (argc == 3 || argc == 4)) return lookups(argv[2], argc == 4 ? std::atol(argv[3]) : 4000000);
    std::fprintf(stderr, "usage: slitmap_bench_textures psnr ATLAS_DIR | lookups IMAGE [N]\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slitmap_bench_textures: %s\n", e.what());
    return 2;
  }
}
