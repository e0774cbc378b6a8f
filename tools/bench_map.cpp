// Benchmark of `slitmap map` (not a test): generated bumpy sheets with 8 boundary loops at
// several sizes, each run in a fresh child process (so peak memory is per size), R repeats,
// medians printed as a Markdown table. Also times, on the same meshes, the floor any linear
// conformal map pays: one CHOLMOD factorization + solve of the Dirichlet cotan Laplacian,
// with AMD and with METIS ordering.
//
// usage: slitmap_bench [--sizes 10000,100000,1000000,4000000] [--repeats 3] [--dir /tmp]
#include <malloc.h>

#include <Eigen/Sparse>
#include <cmath>
#include <memory>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "slitmap/map/cotan_laplacian.h"
#include "slitmap/io/generate.h"
#include "slitmap/jobs/pipeline.h"
#include "bench_child.h"
#include "slitmap/map/sparse_solver.h"

using namespace slitmap;
using slitmap::bench::measureInChild;
using slitmap::bench::median;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

void writeBinaryPly(const std::string& path, const SourceMesh& m) {
  FILE* f = std::fopen(path.c_str(), "wb");
  std::fprintf(f, "ply\nformat binary_little_endian 1.0\nelement vertex %zu\nproperty float x\nproperty float y\n"
                  "property float z\nelement face %zu\nproperty list uchar int vertex_indices\nend_header\n",
               m.positions.size(), m.triangles.size());
  for (const auto& p : m.positions) {
    float xyz[3] = {float(p.x()), float(p.y()), float(p.z())};
    std::fwrite(xyz, 4, 3, f);
  }
  for (const auto& t : m.triangles) {
    unsigned char n = 3;
    std::fwrite(&n, 1, 1, f);
    std::fwrite(t.data(), 4, 3, f);
  }
  std::fclose(f);
}

// One measurement in this process; returns "key=value" pairs.
std::map<std::string, double> measure(const std::string& ply, Ordering floor_ordering, bool floor_only) {
  std::map<std::string, double> out;
  if (!floor_only) {
    MapRequest req;
    req.input = ply;
    Progress p(true);
    const double t0 = now();
    MapResult r = runSlitMap(req, p);
    out["total"] = now() - t0;
    for (const auto& [k, v] : p.timings()) out[k] = v;
    out["faces"] = double(r.surface.clean.mesh.n_faces());
    out["flipped"] = double(r.quality.flipped_triangles);
    out["residual"] = std::max(r.map.residual_u, r.map.residual_v);
    out["peak_mb"] = peakMemoryMiB();
    return out;
  }
  // The floor: Dirichlet cotan Laplacian on the cleaned mesh, one factorization + solve.
  PreparedSurface s;
  Progress quiet(true);
  prepareSurface(ply, {}, {}, quiet, s);
  const TriMesh& M = s.clean.mesh;
  const double t0 = now();
  std::vector<int> col(M.n_vertices(), -1);
  int n = 0;
  for (auto v : M.vertices())
    if (!M.is_boundary(v)) col[size_t(v.idx())] = n++;
  const auto ew = edgeCotanWeights(M, halfedgeCotanWeights(M));
  const Eigen::SparseMatrix<double> A = assembleReducedLaplacian(M, ew, col, n);
  const double t1 = now();
  SpdSolver solver(floor_ordering);
  solver.factorize(A);
  const double t2 = now();
  double res = 0;
  Eigen::VectorXd x = solver.solve(Eigen::VectorXd::Ones(n), &res);
  const double t3 = now();
  out["assemble"] = t1 - t0;
  out["analyze"] = solver.analyzeSeconds();
  out["factor"] = solver.factorSeconds();
  out["solve"] = t3 - t2;
  out["floor"] = t3 - t1;
  out["residual"] = res;
  return out;
}


}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);  // as the CLI does (src/cli/main.cpp)
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  std::vector<long> sizes = {10000, 100000, 1000000, 4000000};
  int repeats = 3;
  std::string dir = "/tmp";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      std::stringstream ss(argv[i + 1]);
      std::string t;
      while (std::getline(ss, t, ',')) sizes.push_back(std::stol(t));
    } else if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
  }
  std::printf("| triangles | load | clean | topology | assemble | factorize | solve u | cut | solve v | quality | total map "
              "| peak MB | floor AMD (analyze+factor / solve) | floor METIS | map / floor AMD | flipped |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  double prev_total = 0, prev_faces = 0;
  std::vector<std::string> growth;
  for (long target : sizes) {
    const std::string ply = dir + "/slitmap_bench_" + std::to_string(target) + ".ply";
    writeBinaryPly(ply, makeBenchmarkSheet(target));
    std::map<std::string, std::vector<double>> runs, famd, fmetis;
    for (int r = 0; r < repeats; ++r) {
      for (const auto& [k, v] : measureInChild([&] { return measure(ply, Ordering::Amd, false); })) runs[k].push_back(v);
      for (const auto& [k, v] : measureInChild([&] { return measure(ply, Ordering::Amd, true); })) famd[k].push_back(v);
      for (const auto& [k, v] : measureInChild([&] { return measure(ply, Ordering::Metis, true); })) fmetis[k].push_back(v);
    }
    auto m = [&](const char* k) { return median(runs[k]); };
    const double faces = m("faces"), total = m("total");
    std::printf("| %.0f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | %.3f | **%.3f** | %.0f | %.3f (%.3f+%.3f / %.3f) | "
                "%.3f (%.3f+%.3f) | %.2f | %.0f |\n",
                faces, m("load"), m("clean"), m("topology"), m("assemble"), m("factorize"), m("solve_u"), m("cut"),
                m("solve_v"), m("quality"), total, m("peak_mb"), median(famd["floor"]), median(famd["analyze"]),
                median(famd["factor"]), median(famd["solve"]), median(fmetis["floor"]), median(fmetis["analyze"]),
                median(fmetis["factor"]), total / median(famd["floor"]), m("flipped"));
    std::fflush(stdout);
    if (prev_total > 0) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "%.0f -> %.0f: exponent %.2f", prev_faces, faces,
                    std::log(total / prev_total) / std::log(faces / prev_faces));
      growth.push_back(buf);
    }
    prev_total = total;
    prev_faces = faces;
    std::remove(ply.c_str());
  }
  std::printf("\nGrowth of total map time (t ~ n^k):\n");
  for (const auto& g : growth) std::printf("  %s\n", g.c_str());
  std::printf("(medians of %d runs; each run in a fresh process)\n", repeats);
  return 0;
}
