#include "slitmap/jobs/pipeline.h"

#include <algorithm>
#include <cmath>
#include <system_error>
#include <thread>

#include "slitmap/util/error.h"

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/memory_budget.h"
#include "slitmap/io/mesh_io.h"

namespace slitmap {

namespace {

// The source mesh: the caller's arrays (checked) or the file.
SourceMesh loadSource(const std::string& input, const ReadOptions& read, const SourceMesh* source) {
  SourceMesh src;
  if (source) {
    validateSourceMesh(*source, input);
    if (read.max_faces > 0 && long(source->triangles.size()) > read.max_faces)
      throw InputError(fileMessage(input, std::to_string(source->triangles.size()) + " triangles, more than --max-faces " +
                                              std::to_string(read.max_faces)));
    src = *source;
    src.path = input;
    src.polygons_read = long(src.triangles.size());
  } else {
    src = readMesh(input, read);
  }
  return src;
}

// Positions and faces released after cleaning; counts and notes kept.
void releaseGeometry(SourceMesh& src) {
  src.positions.clear();
  src.positions.shrink_to_fit();
  src.triangles.clear();
  src.triangles.shrink_to_fit();
  src.corner_uv.clear();
  src.corner_uv.shrink_to_fit();
  src.vertex_colors.clear();
  src.vertex_colors.shrink_to_fit();
}

}  // namespace

void prepareSurface(const std::string& input, const CleanOptions& clean, const TopologyOptions& topology,
                    Progress& progress, PreparedSurface& S, const ReadOptions& read, const SourceMesh* source) {
  progress.begin("load");
  SourceMesh src = loadSource(input, read, source);
  progress.begin("clean");
  cleanMesh(src, clean, S.clean);
  releaseGeometry(src);
  S.source_info = std::move(src);
  progress.begin("topology");
  S.topology = prepareTopology(S.clean.mesh, topology, input);
  progress.end();
}

std::vector<PreparedSurface> prepareParts(const MapRequest& req, const PartRule& rule, Progress& progress,
                                          std::vector<PartFailure>& failed) {
  progress.begin("load");
  SourceMesh src = loadSource(req.input, req.read, req.source.get());
  progress.begin("clean");
  std::vector<CleanMesh> parts = cleanMeshParts(src, req.clean, rule);
  releaseGeometry(src);
  progress.begin("topology");
  std::vector<PreparedSurface> out;
  for (auto& part : parts) {
    PreparedSurface S;
    S.clean = std::move(part);
    S.source_info = src;
    try {
      S.topology = prepareTopology(S.clean.mesh, req.topology, req.input);
    } catch (const InputError& e) {
      if (out.empty() && failed.empty() && S.clean.report.chosen_component == 0) throw;  // the largest must map
      failed.push_back({S.clean.report.chosen_component, long(S.clean.mesh.n_faces()), e.what()});
      continue;
    }
    out.push_back(std::move(S));
  }
  progress.end();
  return out;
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

MapResult runSlitMap(const MapRequest& req, Progress& progress) {
  MapResult R;
  prepareSurface(req.input, req.clean, req.topology, progress, R.surface, req.read, req.source.get());
  mapSurface(req, progress, R);
  return R;
}

void mapSurface(const MapRequest& req, Progress& progress, MapResult& R) {
  R.domain = req.domain;
  const TriMesh& M = R.surface.clean.mesh;
  checkMemory(req.input, "the map of " + std::to_string(M.n_faces()) + " faces",
              estimateMapBytes(double(M.n_faces())));
  SlitMapOptions map = req.map;
  if (R.surface.topology.far_loops.size() == 2) {  // --outer far
    map.outer = R.surface.topology.far_loops[0];
    map.inner = R.surface.topology.far_loops[1];
  } else if (req.choose_loops && R.surface.topology.loops.size() >= 3) {
    progress.begin("loops");
    R.loop_choice = chooseLayoutLoops(M, R.surface.topology.loops, req.map, req.probe_layout);
    map.outer = R.loop_choice.outer;
    map.inner = R.loop_choice.inner;
  }
  R.map = computeSlitMap(M, R.surface.topology.loops, map, progress, req.input);
  progress.begin("untangle");
  R.untangled_vertices = untangleFolds(M, R.surface.topology.loops, R.map);
  progress.begin("quality");
  R.tau = parallelCoordinates(M, R.map);
  R.uv = domainToUV(R.tau, R.map.log_rho, req.domain);
  // The two measures read the same const data: the Cauchy-Riemann residual runs on the
  // second core (a third of this stage's 13.7 s at 20M triangles was either one).
  std::thread cr;
  try {
    cr = std::thread([&] { R.cauchy_riemann = cauchyRiemannResidual(M, R.tau); });
  } catch (const std::system_error&) {
    R.cauchy_riemann = cauchyRiemannResidual(M, R.tau);  // no thread to be had: in turn
  }
  try {
    if (req.domain == Domain::Parallel) R.quality = measureMapQuality(M, R.tau);
    else R.quality = measureMapQuality(M, circularCoordinates(M, R.map));
  } catch (...) {
    if (cr.joinable()) cr.join();
    throw;
  }
  if (cr.joinable()) cr.join();
  double worst = 0;
  const auto& loops = R.surface.topology.loops;
  for (size_t k = 0; k < loops.size(); ++k)
    for (auto v : loops[k].vertices)
      worst = std::max(worst, std::abs(R.map.u[size_t(v.idx())] - R.map.level[k]));
  R.straightness = worst / std::abs(R.map.log_rho);
  progress.end();
}

}  // namespace slitmap
