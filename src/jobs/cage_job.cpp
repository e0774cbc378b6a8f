#include "slitmap/jobs/cage_job.h"

#include "slitmap/jobs/report.h"
#include "slitmap/map/domain_locator.h"
#include "slitmap/util/error.h"

namespace slitmap {

CageJobResult runCage(const CageRequest& req, Progress& progress) {
  if (req.quads.quads <= 0) throw InputError("cage: --quads must be positive");
  if (req.check_level < 0 || req.check_level > 6) throw InputError("cage: --level must be between 0 and 6");
  CageJobResult R;
  R.map = runSlitMap(req.map, progress);
  const TriMesh& M = R.map.surface.clean.mesh;
  progress.begin("quad");
  DomainLocator loc(M, R.map.map);
  QuadOptions qo = req.quads;
  qo.poles = R.map.surface.topology.poles;
  progress.begin("cage_fit");
  R.cage = buildCageChoosingGrading(M, R.map.map, loc, qo, req.gradings, req.cage);
  if (!req.displacement) return R;
  progress.begin("layout");
  R.layout = layoutAtlas(M, R.map.map, R.map.surface.topology, req.atlas);
  progress.begin("displacement");
  const LimitSurface limit(R.cage.quads, R.cage.points);
  const DisplacementContext ctx{M, R.map.map, loc, R.layout, R.cage.quads, limit};
  R.displacement = bakeDisplacement(ctx, req.displace);
  R.cage_uv = cageCornerUVs(ctx);
  progress.begin("displacement_check");
  R.displaced = displacedLimit(ctx, R.displacement, req.check_level);
  R.displaced_error = reconstructionError(R.displaced, M, req.displace.threads);
  DisplacementMap zero = R.displacement;
  std::fill(zero.image.pixels.begin(), zero.image.pixels.end(), 0.f);
  R.limit_error = reconstructionError(displacedLimit(ctx, zero, req.check_level), M, req.displace.threads);
  progress.end();
  return R;
}

namespace {
nlohmann::json errorJson(const ReconstructionError& e) {
  return {{"rms", e.rms}, {"max_to_scan", e.max_to_scan}, {"rms_from_scan", e.rms_from_scan},
          {"max_from_scan", e.max_from_scan}, {"hausdorff", e.hausdorff}};
}
}  // namespace

nlohmann::json cageReport(const CageRequest& req, const CageJobResult& R, const Progress& progress) {
  nlohmann::json j = mapReport(R.map, progress);
  const Cage& c = R.cage;
  j["cage"] = {{"control_points", c.points.size()},
               {"faces", c.quads.quads.size()},
               {"fitted", req.cage.fit},
               {"samples", c.samples},
               {"solve_residual", c.solve_residual},
               {"grading", c.grading},
               {"deviation_fitted", {{"rms", c.fitted.rms}, {"max", c.fitted.max}, {"rms_per_sample", c.fitted.rms_per_sample}}},
               {"deviation_unfitted", {{"rms", c.unfitted.rms}, {"max", c.unfitted.max}, {"rms_per_sample", c.unfitted.rms_per_sample}}},
               {"adapt", adaptReport(c.quads.adapt)},
               {"deviation_fitted_unadapted", c.compared_unadapted ? nlohmann::json{{"rms", c.fitted_unadapted.rms}, {"max", c.fitted_unadapted.max}, {"rms_per_sample", c.fitted_unadapted.rms_per_sample}} : nlohmann::json()},
               {"scheme", "catmark"},
               {"boundary_interpolation", "edge_and_corner"}};
  if (!req.displacement) return j;
  const DisplacementMap& d = R.displacement;
  j["cage"]["displaced_rms"] = R.displaced_error.rms;
  j["cage"]["displaced_hausdorff"] = R.displaced_error.hausdorff;
  j["cage"]["displacement"] = {{"mode", displacementModeName(d.mode)},
                               {"width", d.image.width},
                               {"height", d.image.height},
                               {"channels", d.image.channels},
                               {"layout", layoutKindName(R.layout.kind)},
                               {"slit_gap_px", R.layout.slit_gap_px},
                               {"coverage", d.coverage},
                               {"dilated_texels", d.dilated_texels},
                               {"max_magnitude", d.max_magnitude},
                               {"line_misses", d.line_misses},
                               {"check_level", req.check_level},
                               {"displaced", errorJson(R.displaced_error)},
                               {"limit_only", errorJson(R.limit_error)}};
  return j;
}

}  // namespace slitmap
