// Benchmark of the even layout's cost (not a test): `atlas` (default size 2048, colour bake)
// with the conformal and with the even layout, on the 1M-triangle benchmark sheet and on the
// Stanford bunny midpoint-subdivided twice (1.1M triangles, when the corpus folder exists).
// Each run in a fresh process; medians of R runs. "extra" is what the even layout adds to
// the whole conformal atlas command, as a ratio of it (issue target <= 1, goal 0.5).
//
// usage: slitmap_bench_layout [--repeats 3] [--dir /tmp] [--corpus ../shared/meshes] [--fine]
//   --fine  also the even layout solved on the mesh itself (--layout-coarse 0; minutes per run)
#include <malloc.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bench_child.h"
#include "slitmap/io/generate.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/jobs/atlas_job.h"

using namespace slitmap;
using slitmap::bench::measureInChild;
using slitmap::bench::median;

namespace {

std::map<std::string, double> runOnce(const std::string& obj, const std::string& out, LayoutKind kind, long coarse) {
  AtlasRequest req;
  req.map.input = obj;
  req.out_dir = out;
  req.layout.layout = kind;
  req.layout.even.coarse_faces = coarse;
  Progress p(true);
  const AtlasResult r = runAtlas(req, p);
  std::map<std::string, double> t;
  double total = 0;
  t["layout"] = 0;
  for (const auto& [k, v] : p.timings()) {
    total += v;
    if (k == "layout") t["layout"] = v;
  }
  t["total"] = total;
  t["efficiency"] = r.layout.stretch.efficiency;
  t["even"] = r.layout.kind == LayoutKind::Even ? 1 : 0;
  t["coarse_faces"] = double(r.layout.even.coarse_faces);
  t["peak_mb"] = peakMemoryMiB();
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  int repeats = 3;
  bool fine = false;
  std::string dir = "/tmp", corpus = "../shared/meshes";
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--fine")) fine = true;
    else if (i + 1 < argc && !std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[++i]);
    else if (i + 1 < argc && !std::strcmp(argv[i], "--dir")) dir = argv[++i];
    else if (i + 1 < argc && !std::strcmp(argv[i], "--corpus")) corpus = argv[++i];
  }
  std::vector<std::pair<std::string, std::string>> meshes;  // name, OBJ
  const std::string sheet = dir + "/slitmap_bench_layout_sheet.obj";
  writeSourceObj(sheet, makeBenchmarkSheet(1000000), "", "");
  meshes.emplace_back("benchmark sheet", sheet);
  const std::string bunny_ply = corpus + "/stanford_bun_zipper.ply";
  if (std::filesystem::exists(bunny_ply)) {
    SourceMesh b = readMesh(bunny_ply);
    b.corner_uv.clear();
    subdivideMidpoint(b, 2);
    const std::string bunny = dir + "/slitmap_bench_layout_bunny.obj";
    writeSourceObj(bunny, b, "", "");
    meshes.emplace_back("stanford_bun_zipper, subdivided twice", bunny);
  } else {
    std::printf("(skipped the subdivided bunny: %s not found)\n", bunny_ply.c_str());
  }
  std::printf("| mesh | triangles | layout | atlas (s) | layout stage (s) | extra over conformal | efficiency | coarse faces | peak MB |\n"
              "|---|---|---|---|---|---|---|---|---|\n");
  for (const auto& mesh : meshes) {
    const std::string name = mesh.first, obj = mesh.second;  // lambdas below capture these
    const long triangles = long(readMesh(obj).triangles.size());
    struct Variant {
      const char* label;
      LayoutKind kind;
      long coarse;
    };
    std::vector<Variant> variants = {{"conformal", LayoutKind::Conformal, 50000}, {"even", LayoutKind::Even, 50000}};
    if (fine) variants.push_back({"even, --layout-coarse 0", LayoutKind::Even, 0});
    double conformal_total = 0;
    for (const auto& v : variants) {
      std::map<std::string, std::vector<double>> runs;
      for (int r = 0; r < repeats; ++r)
        for (const auto& [k, x] : measureInChild([&] { return runOnce(obj, dir + "/slitmap_bench_layout_out", v.kind, v.coarse); }))
          runs[k].push_back(x);
      auto md = [&](const char* k) { return median(runs[k]); };
      if (v.kind == LayoutKind::Conformal) conformal_total = md("total");
      const double extra = v.kind == LayoutKind::Conformal ? 0.0 : (md("total") - conformal_total) / conformal_total;
      std::printf("| %s | %ld | %s%s | %.2f | %.2f | %s | %.4f | %.0f | %.0f |\n", name.c_str(), triangles, v.label,
                  v.kind == LayoutKind::Even && md("even") < 1 ? " (fell back)" : "", md("total"), md("layout"),
                  v.kind == LayoutKind::Conformal ? "—" : (std::to_string(extra).substr(0, 5) + "×").c_str(), md("efficiency"),
                  md("coarse_faces"), md("peak_mb"));
      std::fflush(stdout);
    }
  }
  std::printf("(medians of %d runs, each in a fresh process)\n", repeats);
  return 0;
}
