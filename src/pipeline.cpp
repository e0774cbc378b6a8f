#include "slitmap/pipeline.h"

#include <algorithm>
#include <cmath>

#include "slitmap/error.h"

#include "slitmap/atomic_file.h"
#include "slitmap/mesh_io.h"

namespace slitmap {

PreparedSurface prepareSurface(const std::string& input, const CleanOptions& clean, const TopologyOptions& topology,
                               Progress& progress) {
  PreparedSurface S;
  progress.begin("load");
  SourceMesh src = readMesh(input);
  progress.begin("clean");
  S.clean = cleanMesh(src, clean);
  src.positions.clear();
  src.positions.shrink_to_fit();
  src.triangles.clear();
  src.triangles.shrink_to_fit();
  src.corner_uv.clear();
  src.corner_uv.shrink_to_fit();
  src.vertex_colors.clear();
  src.vertex_colors.shrink_to_fit();
  S.source_info = std::move(src);
  progress.begin("topology");
  S.topology = prepareTopology(S.clean.mesh, topology, input);
  progress.end();
  return S;
}

std::vector<Eigen::Vector2d> domainToUV(const std::vector<Eigen::Vector2d>& tau, double log_rho, Domain domain) {
  std::vector<Eigen::Vector2d> uv(tau.size());
  for (size_t i = 0; i < tau.size(); ++i) {
    const double u = tau[i].x(), v = tau[i].y();
    if (domain == Domain::Parallel) uv[i] = Eigen::Vector2d(v / (2 * M_PI), u / log_rho);
    else {
      const double r = std::exp(u);
      uv[i] = Eigen::Vector2d(0.5 * (r * std::cos(v) + 1), 0.5 * (r * std::sin(v) + 1));
    }
  }
  return uv;
}

std::vector<BoundaryLoop> relabelLoops(const std::vector<BoundaryLoop>& before, std::vector<BoundaryLoop> after) {
  // Old vertices keep their indices through splits: match every old loop by its first vertex.
  std::vector<BoundaryLoop> out;
  for (const auto& old : before) {
    for (auto& L : after)
      if (std::find(L.vertices.begin(), L.vertices.end(), old.vertices.front()) != L.vertices.end()) {
        std::rotate(L.vertices.begin(), std::find(L.vertices.begin(), L.vertices.end(), old.vertices.front()), L.vertices.end());
        out.push_back(L);
        break;
      }
  }
  if (out.size() != after.size()) throw InternalError("boundary loops changed during refinement");
  return out;
}

MapResult runSlitMap(const MapRequest& req, Progress& progress) {
  MapResult R;
  R.domain = req.domain;
  R.surface = prepareSurface(req.input, req.clean, req.topology, progress);
  TriMesh& M = R.surface.clean.mesh;
  // Fold repair: where the discrete map flips triangles (obtuse triangles at a boundary,
  // the angle doubling at slit ends), split the longest edge of every face within one
  // vertex ring of a flip and solve again. Geometry is unchanged (midpoint splits).
  long split_total = 0;
  int rounds = 0;
  for (;; ++rounds) {
    R.map = computeSlitMap(M, R.surface.topology.loops, req.map, progress, req.input);
    if (rounds >= req.max_fold_rounds) break;
    progress.begin("fold_check");
    const auto flipped = flippedFaces(M, parallelCoordinates(M, R.map));
    if (flipped.empty()) break;
    std::vector<char> mark(M.n_faces(), 0);
    for (auto f : flipped)
      for (auto v : M.fv_range(f))
        for (auto g : M.vf_range(v)) mark[size_t(g.idx())] = 1;
    std::vector<std::pair<int, int>> edges;
    for (auto f : M.faces()) {
      if (!mark[size_t(f.idx())]) continue;
      HalfedgeHandle best;
      double len = -1;
      for (auto h : M.fh_range(f)) {
        const double l = M.calc_edge_sqr_length(h);
        if (l > len) { len = l; best = h; }
      }
      const int a = M.from_vertex_handle(best).idx(), b = M.to_vertex_handle(best).idx();
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    progress.begin("fold_refine");
    split_total += splitEdges(M, edges);
    R.surface.topology.loops = relabelLoops(R.surface.topology.loops, boundaryLoops(M));
  }
  if (split_total > 0) {
    Modification mod;
    mod.kind = "fold_refinement";
    mod.count = split_total;
    mod.detail = "split " + std::to_string(split_total) + " edges around folded triangles in " + std::to_string(rounds) +
                 " refinement rounds";
    R.surface.topology.modifications.push_back(mod);
  }
  R.fold_rounds = rounds;
  progress.begin("quality");
  R.tau = parallelCoordinates(M, R.map);
  R.uv = domainToUV(R.tau, R.map.log_rho, req.domain);
  if (req.domain == Domain::Parallel) R.quality = measureMapQuality(M, R.tau);
  else R.quality = measureMapQuality(M, circularCoordinates(M, R.map));
  R.cauchy_riemann = cauchyRiemannResidual(M, R.tau);
  double worst = 0;
  const auto& loops = R.surface.topology.loops;
  for (size_t k = 0; k < loops.size(); ++k)
    for (auto v : loops[k].vertices)
      worst = std::max(worst, std::abs(R.map.u[size_t(v.idx())] - R.map.level[k]));
  R.straightness = worst / std::abs(R.map.log_rho);
  progress.end();
  return R;
}

}  // namespace slitmap
