#include "slitmap/jobs/quad_job.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "slitmap/map/domain_locator.h"
#include "slitmap/util/error.h"

namespace slitmap {

namespace {

double surfaceArea(const TriMesh& M) {
  double a = 0;
  for (auto f : M.faces()) {
    auto h = M.halfedge_handle(f);
    const auto& p = M.point(M.from_vertex_handle(h));
    const auto& q = M.point(M.to_vertex_handle(h));
    const auto& r = M.point(M.to_vertex_handle(M.next_halfedge_handle(h)));
    a += 0.5 * ((q - p) % (r - p)).norm();
  }
  return a;
}

}  // namespace

std::vector<QuadRemeshResult> quadParts(const std::vector<const MapResult*>& maps, const QuadOptions& options,
                                        const std::vector<double>& gradings) {
  std::vector<double> area;
  double total = 0;
  for (const MapResult* m : maps) area.push_back(surfaceArea(m->surface.clean.mesh)), total += area.back();
  std::vector<QuadRemeshResult> out;
  for (size_t k = 0; k < maps.size(); ++k) {
    const MapResult& m = *maps[k];
    QuadOptions qo = options;
    qo.poles = m.surface.topology.poles;
    if (maps.size() > 1 && qo.quads > 0) qo.quads = std::max(64L, long(std::lround(double(options.quads) * area[k] / total)));
    const DomainLocator loc(m.surface.clean.mesh, m.map);
    out.push_back(quadRemeshFewestFlips(m.surface.clean.mesh, m.map, loc, qo, gradings));
  }
  return out;
}

std::vector<MapResult> mapParts(const MapRequest& req, const PartRule& rule, Progress& progress, std::vector<PartFailure>& failed) {
  std::vector<PreparedSurface> surfaces = prepareParts(req, rule, progress, failed);
  std::vector<MapResult> out;
  for (size_t k = 0; k < surfaces.size(); ++k) {
    MapResult R;
    R.surface = std::move(surfaces[k]);
    MapRequest mk = req;
    mk.clean.component = R.surface.clean.report.chosen_component;
    try {
      mapSurface(mk, progress, R);
    } catch (const InputError& e) {
      if (k == 0) throw;  // the largest part's failure is the job's
      failed.push_back({mk.clean.component, long(R.surface.clean.mesh.n_faces()), e.what()});
      continue;
    }
    out.push_back(std::move(R));
  }
  return out;
}

}  // namespace slitmap
