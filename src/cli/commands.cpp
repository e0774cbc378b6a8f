// The subcommands: parse flags, call the library, write outputs atomically.
#include "commands.h"

#include <cstdio>
#include <sstream>

#include "args.h"
#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/io/generate.h"
#include "slitmap/map/mapped_mesh_io.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/jobs/pipeline.h"
#include "slitmap/quad/quad_io.h"
#include "slitmap/quad/quad_quality.h"
#include "slitmap/quad/quad_remesh.h"
#include "slitmap/cage/cage.h"
#include "slitmap/jobs/report.h"

namespace slitmap::cli {

namespace {

const char* kCommonHelp =
    "  --weld EPS         also merge vertices closer than EPS (default: only identical positions)\n"
    "  --component K      map connected component K (by decreasing size; default: the largest)\n"
    "  --puncture X,Y,Z   puncture at the vertex nearest to this point (repeatable)\n"
    "  --cut X,Y,Z        cut a seam from the vertex nearest to this point to the nearest\n"
    "                     boundary along the shortest edge path (repeatable)\n"
    "  --allow-external-files  let file references inside MESH (glTF URIs, mtllib, map_Kd)\n"
    "                     leave MESH's folder (default: only files inside it are read)\n"
    "  --max-faces N      refuse meshes with more than N triangles (exit 2, before reading them where\n"
    "                     the file states its count)\n"
    "  --max-memory MB    memory budget (default 80% of RAM): work estimated to need more is\n"
    "                     refused with exit 2 before the big allocations\n"
    "  --quiet            no progress lines on stderr\n";

const std::set<std::string> kCommonValues = {"--weld", "--component", "--puncture", "--cut", "--json", "--max-faces",
                                             "--max-memory"};


void readCommon(const Args& a, CleanOptions& clean, TopologyOptions& topo) {
  applyMemoryBudget(a);
  clean.weld_eps = a.getDouble("--weld", 0.0);
  if (clean.weld_eps < 0) throw InputError("--weld must be >= 0");
  clean.component = a.getInt("--component", -1);
  if (a.has("--component") && clean.component < 0) throw InputError("--component must be >= 0");
  for (const auto& p : a.all("--puncture")) topo.punctures.push_back(parsePoint("--puncture", p));
  for (const auto& p : a.all("--cut")) topo.cuts.push_back(parsePoint("--cut", p));
}

// The -o path of map and quad: required, .obj or .ply, writable; and the --json path.
std::string meshOutput(const Args& a, const char* cmd) {
  const std::string out = a.has("-o") ? a.get("-o") : a.get("--output");
  if (out.empty()) throw InputError(std::string(cmd) + ": -o OUT.obj|OUT.ply is required");
  const std::string ext = fileExtension(out);
  if (ext != "obj" && ext != "ply") throw InputError(fileMessage(out, "output must be .obj or .ply"));
  checkOutputPath(out);
  if (a.has("--json")) checkOutputPath(a.get("--json"));
  return out;
}

// The map part of a request: cleaning, topology, loops and ordering flags.
// --grade G|auto: one grading, or `automatic` (the command's list of gradings to try).
std::vector<double> gradingsFrom(const Args& a, const char* cmd, const std::vector<double>& automatic) {
  std::vector<double> g = automatic;
  if (a.has("--grade") && a.get("--grade") != "auto") g = {a.getDouble("--grade", 0.0)};
  for (double x : g)
    if (!(x >= 0 && x <= 4)) throw InputError(std::string(cmd) + ": --grade must be between 0 and 4, or auto");
  return g;
}

MapRequest mapRequest(const Args& a, const std::string& input) {
  MapRequest req;
  req.input = input;
  readCommon(a, req.clean, req.topology);
  if (a.get("--outer") == "far") {
    if (a.has("--inner")) throw InputError("--outer far makes gamma_1 too: give no --inner");
    req.topology.far_poles = true;
  } else {
    req.map.outer = a.getInt("--outer", 0);
    req.map.inner = a.getInt("--inner", 1);
  }
  req.map.ordering = parseOrdering(a.get("--ordering", "amd"));
  req.read.allow_external_files = a.has("--allow-external-files");
  req.read.max_faces = maxFacesFlag(a);
  return req;
}

std::string singleInput(const Args& a, const char* cmd) {
  if (a.positional().size() != 1)
    throw InputError(std::string(cmd) + ": expected exactly one mesh file (see slitmap " + cmd + " --help)");
  protectInputPath(a.positional()[0]);
  return a.positional()[0];
}

}  // namespace

int cmdInfo(const std::vector<std::string>& argv) {
  std::set<std::string> values = kCommonValues;
  Args a("info", argv, values, {"--quiet", "--allow-external-files"});
  if (a.help()) {
    std::printf("usage: slitmap info MESH [--json FILE] [options]\n\n"
                "Reads and cleans MESH and lists counts, defects fixed, genus, the edits that\n"
                "bring it to genus 0 with >= 2 boundary loops, and every boundary loop with the\n"
                "index that `slitmap map --outer/--inner` use.\n\n%s",
                kCommonHelp);
    return 0;
  }
  const std::string input = singleInput(a, "info");
  if (a.has("--json")) checkOutputPath(a.get("--json"));
  CleanOptions clean;
  TopologyOptions topo;
  readCommon(a, clean, topo);
  Progress progress(a.has("--quiet"));
  PreparedSurface s;
  ReadOptions read;
  read.allow_external_files = a.has("--allow-external-files");
  read.max_faces = maxFacesFlag(a);
  prepareSurface(input, clean, topo, progress, s, read);
  std::fputs(infoSummary(s).c_str(), stdout);
  if (a.has("--json")) {
    nlohmann::json j = infoReport(s);
    addRunStats(j, progress);
    writeJson(a.get("--json"), j);
  }
  return 0;
}

int cmdMap(const std::vector<std::string>& argv) {
  std::set<std::string> values = kCommonValues;
  values.insert({"-o", "--output", "--domain", "--outer", "--inner", "--ordering"});
  Args a("map", argv, values, {"--quiet", "--allow-external-files"});
  if (a.help()) {
    std::printf("usage: slitmap map MESH -o OUT.obj|OUT.ply [options]\n\n"
                "Computes the slit map and writes MESH (cleaned, with the topology edits) with the\n"
                "domain coordinates as per-corner texture coordinates.\n\n"
                "  -o, --output FILE  .obj or .ply\n"
                "  --domain D         parallel (default): U = v/2pi, V = u/log rho, gamma_0 at V=0;\n"
                "                     circular: the unit disk scaled into the unit square\n"
                "  --outer I          boundary loop index of gamma_0 (default 0, see slitmap info)\n"
                "  --inner J          boundary loop index of gamma_1 (default 1)\n"
                "  --outer far        puncture both ends of a longest geodesic and make them gamma_0\n"
                "                     and gamma_1 (every hole becomes a slit; no --inner)\n"
                "  --json FILE        the JSON report (schema in docs/cli.md)\n"
                "  --ordering O       fill-reducing ordering: amd (default), metis, auto\n%s",
                kCommonHelp);
    return 0;
  }
  const std::string input = singleInput(a, "map");
  const std::string out = meshOutput(a, "map");
  MapRequest req = mapRequest(a, input);
  const std::string domain = a.get("--domain", "parallel");
  if (domain == "parallel") req.domain = Domain::Parallel;
  else if (domain == "circular") req.domain = Domain::Circular;
  else throw InputError("map: --domain must be parallel or circular, got '" + domain + "'");
  Progress progress(a.has("--quiet"));
  MapResult r = runSlitMap(req, progress);
  progress.begin("write");
  writeMeshWithCornerUV(out, r.surface.clean.mesh, r.uv,
                        std::string(domain) + " slit map of " + input + ", log_rho " + std::to_string(r.map.log_rho));
  progress.end();
  std::fputs(mapSummary(r).c_str(), stdout);
  if (a.has("--json")) writeJson(a.get("--json"), mapReport(r, progress));
  return 0;
}

int cmdQuad(const std::vector<std::string>& argv) {
  std::set<std::string> values = kCommonValues;
  values.insert({"-o", "--output", "--outer", "--inner", "--ordering", "--quads", "--edge-length", "--grade"});
  Args a("quad", argv, values, {"--quiet", "--allow-external-files"});
  if (a.help()) {
    std::printf("usage: slitmap quad MESH -o QUAD.obj|QUAD.ply [--quads N | --edge-length L] [options]\n\n"
                "Quad remesh traced from the iso-lines of Re and Im of the parallel slit map: rows at\n"
                "every boundary level (gamma_0, gamma_1, each slit), columns periodic in v and through\n"
                "slit ends (snapped for slits under two columns), punctures closed with caps. Irregular\n"
                "vertices: two per slit, four per cap. Vertices lie on the input surface and carry\n"
                "(u, v) as texture coordinates.\n\n"
                "  --quads N          approximate quad count (default 4000)\n"
                "  --edge-length L    mean edge length in mesh units instead\n"
                "  --grade G|auto     grade rows and columns by the conformal factor, 0..4 (0: square\n"
                "                     quads; 1: about even spacing on the surface); auto (default):\n"
                "                     0, or 0.5, 1, 0.75, 0.25 where 0 would flip quads (the fewest)\n"
                "  --outer I --inner J --ordering O --json FILE  as for map\n%s",
                kCommonHelp);
    return 0;
  }
  const std::string input = singleInput(a, "quad");
  const std::string out = meshOutput(a, "quad");
  QuadOptions qo;
  qo.quads = a.getLong("--quads", 0);
  qo.edge_length = a.getDouble("--edge-length", 0.0);
  const std::vector<double> gradings = gradingsFrom(a, "quad", kAutoQuadGradings);
  if (a.has("--quads") && qo.quads <= 0) throw InputError("quad: --quads must be positive");
  if (a.has("--edge-length") && !(qo.edge_length > 0)) throw InputError("quad: --edge-length must be positive");
  if (a.has("--quads") && a.has("--edge-length")) throw InputError("quad: give --quads or --edge-length, not both");
  const MapRequest req = mapRequest(a, input);
  Progress progress(a.has("--quiet"));
  MapResult r = runSlitMap(req, progress);
  const TriMesh& M = r.surface.clean.mesh;
  progress.begin("locator");
  DomainLocator loc(M, r.map);
  progress.begin("quad");
  qo.poles = r.surface.topology.poles;
  const QuadRemeshResult rr = quadRemeshFewestFlips(M, r.map, loc, qo, gradings);
  const QuadMesh& q = rr.quads;
  const QuadQuality& qq = rr.quality;
  progress.begin("write");
  writeQuadObj(out, q, r.map.log_rho);
  progress.end();
  std::printf("%s: %ld quads (%d columns x %d rows), %ld irregular vertices, corner angles %.1f/%.1f/%.1f deg, "
              "flipped %ld, non-manifold %ld, Hausdorff %.2e of the diagonal\n",
              out.c_str(), qq.quads, q.columns, q.rows - 1, qq.irregular_vertices, qq.angle_min, qq.angle_mean, qq.angle_max,
              qq.flipped, qq.nonmanifold, qq.hausdorff);
  if (a.has("--json")) {
    nlohmann::json j = mapReport(r, progress);
    j["quad"] = {{"quads", qq.quads},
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
                 {"slit_ends", {{"exact", q.slit_ends_exact}, {"snapped", q.slit_ends_snapped}}}};
    writeJson(a.get("--json"), j);
  }
  return 0;
}

int cmdCage(const std::vector<std::string>& argv) {
  std::set<std::string> values = kCommonValues;
  values.insert({"-o", "--output", "--outer", "--inner", "--ordering", "--quads", "--limit", "--level", "--grade"});
  Args a("cage", argv, values, {"--quiet", "--no-fit", "--allow-external-files"});
  if (a.help()) {
    std::printf("usage: slitmap cage MESH -o CAGE.obj [--quads N] [--no-fit] [--limit LIMIT.obj --level K] [options]\n\n"
                "Catmull-Clark control cage for OpenSubdiv on the quad remesh, its control points fitted\n"
                "(least squares over OpenSubdiv limit stencils) so the limit surface matches the input.\n\n"
                "  --quads N        cage density (default 2000)\n"
                "  --grade G|auto   grade rows and columns by the conformal factor, 0..4 (0: the square\n"
                "                   quad remesh; 1: about even spacing on the surface); auto (default)\n"
                "                   fits both 0 and 1 and keeps the lower area-weighted RMS\n"
                "  --no-fit         keep the quad vertices as control points\n"
                "  --limit FILE     also write the limit surface tessellated at --level K (default 3)\n"
                "  --outer I --inner J --ordering O --json FILE  as for map\n%s",
                kCommonHelp);
    return 0;
  }
  const std::string input = singleInput(a, "cage");
  const std::string out = a.has("-o") ? a.get("-o") : a.get("--output");
  if (out.empty() || fileExtension(out) != "obj") throw InputError("cage: -o CAGE.obj is required");
  checkOutputPath(out);
  const std::string limit = a.get("--limit");
  if (!limit.empty()) {
    if (fileExtension(limit) != "obj") throw InputError(fileMessage(limit, "the limit surface is written as .obj"));
    checkOutputPath(limit);
  }
  const int level = a.getInt("--level", 3);
  if (level < 0 || level > 6) throw InputError("cage: --level must be between 0 and 6");
  if (a.has("--json")) checkOutputPath(a.get("--json"));
  QuadOptions qo;
  qo.quads = a.getLong("--quads", 2000);
  const std::vector<double> gradings = gradingsFrom(a, "cage", kDefaultCageGradings);
  if (qo.quads <= 0) throw InputError("cage: --quads must be positive");
  const MapRequest req = mapRequest(a, input);
  Progress progress(a.has("--quiet"));
  MapResult r = runSlitMap(req, progress);
  const TriMesh& M = r.surface.clean.mesh;
  progress.begin("quad");
  DomainLocator loc(M, r.map);
  qo.poles = r.surface.topology.poles;
  progress.begin("cage_fit");
  CageOptions co;
  co.fit = !a.has("--no-fit");
  Cage cage = buildCageChoosingGrading(M, r.map, loc, qo, gradings, co);
  progress.begin("write");
  writeCageObj(out, cage.quads, cage.points);
  if (!limit.empty()) writeLimitObj(limit, cage.quads, cage.points, level, r.map.log_rho);
  progress.end();
  std::printf("%s: %zu control points, %zu faces; limit deviation (rel. diagonal, area-weighted RMS) fitted RMS %.2e max %.2e, "
              "unfitted RMS %.2e max %.2e\n",
              out.c_str(), cage.points.size(), cage.quads.quads.size(), cage.fitted.rms, cage.fitted.max, cage.unfitted.rms,
              cage.unfitted.max);
  if (a.has("--json")) {
    nlohmann::json j = mapReport(r, progress);
    j["cage"] = {{"control_points", cage.points.size()},
                 {"faces", cage.quads.quads.size()},
                 {"fitted", !a.has("--no-fit")},
                 {"samples", cage.samples},
                 {"solve_residual", cage.solve_residual},
                 {"grading", cage.grading},
                 {"deviation_fitted", {{"rms", cage.fitted.rms}, {"max", cage.fitted.max}, {"rms_per_sample", cage.fitted.rms_per_sample}}},
                 {"deviation_unfitted", {{"rms", cage.unfitted.rms}, {"max", cage.unfitted.max}, {"rms_per_sample", cage.unfitted.rms_per_sample}}},
                 {"scheme", "catmark"},
                 {"boundary_interpolation", "edge_and_corner"}};
    writeJson(a.get("--json"), j);
  }
  return 0;
}

int cmdGenerate(const std::vector<std::string>& argv) {
  Args a("generate", argv, {"-o", "--output", "--faces", "--h", "--seed"}, {});
  if (a.help() || a.positional().size() != 1) {
    std::printf("usage: slitmap generate KIND -o FILE.obj [--faces N] [--h H] [--seed S]\n\n"
                "KIND: face (bumpy face-like shell, 4 loops, UVs), planar3 (disk with 3 holes),\n"
                "annulus, eccentric (disk minus an off-centre disk), cylinder, sphere, torus,\n"
                "sheet (bumpy sheet with 8 boundary loops, for benchmarks)\n");
    return a.help() ? 0 : 2;
  }
  const std::string kind = a.positional()[0];
  const std::string out = a.has("-o") ? a.get("-o") : a.get("--output");
  if (out.empty()) throw InputError("generate: -o FILE.obj is required");
  if (fileExtension(out) != "obj") throw InputError(fileMessage(out, "generate writes OBJ: the output must end in .obj"));
  checkOutputPath(out);
  const double h = a.getDouble("--h", 0.05);
  const long faces = a.getLong("--faces", 20000);
  const unsigned seed = unsigned(a.getLong("--seed", 1));
  if (!(h > 1e-4) || faces < 100 || faces > 50000000) throw InputError("generate: --h or --faces out of range");
  SourceMesh m;
  if (kind == "face") m = makeFaceShell(faces, seed);
  else if (kind == "planar3") m = makePlanarThreeHoles(h);
  else if (kind == "annulus") m = meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0, 0}, 0.4)}, h, 0.15, seed);
  else if (kind == "eccentric") m = meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0.3, 0}, 0.3)}, h, 0.15, seed);
  else if (kind == "cylinder") m = meshCylinder(1.0, 2.0, h);
  else if (kind == "sphere") m = meshSphere(1.0, 5);
  else if (kind == "torus") m = meshTorus(1.0, 0.4, h);
  else if (kind == "sheet") m = makeBenchmarkSheet(faces, seed);
  else throw InputError("generate: unknown kind '" + kind + "'");
  writeSourceObj(out, m);
  std::printf("%s: %zu vertices, %zu triangles\n", out.c_str(), m.positions.size(), m.triangles.size());
  return 0;
}

}  // namespace slitmap::cli
