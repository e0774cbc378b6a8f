#include "slitmap/jobs/report.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"

namespace slitmap {

using nlohmann::json;

namespace {

json vec3(const Eigen::Vector3d& p) { return json::array({p.x(), p.y(), p.z()}); }

json cleaningJson(const CleanReport& R) {
  json comps = json::array();
  for (const auto& c : R.components) comps.push_back({{"faces", c.faces}, {"vertices", c.vertices}});
  return {{"input_vertices", R.input_vertices},
          {"input_faces", R.input_faces},
          {"polygons_triangulated", R.polygons_triangulated},
          {"welded_vertices", R.welded_vertices},
          {"repeated_index_faces", R.repeated_index_faces},
          {"zero_area_faces", R.zero_area_faces},
          {"duplicate_faces", R.duplicate_faces},
          {"nonmanifold_edges", R.nonmanifold_edges},
          {"detached_faces", R.detached_faces},
          {"reoriented_faces", R.reoriented_faces},
          {"orientation_conflicts", R.orientation_conflicts},
          {"nonmanifold_vertices_split", R.nonmanifold_vertices},
          {"unreferenced_vertices", R.unreferenced_vertices},
          {"components", comps},
          {"chosen_component", R.chosen_component},
          {"dropped_faces_other_components", R.dropped_faces_other_components}};
}

json modificationsJson(const PreparedSurface& S) {
  json mods = json::array();
  const CleanReport& R = S.clean.report;
  auto add = [&](const char* kind, long count, const std::string& detail) {
    if (count > 0) mods.push_back({{"kind", kind}, {"count", count}, {"detail", detail}});
  };
  add("triangulate", R.polygons_triangulated, "fan-triangulated polygons with more than 3 corners");
  add("weld", R.welded_vertices, "merged coincident vertices");
  add("drop_repeated_index_faces", R.repeated_index_faces, "dropped faces that use one vertex twice");
  add("drop_zero_area_faces", R.zero_area_faces, "dropped zero-area faces");
  add("drop_duplicate_faces", R.duplicate_faces, "dropped faces repeating an earlier face's vertices");
  add("detach_nonmanifold_faces", R.detached_faces,
      "detached faces at " + std::to_string(R.nonmanifold_edges) + " edges with more than two faces");
  add("reorient_faces", R.reoriented_faces, "flipped faces to orient their component consistently");
  add("cut_orientation_conflicts", R.orientation_conflicts, "cut edges where the surface is not orientable");
  add("split_nonmanifold_vertices", R.nonmanifold_vertices, "split vertices into one copy per face fan");
  add("drop_unreferenced_vertices", R.unreferenced_vertices, "dropped vertices used by no face");
  if (R.components.size() > 1)
    mods.push_back({{"kind", "select_component"},
                    {"count", long(R.components.size())},
                    {"detail", "mesh has " + std::to_string(R.components.size()) + " components; mapped component " +
                                   std::to_string(R.chosen_component) + " (" +
                                   std::to_string(R.components[size_t(R.chosen_component)].faces) + " faces), dropped " +
                                   std::to_string(R.dropped_faces_other_components) + " faces of the others"}});
  for (const auto& m : S.topology.modifications)
    mods.push_back({{"kind", m.kind}, {"count", m.count}, {"detail", m.detail}, {"position", vec3(m.position)}});
  return mods;
}

json meshJson(const PreparedSurface& S) {
  const TriMesh& M = S.clean.mesh;
  json tex = nullptr, materials = json::array();
  for (const auto& m : S.clean.materials) {
    json t = nullptr;
    if (m.base_color.present())
      t = {{"path", m.base_color.path}, {"embedded_bytes", m.base_color.bytes.size()}, {"mime", m.base_color.mime}};
    if (tex.is_null()) tex = t;
    materials.push_back({{"name", m.name}, {"base_color_texture", t}, {"udim", m.udim},
                         {"factor", {m.factor[0], m.factor[1], m.factor[2], m.factor[3]}}});
  }
  return {{"path", S.source_info.path},
          {"format", S.source_info.format},
          {"vertices", M.n_vertices()},
          {"faces", M.n_faces()},
          {"components", S.clean.report.components.size()},
          {"genus_in", S.topology.genus_in},
          {"boundary_loops_in", S.topology.boundaries_in},
          {"genus", 0},
          {"has_uv", S.clean.has_uv},
          {"has_vertex_colors", S.clean.has_color},
          {"base_color_texture", tex},
          {"materials", materials},
          {"notes", S.source_info.notes}};
}

}  // namespace

nlohmann::json infoReport(const PreparedSurface& S) {
  json j;
  j["slitmap_version"] = SLITMAP_VERSION;
  j["mesh"] = meshJson(S);
  j["cleaning"] = cleaningJson(S.clean.report);
  j["modifications"] = modificationsJson(S);
  json loops = json::array();
  for (size_t k = 0; k < S.topology.loops.size(); ++k) {
    const auto& L = S.topology.loops[k];
    loops.push_back({{"index", k}, {"vertex_count", L.vertices.size()}, {"length", L.length}, {"centroid", vec3(L.centroid)}});
  }
  j["boundaries"] = loops;
  return j;
}

nlohmann::json mapReport(const MapResult& R, const Progress& progress) {
  json j = infoReport(R.surface);
  const SlitMap& S = R.map;
  j["domain"] = R.domain == Domain::Parallel ? "parallel" : "circular";
  j["outer"] = S.outer;
  j["inner"] = S.inner;
  if (!R.loop_choice.trials.empty()) {
    json trials = json::array();
    for (const auto& t : R.loop_choice.trials)
      trials.push_back({{"outer", t.outer}, {"inner", t.inner}, {"efficiency", t.efficiency}});
    j["loop_choice"] = {{"by", "even layout texture efficiency, probe of ~4000 faces"},
                        {"trials", trials},
                        {"reverted_to_first", R.loop_choice_reverted}};
  }
  j["log_rho"] = S.log_rho;
  j["rectangle"] = {{"width", 2 * M_PI}, {"height", -S.log_rho}};
  for (size_t k = 0; k < S.role.size(); ++k) {
    json& b = j["boundaries"][k];
    b["role"] = S.role[k] == LoopRole::Outer ? "outer" : S.role[k] == LoopRole::Inner ? "inner" : "slit";
    b["level"] = S.level[k];
    b["flux"] = S.flux[k];
    if (S.role[k] == LoopRole::Slit) {
      b["v_start"] = reduceAngle(S.v_min[k]);
      b["v_end"] = reduceAngle(S.v_max[k]);
      b["angular_length"] = S.v_max[k] - S.v_min[k];
    } else {
      b["v_start"] = nullptr;
      b["v_end"] = nullptr;
    }
  }
  j["fingerprint"] = fingerprint(S);
  const MapQuality& Q = R.quality;
  j["quality"] = {{"flipped_triangles", Q.flipped_triangles},
                  {"degenerate_triangles", Q.degenerate_triangles},
                  {"straightness", R.straightness},
                  {"qc_distortion", {{"mean", Q.qc_distortion.mean}, {"p95", Q.qc_distortion.p95}, {"max", Q.qc_distortion.max}}},
                  {"angle_distortion_mean", Q.angle_distortion_mean},
                  {"area_distortion", {{"min", Q.area_distortion_min}, {"max", Q.area_distortion_max}}},
                  {"solve_residual", std::max(S.residual_u, S.residual_v)},
                  {"solve_residual_u", S.residual_u},
                  {"solve_residual_v", S.residual_v},
                  {"flux_error", S.flux_error},
                  {"cauchy_riemann_residual", R.cauchy_riemann},
                  {"untangled_vertices", R.untangled_vertices}};
  j["cut"] = {{"vertices", S.cut.size()}, {"length", S.cut_length}};
  j["solver"] = S.solver;
  j["solver_details"] = {{"ordering", S.ordering}, {"unknowns", S.unknowns}, {"factor_nonzeros", S.factor_nonzeros},
                         {"factorizations", 1}, {"solves", 2}, {"reason", S.solver_reason},
                         {"iterations", S.iterations}};
  addRunStats(j, progress);
  return j;
}

void addRunStats(nlohmann::json& j, const Progress& progress) {
  json t = json::object();
  double total = 0;
  for (const auto& [name, s] : progress.timings()) { t[name] = s; total += s; }
  t["total"] = total;
  j["timing_s"] = t;
  j["peak_memory_mb"] = peakMemoryMiB();
}

void writeJson(const std::string& path, const nlohmann::json& report) {
  writeAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw InputError(fileMessage(path, "cannot open report for writing"));
    out << report.dump(2) << "\n";
    if (!out) throw InputError(fileMessage(path, "write failed"));
  });
}

std::string infoSummary(const PreparedSurface& S) {
  std::ostringstream o;
  const auto& R = S.clean.report;
  o << S.source_info.path << ": " << S.source_info.format << ", " << R.input_vertices << " vertices, " << R.input_faces
    << " faces in the file\n";
  o << "components: " << R.components.size() << " (using " << R.chosen_component << ": " << S.clean.mesh.n_faces()
    << " faces after edits)\n";
  o << "genus " << S.topology.genus_in << ", " << S.topology.boundaries_in << " boundary loops as read\n";
  for (const auto& m : modificationsJson(S)) o << "  fixed: " << m["detail"].get<std::string>() << "\n";
  o << "boundary loops (" << S.topology.loops.size() << "):\n";
  char buf[256];
  for (size_t k = 0; k < S.topology.loops.size(); ++k) {
    const auto& L = S.topology.loops[k];
    std::snprintf(buf, sizeof buf, "  [%zu] %6zu vertices  length %-12.6g centroid (%.6g, %.6g, %.6g)\n", k,
                  L.vertices.size(), L.length, L.centroid.x(), L.centroid.y(), L.centroid.z());
    o << buf;
  }
  return o.str();
}

std::string mapSummary(const MapResult& R) {
  std::ostringstream o;
  char buf[512];
  const auto& Q = R.quality;
  std::snprintf(buf, sizeof buf,
                "%s slit map: log rho = %.9g (outer %d, inner %d, %zu slits)\n"
                "quality: flipped %ld, degenerate %ld, qc mean %.4f p95 %.4f max %.4g, angle distortion %.4g rad, "
                "solve residual %.2e, solver %s/%s\n",
                R.domain == Domain::Parallel ? "parallel" : "circular", R.map.log_rho, R.map.outer, R.map.inner,
                R.map.role.size() - 2, Q.flipped_triangles, Q.degenerate_triangles, Q.qc_distortion.mean,
                Q.qc_distortion.p95, Q.qc_distortion.max, Q.angle_distortion_mean,
                std::max(R.map.residual_u, R.map.residual_v), R.map.solver.c_str(), R.map.ordering.c_str());
  o << buf;
  return o.str();
}

nlohmann::json adaptReport(const QuadMesh::Adaptation& a) {
  return {{"adapted", a.adapted},
          {"skipped", a.skipped.empty() ? nlohmann::json() : nlohmann::json(a.skipped)},
          {"refined_cells", a.refined},
          {"corner_templates", a.turns},
          {"pass_splits", a.passes},
          {"levels", a.levels},
          {"base_quads", a.base_quads},
          {"target", a.target},
          {"target_kind", a.by_deviation ? "deviation_rel" : "edge_length"},
          {"size_spread_p95_p50", {{"before", a.spread_before}, {"after", a.spread_after}}},
          {"edge_length_p5_p95",
           {{"before", {a.edge_p5_before, a.edge_p95_before}}, {"after", {a.edge_p5_after, a.edge_p95_after}}}}};
}

nlohmann::json quadReport(const QuadRemeshResult& rr) {
  const QuadMesh& q = rr.quads;
  const QuadQuality& qq = rr.quality;
  return {{"quads", qq.quads},
          {"columns", q.columns},
          {"rows", q.rows - 1},
          {"irregular_vertices", qq.irregular_vertices},
          {"corner_angle_deg", {{"min", qq.angle_min}, {"mean", qq.angle_mean}, {"max", qq.angle_max}}},
          {"aspect_ratio", {{"mean", qq.aspect_mean}, {"max", qq.aspect_max}}},
          {"area_ratio_max_min", qq.area_ratio},
          {"rms_distance_rel", qq.rms_distance},
          {"hausdorff_rel", qq.hausdorff},
          {"flipped", qq.flipped},
          {"degenerate", qq.degenerate},
          {"nonmanifold", qq.nonmanifold},
          {"grading", rr.grading},
          {"slit_ends", {{"exact", q.slit_ends_exact}, {"snapped", q.slit_ends_snapped}}},
          {"irregular", {{"slit_ends", q.slit_ends_exact + q.slit_ends_snapped},
                         {"caps", 4 * long(q.caps.size())},
                         {"transitions", 2 * q.adapt.turns}}},
          {"adapt", adaptReport(q.adapt)}};
}

}  // namespace slitmap
