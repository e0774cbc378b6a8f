// The image subcommands (`atlas`, `diff`, `export`, `run`, `cage`), built into the module
// libslitmap_image_cli.so over libslitmap_image.so, which the
// `slitmap` executable loads only for them: OpenImageIO's 0.36 s start-up cost is paid
// by the commands that read or write images, not by `map` or `info`. Errors are reported
// here (the exception types of this library are its own) and turned into exit codes.
#include <cstdio>
#include <set>
#include <new>
#include <string>
#include <vector>

#include "args.h"
#include "cage_command.h"
#include "guard.h"
#include "slitmap/jobs/atlas_job.h"
#include "slitmap/jobs/export_job.h"
#include "slitmap/map/mapped_mesh_io.h"
#include "slitmap/quad/quad_io.h"
#include "slitmap/quad/quad_quality.h"
#include "slitmap/quad/quad_remesh.h"
#include "slitmap/map/domain_locator.h"
#include <filesystem>
#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/image/image_io.h"
#include "slitmap/jobs/report.h"
#include "slitmap/jobs/textured_scan_job.h"
#include "slitmap/jobs/quad_job.h"

using namespace slitmap;
using slitmap::cli::Args;
using slitmap::cli::parsePoint;

namespace {

const std::set<std::string> kAtlasValues = {"-o", "--output", "--size", "--bake", "--outer", "--inner", "--samples",
                                            "--slit-gap", "--json", "--aspect", "--depth", "--weld", "--component",
                                            "--puncture", "--cut", "--cuts", "--ordering", "--solver", "--texture", "--threads", "--surface",
                                            "--quads", "--level", "--layout", "--layout-coarse", "--layout-iterations", "--max-faces",
                                            "--max-memory", "--min-part"};
// export and run also take the displacement mode of their limit surface.
std::set<std::string> withDisplacementMode() {
  std::set<std::string> v = kAtlasValues;
  v.insert("--displacement-mode");
  return v;
}

// Fills the map and atlas parts of a request from the flags shared by atlas, export and run.
void readAtlasFlags(const Args& a, AtlasRequest& req, const std::string& default_bakes, bool power_of_two_default) {
  if (a.positional().size() != 1) throw InputError("expected exactly one mesh file");
  req.map.input = a.positional()[0];
  protectInputPath(req.map.input);
  req.map.clean.weld_eps = a.getDouble("--weld", 0.0);
  if (req.map.clean.weld_eps < 0) throw InputError("--weld must be >= 0");
  req.map.clean.component = a.getInt("--component", -1);
  if (a.get("--outer") == "auto") {
    if (a.has("--inner")) throw InputError("--outer auto chooses --inner too: give neither or both as numbers");
    req.map.choose_loops = true;
  } else if (a.get("--outer") == "far") {
    if (a.has("--inner")) throw InputError("--outer far makes gamma_1 too: give no --inner");
    req.map.topology.far_poles = true;
  } else {
    req.map.map.outer = a.getInt("--outer", 0);
    req.map.map.inner = a.getInt("--inner", 1);
  }
  req.map.map.ordering = parseOrdering(a.get("--ordering", "amd"));
  req.map.map.solver = parseSolverKind(a.get("--solver", "auto"));
  req.map.read.allow_external_files = a.has("--allow-external-files");
  applyMemoryBudget(a);
  req.map.read.max_faces = maxFacesFlag(a);
  for (const auto& p : a.all("--puncture")) req.map.topology.punctures.push_back(parsePoint("--puncture", p));
  for (const auto& p : a.all("--cut")) req.map.topology.cuts.push_back(parsePoint("--cut", p));
  req.layout.size = a.getInt("--size", 2048);
  req.layout.square = a.has("--aspect");
  if (req.layout.square && a.get("--aspect") != "1") throw InputError("--aspect: only 1 (square) is supported");
  req.layout.slit_gap_px = a.getDouble("--slit-gap", 4.0);
  req.layout.layout = parseLayoutKind(a.get("--layout", "even"));
  req.layout.even.coarse_faces = a.getInt("--layout-coarse", 50000);
  if (req.layout.even.coarse_faces != 0 && req.layout.even.coarse_faces < 500)
    throw InputError("--layout-coarse must be 0 (off) or at least 500 faces");
  req.auto_cuts = a.getInt("--cuts", 0);
  if (req.auto_cuts < 0 || req.auto_cuts > 16) throw InputError("--cuts must be between 0 and 16");
  if (req.auto_cuts > 0 && req.layout.layout != LayoutKind::Even) throw InputError("--cuts needs --layout even");
  req.layout.even.max_iterations = a.getInt("--layout-iterations", req.layout.even.max_iterations);
  if (req.layout.even.max_iterations < 1 || req.layout.even.max_iterations > 100000)
    throw InputError("--layout-iterations must be between 1 and 100000");
  req.layout.power_of_two = power_of_two_default ? !a.has("--npot") : a.has("--pot");
  req.bake.bakes = parseBakeList(a.get("--bake", default_bakes));
  req.bake.samples = a.getInt("--samples", 4);
  req.normal_depth = a.getInt("--depth", 8);
  req.texture = a.get("--texture");
  if (!req.texture.empty()) protectInputPath(req.texture);
  req.texture_flip_v = a.has("--texture-flip-v");
  req.bake.threads = a.getInt("--threads", 2);
  if (req.bake.threads < 1 || req.bake.threads > 256) throw InputError("--threads must be between 1 and 256");
  req.parts.min_share = a.getDouble("--min-part", req.parts.min_share);
  if (!(req.parts.min_share >= 0 && req.parts.min_share <= 1)) throw InputError("--min-part must be between 0 and 1");
  req.parts.keep_fragments = a.has("--keep-fragments");
}

int cmdAtlas(const std::vector<std::string>& argv) {
  Args a("atlas", argv, kAtlasValues, {"--quiet", "--texture-flip-v", "--pot", "--allow-external-files", "--keep-fragments"});
  if (a.help()) {
    std::printf(
        "usage: slitmap atlas MESH -o OUT_DIR [options]\n\n"
        "Bakes the mesh's textures into one chart filling the parallel slit rectangle and writes\n"
        "OUT_DIR/atlas.obj (+ atlas.mtl) with the new UVs and one image per bake.\n\n"
        "  --layout L      even (default: texels spread evenly over the surface, stretch-optimized)\n"
        "                  or conformal (the slit rectangle itself)\n"
        "  --layout-coarse N  meshes above 3N faces get the even layout solved on a coarse\n"
        "                  triangulation of the domain with about N faces, then read off and\n"
        "                  relaxed locally (default 50000; 0: solve on the mesh itself, slower)\n"
        "  --layout-iterations N  iterations at most on the final metric (default 60)\n"
        "  --min-part F    every connected component with at least this share of the surface area\n"
        "                  or of the faces (and 32 faces) is a part, mapped and packed into the one\n"
        "                  atlas (default 0.001); smaller ones are dropped and listed in the report.\n"
        "                  --keep-fragments keeps every component; --component K maps only K\n"
        "  --cuts N        up to N seams, each from the vertex farthest from the boundary to the\n"
        "                  boundary, kept while each raises the texture efficiency by > 1%%\n"
        "                  (default 0; for closed limbs, fingers, ears; not with quads/cages)\n"
        "  --size N        longer image side in texels (default 2048; 16..16384)\n"
        "  --aspect 1      force a square image (default: the layout's own aspect)\n"
        "  --pot           both image sides powers of two (the longer the largest <= N)\n"
        "  --bake LIST     comma list of color, normal, normal_object, position, checker, scale\n"
        "                  (default color)\n"
        "  --samples S     samples per texel (default 4, deterministic jitter)\n"
        "  --slit-gap PX   open each slit into a gap of PX texels (default 4; 0 = exact layout)\n"
        "  --depth 8|16    bits of the normal maps (default 8)\n"
        "  --texture FILE  base-colour image to bake from instead of the mesh's own (MTL/glTF)\n"
        "  --texture-flip-v  sample that image at (s, 1 - t) (v-down UVs)\n"
        "  --threads T     baking threads (default 2; the images do not depend on it)\n"
        "  --outer I --inner J --weld EPS --component K --puncture X,Y,Z --cut X,Y,Z --ordering O --solver S  as for map\n"
        "  --outer auto    gamma_0 and gamma_1 chosen among the 5 longest loops by the even layout's\n"
        "                  texture efficiency (one map and a small layout per pair; report: loop_choice)\n"
        "  --outer far     gamma_0 and gamma_1 are punctures at both ends of a longest geodesic (as for map)\n"
        "  --allow-external-files  file references inside MESH may leave its folder (as for map)\n"
        "  --max-faces N   refuse meshes with more than N triangles (as for map)\n"
        "  --max-memory MB memory budget (as for map; default 80%% of RAM)\n"
        "  --json FILE     the report (map report plus \"atlas\")\n"
        "  --quiet         no progress lines\n");
    return 0;
  }
  AtlasRequest req;
  readAtlasFlags(a, req, "color", false);
  req.out_dir = a.has("-o") ? a.get("-o") : a.get("--output");
  if (a.has("--json")) checkOutputPath(a.get("--json"));
  Progress progress(a.has("--quiet"));
  AtlasResult r = runAtlas(req, progress);
  std::printf("atlas %dx%d, coverage %.4f%%, colour from %s, %zu files in %s\n", r.layout.width, r.layout.height,
              100 * r.bake.coverage, r.color_source.c_str(), r.files.size(), req.out_dir.c_str());
  std::fputs(mapSummary(r.map).c_str(), stdout);
  if (a.has("--json")) writeJson(a.get("--json"), atlasReport(r, progress));
  return 0;
}

int cmdExport(const std::vector<std::string>& argv) {
  Args a("export", argv, withDisplacementMode(), {"--quiet", "--texture-flip-v", "--npot", "--allow-external-files", "--displaced", "--keep-fragments"});
  if (a.help()) {
    std::printf(
        "usage: slitmap export MESH -o MODEL.glb|MODEL.gltf [options]\n\n"
        "Maps MESH, bakes colour and normal into the slit atlas and writes glTF 2.0: POSITION,\n"
        "NORMAL, TANGENT, TEXCOORD_0, indices, a metallic-roughness material with the baked\n"
        "textures (embedded PNGs in .glb; .gltf writes .bin and PNGs beside it), sampler wrapS\n"
        "REPEAT, wrapT CLAMP_TO_EDGE.\n\n"
        "  --surface S     original (default), quad (the quad remesh) or limit (the fitted\n"
        "                  Catmull-Clark cage's limit surface); quad and limit are baked through\n"
        "                  the shared domain in the exact layout (no slit gap)\n"
        "  --quads N       quad / cage density for quad and limit (default 2000)\n"
        "  --level K       limit tessellation level (default 3)\n"
        "  --displaced     with --surface limit: the limit surface moved by the cage's displacement\n"
        "                  map (the scan detail the smooth limit misses; see slitmap cage)\n"
        "  --displacement-mode vector|normal  the map it is rebuilt from (default vector)\n"
        "  --bake LIST     color,normal (default both)\n"
        "  --layout even|conformal --size N --aspect 1 --samples S --slit-gap PX --depth 8|16\n"
        "  --texture F --texture-flip-v --outer I --inner J --weld EPS --component K\n"
        "  --puncture X,Y,Z --cut X,Y,Z --ordering O --solver S --threads T   as for atlas and map\n"
        "  --npot          allow image sides that are not powers of two (default: powers of two)\n"
        "  --json FILE     the report (atlas report plus \"gltf\")\n");
    return 0;
  }
  ExportRequest req;
  readAtlasFlags(a, req.atlas, "color,normal", true);
  req.surface = a.get("--surface", "original");
  if (req.atlas.auto_cuts > 0 && req.surface != "original")
    throw InputError("--cuts opens seams in the surface the quads and the cage are built on: use it with --surface original");
  req.quads = a.getLong("--quads", 2000);
  req.level = a.getInt("--level", 3);
  req.displaced = a.has("--displaced");
  if (a.has("--displacement-mode") && !req.displaced) throw InputError("export: --displacement-mode needs --displaced");
  req.displacement_mode = parseDisplacementMode(a.get("--displacement-mode", "vector"));
  req.output = a.has("-o") ? a.get("-o") : a.get("--output");
  if (a.has("--json")) checkOutputPath(a.get("--json"));
  Progress progress(a.has("--quiet"));
  ExportResult r = runExport(req, progress);
  std::printf("%s: %zu vertices, %zu triangles, %s indices, %zu bytes; atlas %dx%d\n", req.output.c_str(), r.gltf.vertices,
              r.gltf.triangles, r.gltf.index32 ? "32-bit" : "16-bit", r.gltf.bytes, r.atlas.layout.width, r.atlas.layout.height);
  if (a.has("--json")) writeJson(a.get("--json"), exportReport(r, progress));
  return 0;
}

int cmdRun(const std::vector<std::string>& argv) {
  Args a("run", argv, withDisplacementMode(), {"--quiet", "--texture-flip-v", "--npot", "--allow-external-files", "--displacement", "--keep-fragments"});
  if (a.help()) {
    std::printf(
        "usage: slitmap run MESH -o OUT_DIR [options]\n\n"
        "The main job: slit map (OUT_DIR/map.obj), atlas with colour and normal bakes\n"
        "(OUT_DIR/atlas/), quad remesh (quad.obj, 4 x --quads quads), fitted Catmull-Clark cage\n"
        "(cage.obj, --quads faces, default 2000) and its limit surface (limit.obj, --level K,\n"
        "default 3), GLBs of the original and the limit surface (model.glb, model_limit.glb) and\n"
        "one report of every stage (report.json), with a progress line per stage and a summary.\n"
        "Options: those of atlas (default --bake color,normal; image sides powers of two unless\n"
        "--npot), --quads N, --level K.\n"
        "  --displacement  also bake the cage's displacement map (displacement.exr, in the atlas's\n"
        "                  layout; cage.obj then carries the atlas UVs) and write model_limit.glb\n"
        "                  as the displaced limit surface; --displacement-mode vector|normal\n");
    return 0;
  }
  AtlasRequest req;
  readAtlasFlags(a, req, "color,normal", true);
  if (req.auto_cuts > 0)
    throw InputError("--cuts opens seams in the surface the quads and the cage are built on: use atlas or export");
  if (a.has("--displacement-mode") && !a.has("--displacement")) throw InputError("run: --displacement-mode needs --displacement");
  DisplacementOptions disp;
  disp.mode = parseDisplacementMode(a.get("--displacement-mode", "vector"));
  disp.threads = req.bake.threads;
  disp.slit_gap_px = req.layout.slit_gap_px;
  nlohmann::json lim_quad_json;
  const std::string out = a.has("-o") ? a.get("-o") : a.get("--output");
  req.out_dir = (std::filesystem::path(out) / "atlas").string();
  checkAtlasOutput(out);
  Progress progress(a.has("--quiet"));
  progress.note("run: map + atlas + glTF of " + req.map.input);
  AtlasResult r = computeAtlas(req, progress);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw InputError(fileMessage(out, "cannot create folder: " + ec.message()));
  progress.begin("write_map");
  writeMeshWithCornerUV((std::filesystem::path(out) / "map.obj").string(), r.map.surface.clean.mesh, r.map.uv,
                        "parallel slit map of " + req.map.input);
  writeAtlasFiles(req, r, progress);
  progress.begin("gltf");
  const GltfStats g = writeAtlasGltf((std::filesystem::path(out) / "model.glb").string(), r, req.normal_depth);
  // Derived surfaces: quad remesh (quad.obj), cage (cage.obj) and its limit surface
  // (limit.obj, model_limit.glb), all baked through the shared domain.
  const long quads = a.getLong("--quads", 2000);
  const int level = a.getInt("--level", 3);
  if (quads <= 0) throw InputError("run: --quads must be positive");
  // The derived surfaces need the map, the source texture and the image size of `r`; their
  // own layout is the exact one (no slit gap) evaluated at their slit coordinates.
  const DerivedSurfaceStats lim = exportDerivedSurface("limit", r, req, quads, level,
                                                       (std::filesystem::path(out) / "model_limit.glb").string(), progress, out,
                                                       a.has("--displacement") ? &disp : nullptr);
  QuadOptions qo;
  qo.quads = 4 * quads;
  {
    // Every part's quads in quad.obj (one group per part, each its share of the count).
    progress.begin("quad");
    std::vector<const MapResult*> maps{&r.map};
    for (const auto& m : r.part_maps) maps.push_back(&m);
    const std::vector<QuadRemeshResult> parts = quadParts(maps, qo, kAutoQuadGradings);
    std::vector<QuadPart> files;
    for (size_t k = 0; k < parts.size(); ++k) files.push_back({&parts[k].quads, maps[k]->map.log_rho});
    writeQuadObj((std::filesystem::path(out) / "quad.obj").string(), files);
    const QuadQuality& qq = parts[0].quality;
    long total = 0, irregular = 0, flipped = 0, nonmanifold = 0;
    for (const auto& p : parts)
      total += p.quality.quads, irregular += p.quality.irregular_vertices, flipped += p.quality.flipped,
          nonmanifold += p.quality.nonmanifold;
    progress.end();
    lim_quad_json = {{"file", (std::filesystem::path(out) / "quad.obj").string()}, {"quads", total},
                     {"irregular_vertices", irregular}, {"flipped", flipped}, {"nonmanifold", nonmanifold},
                     {"parts", parts.size()},
                     {"corner_angle_deg", {{"min", qq.angle_min}, {"mean", qq.angle_mean}, {"max", qq.angle_max}}},
                     {"hausdorff_rel", qq.hausdorff}};
  }
  nlohmann::json j = atlasReport(r, progress);
  j["gltf"] = {{"file", (std::filesystem::path(out) / "model.glb").string()}, {"vertices", g.vertices},
               {"triangles", g.triangles}, {"index_bits", g.index32 ? 32 : 16}, {"bytes", g.bytes}};
  j["quad"] = lim_quad_json;
  j["cage"] = {{"file", (std::filesystem::path(out) / "cage.obj").string()}, {"faces", lim.quads},
               {"control_points", lim.control_points}, {"deviation_fitted_rms", lim.fitted_rms},
               {"deviation_unfitted_rms", lim.unfitted_rms}};
  j["limit"] = {{"obj", (std::filesystem::path(out) / "limit.obj").string()},
                {"glb", (std::filesystem::path(out) / "model_limit.glb").string()}, {"level", level},
                {"triangles", lim.gltf.triangles}, {"bytes", lim.gltf.bytes}};
  if (lim.displaced) {
    j["limit"].update(derivedDisplacementJson(lim));
    j["limit"]["displacement_exr"] = (std::filesystem::path(out) / "displacement.exr").string();
    j["cage"]["displaced_rms"] = lim.displaced_error.rms;
  }
  writeJson((std::filesystem::path(out) / "report.json").string(), j);
  std::printf("run: log rho %.6g, %zu loops, flipped %ld; atlas %dx%d coverage %.4f%%; model.glb %zu triangles, %zu bytes; "
              "%.2f s, %s\n",
              r.map.map.log_rho, r.map.surface.topology.loops.size(), r.map.quality.flipped_triangles, r.layout.width,
              r.layout.height, 100 * r.bake.coverage, g.triangles, g.bytes, progress.elapsed(), out.c_str());
  return 0;
}

int cmdDiff(const std::vector<std::string>& argv) {
  Args a("diff", argv, {"--fail-above", "--max-fraction", "-o", "--output"}, {});
  if (a.help()) {
    std::printf(
        "usage: slitmap diff A B [--fail-above T] [-o DIFF.png]\n\n"
        "Compares two images with OpenImageIO (per-channel absolute error of the stored values:\n"
        "[0,1] for PNG, file units for float EXR such as displacement maps):\n"
        "prints mean, RMS and max error, PSNR and the pixels over T. Exit code 1 when any pixel\n"
        "differs by more than T (default 0: any difference), 2 when an image cannot be read or\n"
        "the sizes differ. --max-fraction F tolerates up to that fraction of pixels over T\n"
        "(render tests: edge pixels). -o writes |A - B| scaled so the largest difference is white.\n");
    return 0;
  }
  if (a.positional().size() != 2) throw InputError("diff: expected two images");
  const double t = a.getDouble("--fail-above", 0.0);
  if (t < 0) throw InputError("--fail-above must be >= 0");
  const double max_fraction = a.getDouble("--max-fraction", 0.0);
  if (max_fraction < 0 || max_fraction > 1) throw InputError("--max-fraction must be between 0 and 1");
  const std::string out = a.has("-o") ? a.get("-o") : a.get("--output");
  for (const auto& p : a.positional()) protectInputPath(p);
  if (!out.empty()) checkOutputPath(out);
  const ImageComparison c = compareImages(a.positional()[0], a.positional()[1], t, out);
  std::printf("mean %.6g  rms %.6g  max %.6g at (%d, %d)  psnr %.2f dB  over %.6g: %ld of %ld pixels\n", c.mean_error,
              c.rms_error, c.max_error, c.max_x, c.max_y, c.psnr, t, c.pixels_over, c.pixels);
  return double(c.pixels_over) > max_fraction * double(c.pixels) ? 1 : 0;
}

int cmdGenerateScan(const std::vector<std::string>& argv) {
  Args a("generate", argv, {"-o", "--output", "--faces", "--tiles", "--tile-size", "--threads"}, {});
  if (a.help() || a.positional().size() != 1 || a.positional()[0] != "scan") {
    std::printf("usage: slitmap generate scan -o FILE.obj [--faces N] [--tiles T] [--tile-size S]\n\n"
                "A photogrammetry-style textured scan (a bumpy height field, one boundary loop) written the\n"
                "way Meshroom writes its exports: FILE.obj, FILE.mtl with one material per UDIM tile\n"
                "(TextureAtlas_1001 ...) and texture_1001.png ... beside it (T tiles of S x S, default 4 of\n"
                "1024; T up to 10 in a row, or a square number), the colour an analytic function of the\n"
                "point (io/generate.h scanColor), for tests and benchmarks.\n");
    return a.help() ? 0 : 2;
  }
  const std::string out = a.has("-o") ? a.get("-o") : a.get("--output");
  if (out.empty()) throw InputError("generate: -o FILE.obj is required");
  if (fileExtension(out) != "obj") throw InputError(fileMessage(out, "generate writes OBJ: the output must end in .obj"));
  checkOutputPath(out);
  const TexturedScanFiles f = writeTexturedScan(out, a.getLong("--faces", 200000), int(a.getLong("--tiles", 4)),
                                                int(a.getLong("--tile-size", 1024)), int(a.getLong("--threads", 2)));
  std::printf("%s: %ld vertices, %ld triangles, %d tiles of %dx%d\n", out.c_str(), f.vertices, f.triangles, f.tiles,
              f.tile_size, f.tile_size);
  return 0;
}

}  // namespace

extern "C" int slitmap_image_command(const char* command, int argc, const char* const* argv) {
  std::vector<std::string> args(argv, argv + argc);
  const std::string cmd = command;
  return slitmap::cli::runReportingErrors([&]() -> int {
    if (cmd == "atlas") return cmdAtlas(args);
    if (cmd == "diff") return cmdDiff(args);
    if (cmd == "export") return cmdExport(args);
    if (cmd == "run") return cmdRun(args);
    if (cmd == "cage") return slitmap::cli::cmdCage(args);
    if (cmd == "generate") return cmdGenerateScan(args);
    std::fprintf(stderr, "slitmap: unknown image command '%s'\n", command);
    return 2;
  });
}
