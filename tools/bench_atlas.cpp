// Benchmark of `slitmap atlas` (not a test): a generated 1M-triangle sheet with planar UVs
// and a procedural 2048^2 base-colour texture, baked (color + normal) at 4096^2 (square)
// and at the rectangle's own aspect. Each run in a fresh process; medians of R runs.
//
// usage: slitmap_bench_atlas [--faces 1000000] [--size 4096] [--repeats 3] [--dir /tmp]
#include <malloc.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "slitmap/jobs/atlas_job.h"
#include "slitmap/jobs/export_job.h"
#include "slitmap/io/generate.h"
#include "slitmap/image/image_io.h"
#include "bench_child.h"

using namespace slitmap;
using slitmap::bench::measureInChild;
using slitmap::bench::median;

namespace {

std::map<std::string, double> runOnce(const std::string& obj, const std::string& out, int size, bool square) {
  AtlasRequest req;
  req.map.input = obj;
  req.out_dir = out;
  req.layout.size = size;
  req.layout.square = square;
  req.bake.bakes = {"color", "normal"};
  Progress p(true);
  AtlasResult r = runAtlas(req, p);
  std::map<std::string, double> t;
  double map_total = 0;
  for (const auto& [k, v] : p.timings()) {
    t[k] = v;
    if (k != "texture" && k != "layout" && k != "bake" && k != "write") map_total += v;
  }
  t["map"] = map_total;
  t["texels"] = double(r.layout.width) * r.layout.height;
  t["coverage"] = r.bake.coverage;
  t["peak_mb"] = peakMemoryMiB();
  return t;
}

// The glTF stage: export with two 4096^2 textures; time of the GLB writing (PNG encoding
// in memory included) beyond the bakes.
std::map<std::string, double> exportOnce(const std::string& obj, const std::string& glb, int size) {
  ExportRequest req;
  req.atlas.map.input = obj;
  req.atlas.layout.size = size;
  req.atlas.layout.square = true;
  req.atlas.bake.bakes = {"color", "normal"};
  req.output = glb;
  Progress p(true);
  ExportResult r = runExport(req, p);
  std::map<std::string, double> t;
  for (const auto& [k, v] : p.timings()) t[k] = v;
  t["glb_bytes"] = double(r.gltf.bytes);
  return t;
}


}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  long faces = 1000000;
  int size = 4096, repeats = 3;
  std::string dir = "/tmp";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--faces")) faces = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--size")) size = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
  }
  SourceMesh m = makeBenchmarkSheet(faces);
  m.corner_uv.clear();
  for (const auto& t : m.triangles) {
    std::array<Eigen::Vector2f, 3> uv;
    for (int k = 0; k < 3; ++k) {
      const auto& p = m.positions[size_t(t[size_t(k)])];
      uv[size_t(k)] = Eigen::Vector2f(float((p.x() + 1) / 2), float((p.y() + 1) / 2));
    }
    m.corner_uv.push_back(uv);
  }
  const std::string base = dir + "/slitmap_bench_atlas";
  Image tex(2048, 2048, 3);
  for (int y = 0; y < 2048; ++y)
    for (int x = 0; x < 2048; ++x) {
      float* p = tex.at(x, y);
      p[0] = 0.5f + 0.5f * std::sin(x * 0.05f);
      p[1] = 0.5f + 0.5f * std::cos(y * 0.03f);
      p[2] = ((x / 64 + y / 64) % 2) ? 0.8f : 0.2f;
    }
  writeImage(base + "_tex.png", tex, ImageEncoding::Png8Srgb);
  {
    FILE* f = std::fopen((base + ".mtl").c_str(), "wb");
    std::fprintf(f, "newmtl m\nmap_Kd slitmap_bench_atlas_tex.png\n");
    std::fclose(f);
  }
  writeSourceObj(base + ".obj", m, "slitmap_bench_atlas.mtl", "m");
  std::printf("| triangles | image | texels | map (s) | texture load | layout | bake color+normal | write PNGs + OBJ (concurrent) | "
              "atlas beyond map | peak MB | coverage |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (bool square : {true, false}) {
    std::map<std::string, std::vector<double>> runs;
    for (int r = 0; r < repeats; ++r)
      for (const auto& [k, v] : measureInChild([&] { return runOnce(base + ".obj", base + "_out", size, square); })) runs[k].push_back(v);
    auto md = [&](const char* k) { return median(runs[k]); };
    const double beyond = md("texture") + md("layout") + md("bake") + md("write");
    std::printf("| %zu | %s | %.0f | %.3f | %.3f | %.3f | **%.3f** | %.3f | %.3f | %.0f | %.4f |\n", m.triangles.size(),
                square ? "4096x4096 (--aspect 1)" : "natural aspect", md("texels"), md("map"), md("texture"), md("layout"),
                md("bake"), md("write"), beyond, md("peak_mb"), md("coverage"));
    std::fflush(stdout);
  }
  {
    std::map<std::string, std::vector<double>> runs;
    for (int r = 0; r < repeats; ++r)
      for (const auto& [k, v] : measureInChild([&] { return exportOnce(base + ".obj", base + ".glb", size); })) runs[k].push_back(v);
    std::printf("\nGLB export, %zu triangles, two %dx%d textures: glTF stage (PNG encoding + GLB write) %.3f s, "
                "%.0f MB file (bake %.3f s before it)\n",
                m.triangles.size(), size, size, median(runs["gltf"]), median(runs["glb_bytes"]) / 1e6, median(runs["bake"]));
  }
  std::printf("(medians of %d runs, each in a fresh process)\n", repeats);
  return 0;
}
