// libFuzzer target for the even layout's coarse level (layout_coarsen.h), slitmap's own
// collapse loop and point location: an OBJ is read, cleaned, mapped, and coarsened to a third
// of its faces; the coarse level must keep every loop with its role, all its faces positive
// in the domain, and -- when the mesh's own domain triangulation is positive -- prolongation
// must reproduce the domain's linear layout. A violated property aborts (a finding).
#include <cmath>
#include <cstdio>

#include "fuzz_input.h"
#include "slitmap/atlas/layout_coarsen.h"
#include "slitmap/jobs/pipeline.h"
#include "slitmap/util/error.h"

namespace {

using namespace slitmap;

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_coarsen: property violated: %s\n", what);
  std::abort();
}

// Per corner (U, V) of the domain's linear layout; the signed area of each face with it.
std::vector<Eigen::Vector2d> linearLayout(const TriMesh& M, const SlitMap& S) {
  std::vector<Eigen::Vector2d> uv(M.n_halfedges(), Eigen::Vector2d::Zero());
  for (auto h : M.halfedges())
    if (!M.is_boundary(h))
      uv[size_t(h.idx())] = Eigen::Vector2d(S.v[size_t(h.idx())] / (2 * M_PI), S.u[size_t(M.to_vertex_handle(h).idx())] / S.log_rho);
  return uv;
}
long nonPositive(const TriMesh& M, const std::vector<Eigen::Vector2d>& uv) {
  long n = 0;
  for (auto f : M.faces()) {
    Eigen::Vector2d p[3];
    int k = 0;
    for (auto h : M.fh_range(f)) p[k++] = uv[size_t(h.idx())];
    const double a = (p[1] - p[0]).x() * (p[2] - p[0]).y() - (p[2] - p[0]).x() * (p[1] - p[0]).y();
    n += a > 0 ? 0 : 1;
  }
  return n;
}

void check(const MapResult& R) {
  const TriMesh& M = R.surface.clean.mesh;
  const auto& loops = R.surface.topology.loops;
  CoarseDomain C;
  if (!coarsenDomain(M, R.map, loops, std::max(4L, long(M.n_faces()) / 3), C)) return;
  require(C.loops.size() == loops.size(), "a loop was lost or merged");
  require(C.map.role[size_t(C.map.outer)] == LoopRole::Outer && C.map.role[size_t(C.map.inner)] == LoopRole::Inner,
          "gamma_0 / gamma_1 roles");
  const auto coarse_uv = linearLayout(C.mesh, C.map);
  require(nonPositive(C.mesh, coarse_uv) <= nonPositive(M, linearLayout(M, R.map)), "a collapse made a face non-positive");
  if (nonPositive(M, linearLayout(M, R.map)) > 0) return;
  std::vector<double> U, V;
  prolongLayout(M, R.map, loops, C, coarse_uv, U, V);
  const auto fine = linearLayout(M, R.map);
  for (auto h : M.halfedges()) {
    if (M.is_boundary(h)) continue;
    const int v = M.to_vertex_handle(h).idx();
    const double base = fine[size_t(h.idx())].x() - (R.map.on_cut_high_side[size_t(h.idx())] ? 1 : 0);
    require(std::abs(U[size_t(v)] - base) < 1e-6 && std::abs(V[size_t(v)] - fine[size_t(h.idx())].y()) < 1e-6,
            "prolongation of the linear layout is not the identity");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = fuzz::put("in.obj", data, size);
  try {
    MapRequest req;
    req.input = path;
    req.read.max_faces = 20000;
    Progress progress(true);
    check(runSlitMap(req, progress));
  } catch (const InputError&) {
  }
  return 0;
}
