// Benchmark of `slitmap map` (not a test): generated bumpy sheets with 8 boundary loops at
// several sizes, each run in a fresh child process (so peak memory is per run), R repeats,
// medians printed as a Markdown table. The map runs twice per size, with --solver cholmod
// and with --solver amg (hypre BoomerAMG-PCG), side by side. Also times, on the same
// meshes, the floor any linear conformal map with a direct solver pays: one CHOLMOD
// factorization + solve of the Dirichlet cotan Laplacian, with AMD (and METIS up to 4M
// triangles: its analysis alone takes longer than the map beyond).
// CHOLMOD runs are skipped above --cholmod-max triangles (the 20M factor needs ~16 GB).
// --plot FILE.png draws time and peak memory against size with gnuplot (if installed).
//
// usage: slitmap_bench [--sizes 10000,100000,1000000,4000000,10000000,20000000] [--repeats 3] [--dir /tmp]
//                      [--large-repeats 1] [--cholmod-max 10000000] [--plot bench.png]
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
std::map<std::string, double> measure(const std::string& ply, Ordering floor_ordering, bool floor_only,
                                      SolverKind method = SolverKind::Cholmod) {
  std::map<std::string, double> out;
  if (!floor_only) {
    MapRequest req;
    req.input = ply;
    req.map.solver = method;
    Progress p(true);
    const double t0 = now();
    MapResult r = runSlitMap(req, p);
    out["total"] = now() - t0;
    for (const auto& [k, v] : p.timings()) out[k] = v;
    out["faces"] = double(r.surface.clean.mesh.n_faces());
    out["flipped"] = double(r.quality.flipped_triangles);
    out["residual"] = std::max(r.map.residual_u, r.map.residual_v);
    out["peak_mb"] = peakMemoryMiB();
    out["iterations"] = double(r.map.iterations);
    out["log_rho"] = r.map.log_rho;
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


// Time and peak memory against size, drawn by gnuplot from a data file beside the PNG.
void plot(const std::string& png, const std::string& data) {
  const std::string script = png + ".gp";
  FILE* f = std::fopen(script.c_str(), "w");
  if (!f) return;
  std::fprintf(f,
               "set terminal pngcairo size 1100,450 font ',10'\nset output '%s'\nset multiplot layout 1,2\n"
               "set logscale xy\nset grid\nset key top left reverse Left box opaque\nset xlabel 'triangles'\n"
               "set ylabel 'seconds'\nset title 'slitmap map: time'\n"
               "plot '%s' u 1:2 w lp t 'map, CHOLMOD', '' u 1:4 w lp t 'map, AMG-PCG', '' u 1:6 w lp dt 2 t 'floor: AMD factor+solve'\n"
               "set ylabel 'MB'\nset title 'slitmap map: peak memory'\n"
               "plot '%s' u 1:3 w lp t 'CHOLMOD', '' u 1:5 w lp t 'AMG-PCG', 10240 w l dt 3 t '10 GB'\n"
               "unset multiplot\n",
               png.c_str(), data.c_str(), data.c_str());
  std::fclose(f);
  const std::string cmd = "gnuplot '" + script + "' 2>&1";
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::printf("\n(no gnuplot: install gnuplot-nox for the plot; data in %s)\n", data.c_str());
    return;
  }
  if (std::system(cmd.c_str()) == 0) std::printf("\nplot: %s (data %s)\n", png.c_str(), data.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);  // as the CLI does (src/cli/main.cpp)
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  std::vector<long> sizes = {10000, 100000, 1000000, 4000000, 10000000, 20000000};
  int repeats = 3, large_repeats = 1;  // above 4M triangles: one run takes minutes
  long cholmod_max = 10000000, metis_max = 4000000;
  std::string dir = "/tmp", png;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--sizes")) {
      sizes.clear();
      std::stringstream ss(argv[i + 1]);
      std::string t;
      while (std::getline(ss, t, ',')) sizes.push_back(std::stol(t));
    } else if (!std::strcmp(argv[i], "--repeats")) repeats = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--dir")) dir = argv[i + 1];
    else if (!std::strcmp(argv[i], "--cholmod-max")) cholmod_max = std::atol(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--plot")) png = argv[i + 1];
    else if (!std::strcmp(argv[i], "--large-repeats")) large_repeats = std::atoi(argv[i + 1]);
  }
  std::printf("| triangles | load | clean | topology | assemble | CHOLMOD factorize + 2 solves | **map, CHOLMOD** | peak MB "
              "| AMG setup + 2 solves (iterations) | **map, AMG** | peak MB | MB per Mtri (best) "
              "| floor AMD (analyze+factor / solve) | floor METIS | best map / floor AMD | flipped (CHOLMOD / AMG) |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  struct Row { double faces, chol, chol_mb, amg, amg_mb, floor; };
  std::vector<Row> rows;
  for (long target : sizes) {
    const std::string ply = dir + "/slitmap_bench_" + std::to_string(target) + ".ply";
    writeBinaryPly(ply, makeBenchmarkSheet(target));
    const bool chol = target <= cholmod_max, metis = target <= metis_max;
    std::map<std::string, std::vector<double>> runs, amg, famd, fmetis;
    const int reps = target > metis_max ? large_repeats : repeats;
    for (int r = 0; r < reps; ++r) {
      if (chol) {
        for (const auto& [k, v] : measureInChild([&] { return measure(ply, Ordering::Amd, false); })) runs[k].push_back(v);
        for (const auto& [k, v] : measureInChild([&] { return measure(ply, Ordering::Amd, true); })) famd[k].push_back(v);
      }
      for (const auto& [k, v] : measureInChild([&] { return measure(ply, Ordering::Amd, false, SolverKind::Amg); }))
        amg[k].push_back(v);
      if (metis)
        for (const auto& [k, v] : measureInChild([&] { return measure(ply, Ordering::Metis, true); })) fmetis[k].push_back(v);
    }
    auto m = [&](const char* k) { return median(runs[k]); };
    auto a = [&](const char* k) { return median(amg[k]); };
    auto& base = chol ? runs : amg;  // the stages before the solver are the same code in both
    auto b = [&](const char* k) { return median(base[k]); };
    const double faces = b("faces"), total = m("total"), atotal = a("total"), floor_amd = median(famd["floor"]);
    const double best = chol ? std::min(total, atotal) : atotal;
    const double best_mb = chol && total < atotal ? m("peak_mb") : a("peak_mb");
    char cholcol[160] = "skipped", cholt[32] = "—", cholmb[32] = "—", floorc[160] = "—", metisc[96] = "—", ratio[32] = "—";
    if (chol) {
      std::snprintf(cholcol, sizeof cholcol, "%.3f + %.3f", m("factorize"), m("solve_u") + m("solve_v"));
      std::snprintf(cholt, sizeof cholt, "**%.3f**", total);
      std::snprintf(cholmb, sizeof cholmb, "%.0f", m("peak_mb"));
      std::snprintf(floorc, sizeof floorc, "%.3f (%.3f+%.3f / %.3f)", floor_amd, median(famd["analyze"]),
                    median(famd["factor"]), median(famd["solve"]));
      std::snprintf(ratio, sizeof ratio, "%.2f", best / floor_amd);
    }
    if (metis)
      std::snprintf(metisc, sizeof metisc, "%.3f (%.3f+%.3f)", median(fmetis["floor"]), median(fmetis["analyze"]),
                    median(fmetis["factor"]));
    char flips[48];
    if (chol) std::snprintf(flips, sizeof flips, "%.0f / %.0f", m("flipped"), a("flipped"));
    else std::snprintf(flips, sizeof flips, "— / %.0f", a("flipped"));
    std::printf("| %.0f | %.3f | %.3f | %.3f | %.3f | %s | %s | %s | %.3f + %.3f (%.0f) | **%.3f** | %.0f | %.0f | %s | %s | %s | %s |\n",
                faces, b("load"), b("clean"), b("topology"), b("assemble"), cholcol, cholt, cholmb, a("factorize"),
                a("solve_u") + a("solve_v"), a("iterations"), atotal, a("peak_mb"), best_mb / (faces / 1e6), floorc,
                metisc, ratio, flips);
    std::fflush(stdout);
    rows.push_back({faces, chol ? total : NAN, chol ? m("peak_mb") : NAN, atotal, a("peak_mb"), chol ? floor_amd : NAN});
    std::remove(ply.c_str());
  }
  std::printf("\nGrowth of the map's time, t ~ n^k (CHOLMOD / AMG):\n");
  for (size_t i = 1; i < rows.size(); ++i) {
    const double lr = std::log(rows[i].faces / rows[i - 1].faces);
    std::printf("  %.0f -> %.0f: %.2f / %.2f\n", rows[i - 1].faces, rows[i].faces, std::log(rows[i].chol / rows[i - 1].chol) / lr,
                std::log(rows[i].amg / rows[i - 1].amg) / lr);
  }
  // From the first size of at least 1M triangles to the last (issue 11: <= n^1.15).
  for (const auto& r0 : rows)
    if (r0.faces >= 9e5 && &r0 != &rows.back()) {
      std::printf("  %.0f -> %.0f (AMG): %.2f\n", r0.faces, rows.back().faces,
                  std::log(rows.back().amg / r0.amg) / std::log(rows.back().faces / r0.faces));
      break;
    }
  std::printf("(medians of %d runs, %d above %ld triangles; each run in a fresh process)\n", repeats, large_repeats,
              metis_max);
  // Issue 11's bars, checked on this run's rows: map <= 1.0x the AMD floor at 1M and 4M;
  // at 20M <= 120 s and <= 10 GB; growth from 1M to the largest size <= n^1.15.
  std::printf("\nTargets (issue 11):\n");
  const Row* first_large = nullptr;
  for (const auto& r : rows) {
    const double best = std::isnan(r.chol) ? r.amg : std::min(r.chol, r.amg);
    if (r.faces >= 9e5 && !first_large) first_large = &r;
    if (r.faces >= 9e5 && r.faces < 5e6 && !std::isnan(r.floor))
      std::printf("  %.0f triangles: best map %.2fx the AMD floor (<= 1.0): %s\n", r.faces, best / r.floor,
                  best <= r.floor ? "met" : "not met");
    if (r.faces >= 1.9e7) {
      const double mb = std::isnan(r.chol) || r.amg < r.chol ? r.amg_mb : r.chol_mb;
      std::printf("  %.0f triangles: %.1f s (<= 120), %.0f MB peak (<= 10240): %s\n", r.faces, best, mb,
                  best <= 120 && mb <= 10240 ? "met" : "not met");
    }
  }
  if (first_large && first_large != &rows.back()) {
    const double k = std::log(rows.back().amg / first_large->amg) / std::log(rows.back().faces / first_large->faces);
    std::printf("  growth %.0f -> %.0f (AMG): n^%.2f (<= 1.15): %s\n", first_large->faces, rows.back().faces, k,
                k <= 1.15 ? "met" : "not met");
  }
  if (!png.empty()) {
    const std::string data = png + ".dat";
    if (FILE* f = std::fopen(data.c_str(), "w")) {
      std::fprintf(f, "# triangles map_cholmod_s peak_cholmod_mb map_amg_s peak_amg_mb floor_amd_s\n");
      for (const auto& r : rows)
        std::fprintf(f, "%.0f %s %s %.4f %.1f %s\n", r.faces, std::isnan(r.chol) ? "NaN" : std::to_string(r.chol).c_str(),
                     std::isnan(r.chol_mb) ? "NaN" : std::to_string(r.chol_mb).c_str(), r.amg, r.amg_mb,
                     std::isnan(r.floor) ? "NaN" : std::to_string(r.floor).c_str());
      std::fclose(f);
      plot(png, data);
    }
  }
  return 0;
}
