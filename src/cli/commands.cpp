// The subcommands: parse flags, call the library, write outputs atomically.
#include "commands.h"

#include <cstdio>
#include <sstream>

#include "args.h"
#include "map_flags.h"
#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/io/generate.h"
#include "slitmap/map/mapped_mesh_io.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/jobs/pipeline.h"
#include "slitmap/quad/quad_io.h"
#include "slitmap/quad/quad_quality.h"
#include "slitmap/quad/quad_remesh.h"
#include "slitmap/jobs/report.h"
#include "slitmap/jobs/quad_job.h"

namespace slitmap::cli {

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
  values.insert({"-o", "--output", "--domain", "--outer", "--inner", "--ordering", "--solver"});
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
                "  --ordering O       fill-reducing ordering: amd (default), metis, auto\n"
                "  --solver S         auto (default: AMG-PCG from 700k unknowns, else CHOLMOD),\n"
                "                     cholmod, amg (the report's solver_details.reason says why)\n%s",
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
  values.insert({"-o", "--output", "--outer", "--inner", "--ordering", "--solver", "--quads", "--edge-length", "--grade", "--adapt", "--max-edge",
                 "--min-part"});
  Args a("quad", argv, values, {"--quiet", "--allow-external-files", "--keep-fragments"});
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
                "  --adapt auto|none  local refinement where the grid's quads miss the surface\n"
                "                     (2:1 quadtree steps closed by pass and corner templates; each\n"
                "                     corner adds one valence-3 and one valence-5 vertex); auto\n"
                "                     (default): when p95/p50 of the square grid's quad sizes exceeds 5\n"
                "  --max-edge L       refine every quad longer than L (mesh units; up to 16x finer)\n"
                "  --min-part F, --keep-fragments  every part of a multi-part mesh is remeshed (as for\n"
                "                     atlas), each with its share of --quads by area; one OBJ group per part;\n"
                "                     --component K: that one only\n"
                "  --outer I --inner J --ordering O --solver S --json FILE  as for map\n%s",
                kCommonHelp);
    return 0;
  }
  const std::string input = singleInput(a, "quad");
  const std::string out = meshOutput(a, "quad");
  QuadOptions qo;
  qo.quads = a.getLong("--quads", 0);
  qo.edge_length = a.getDouble("--edge-length", 0.0);
  const std::vector<double> gradings = gradingsFrom(a, "quad", kAutoQuadGradings);
  adaptFrom(a, "quad", qo);
  if (a.has("--quads") && qo.quads <= 0) throw InputError("quad: --quads must be positive");
  if (a.has("--edge-length") && !(qo.edge_length > 0)) throw InputError("quad: --edge-length must be positive");
  if (a.has("--quads") && a.has("--edge-length")) throw InputError("quad: give --quads or --edge-length, not both");
  const MapRequest req = mapRequest(a, input);
  Progress progress(a.has("--quiet"));
  // Every part of a multi-part mesh (--component K: that one only).
  std::vector<PartFailure> failed;
  std::vector<MapResult> maps;
  if (req.clean.component >= 0) {
    maps.push_back(runSlitMap(req, progress));
  } else {
    PartRule rule;
    rule.min_share = a.getDouble("--min-part", rule.min_share);
    if (!(rule.min_share >= 0 && rule.min_share <= 1)) throw InputError("--min-part must be between 0 and 1");
    rule.keep_fragments = a.has("--keep-fragments");
    maps = mapParts(req, rule, progress, failed);
  }
  progress.begin("quad");
  std::vector<const MapResult*> ptrs;
  for (const auto& m : maps) ptrs.push_back(&m);
  const std::vector<QuadRemeshResult> parts = quadParts(ptrs, qo, gradings);
  progress.begin("write");
  std::vector<QuadPart> files;
  for (size_t k = 0; k < parts.size(); ++k) files.push_back({&parts[k].quads, maps[k].map.log_rho});
  writeQuadObj(out, files);
  progress.end();
  const QuadRemeshResult& rr = parts[0];
  const QuadMesh& q = rr.quads;
  const QuadQuality& qq = rr.quality;
  long total = 0, irregular = 0, flipped = 0, nonmanifold = 0;
  for (const auto& p : parts)
    total += p.quality.quads, irregular += p.quality.irregular_vertices, flipped += p.quality.flipped,
        nonmanifold += p.quality.nonmanifold;
  std::printf("%s: %ld quads (%d columns x %d rows), %ld irregular vertices, corner angles %.1f/%.1f/%.1f deg, "
              "flipped %ld, non-manifold %ld, Hausdorff %.2e of the diagonal\n",
              out.c_str(), qq.quads, q.columns, q.rows - 1, qq.irregular_vertices, qq.angle_min, qq.angle_mean, qq.angle_max,
              qq.flipped, qq.nonmanifold, qq.hausdorff);
  if (parts.size() > 1)
    std::printf("%s: %zu parts in all: %ld quads, %ld irregular vertices, flipped %ld, non-manifold %ld\n", out.c_str(),
                parts.size(), total, irregular, flipped, nonmanifold);
  if (a.has("--json")) {
    nlohmann::json j = mapReport(maps[0], progress);
    j["quad"] = quadReport(rr);
    nlohmann::json list = nlohmann::json::array(), fails = nlohmann::json::array();
    for (size_t k = 0; k < parts.size(); ++k) {
      nlohmann::json pj = quadReport(parts[k]);
      pj["component"] = maps[k].surface.clean.report.chosen_component;
      pj["input_faces"] = maps[k].surface.clean.mesh.n_faces();
      list.push_back(pj);
    }
    for (const auto& f : failed) fails.push_back({{"component", f.component}, {"faces", f.faces}, {"why", f.reason}});
    j["parts"] = {{"quads", total}, {"mapped", list}, {"failed", fails}};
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
                "sheet (bumpy sheet with 8 boundary loops, for benchmarks), scan (a textured scan with\n"
                "UDIM tiles: slitmap generate scan --help)\n");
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
