// The `cage` command (in the image module: a displacement map is written through
// OpenImageIO): flags -> CageRequest -> runCage -> cage OBJ, limit OBJ, displacement EXR,
// displaced OBJ, report.
#include "cage_command.h"

#include <cstdio>

#include "map_flags.h"
#include "slitmap/image/image_io.h"
#include "slitmap/jobs/cage_job.h"
#include "slitmap/jobs/report.h"
#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"

namespace slitmap::cli {

namespace {

void printCageHelp() {
  std::printf(
      "usage: slitmap cage MESH -o CAGE.obj [--quads N] [--no-fit] [--limit LIMIT.obj --level K]\n"
      "                    [--displacement DISP.exr [--displacement-mode vector|normal] [--size N]] [options]\n\n"
      "Catmull-Clark control cage for OpenSubdiv on the quad remesh, its control points fitted\n"
      "(least squares over OpenSubdiv limit stencils) so the limit surface matches the input.\n\n"
      "  --quads N        cage density (default 2000)\n"
      "  --grade G|auto   grade rows and columns by the conformal factor, 0..4 (0: the square\n"
      "                   quad remesh; 1: about even spacing on the surface); auto (default)\n"
      "                   fits both 0 and 1 and keeps the lower area-weighted RMS\n"
      "  --adapt auto|none  locally refined cage grid where the quads miss the surface (as for\n"
      "                   quad); auto (default) also fits the unrefined grid and keeps the better\n"
      "  --max-edge L     refine every cage face longer than L (mesh units)\n"
      "  --no-fit         keep the quad vertices as control points\n"
      "  --limit FILE     also write the limit surface tessellated at --level K (default 3)\n"
      "  --displacement FILE.exr  bake the scan detail the limit surface misses: per texel of the\n"
      "                   scan's atlas, scan point minus limit point at the same slit coordinates\n"
      "                   (32-bit float EXR); CAGE.obj then carries the atlas UVs\n"
      "  --displacement-mode M  vector (default: tangent, bitangent, normal of the limit, 3\n"
      "                   channels) or normal (scalar along the limit normal, 1 channel)\n"
      "  --size N         the map's longer side (default 2048); --layout even|conformal and\n"
      "                   --slit-gap PX as for atlas\n"
      "  --displaced FILE.obj  write the rebuilt surface (limit + map at --level K)\n"
      "  --threads N      bake threads (default 2)\n"
      "  --outer I --inner J --ordering O --solver S --json FILE  as for map\n%s",
      kCommonHelp);
}

// Output paths: every one checked before any work.
struct CageOutputs {
  std::string cage, limit, displacement, displaced, json;
};

CageOutputs cageOutputs(const Args& a) {
  CageOutputs o;
  o.cage = a.has("-o") ? a.get("-o") : a.get("--output");
  if (o.cage.empty() || fileExtension(o.cage) != "obj") throw InputError("cage: -o CAGE.obj is required");
  checkOutputPath(o.cage);
  o.limit = a.get("--limit");
  if (!o.limit.empty()) {
    if (fileExtension(o.limit) != "obj") throw InputError(fileMessage(o.limit, "the limit surface is written as .obj"));
    checkOutputPath(o.limit);
  }
  o.displacement = a.get("--displacement");
  if (a.has("--displacement") && (o.displacement.empty() || fileExtension(o.displacement) != "exr"))
    throw InputError(fileMessage(o.displacement, "the displacement map is written as .exr"));
  if (!o.displacement.empty()) checkOutputPath(o.displacement);
  o.displaced = a.get("--displaced");
  if (a.has("--displaced") && (o.displaced.empty() || fileExtension(o.displaced) != "obj"))
    throw InputError(fileMessage(o.displaced, "the displaced surface is written as .obj"));
  if (!o.displaced.empty()) checkOutputPath(o.displaced);
  for (const char* flag : {"--displacement-mode", "--size", "--layout", "--slit-gap", "--displaced"})
    if (a.has(flag) && o.displacement.empty()) throw InputError(std::string("cage: ") + flag + " needs --displacement FILE.exr");
  o.json = a.get("--json");
  if (!o.json.empty()) checkOutputPath(o.json);
  return o;
}

CageRequest cageRequest(const Args& a, const std::string& input, bool displacement) {
  CageRequest req;
  req.quads.quads = a.getLong("--quads", 2000);
  if (req.quads.quads <= 0) throw InputError("cage: --quads must be positive");
  req.check_level = a.getInt("--level", 3);
  if (req.check_level < 0 || req.check_level > 6) throw InputError("cage: --level must be between 0 and 6");
  req.gradings = gradingsFrom(a, "cage", kDefaultCageGradings);
  adaptFrom(a, "cage", req.quads);
  req.map = mapRequest(a, input);
  req.cage.fit = !a.has("--no-fit");
  req.displacement = displacement;
  req.displace.mode = parseDisplacementMode(a.get("--displacement-mode", "vector"));
  req.displace.threads = a.getInt("--threads", 2);
  if (req.displace.threads < 1 || req.displace.threads > 256) throw InputError("--threads must be between 1 and 256");
  req.atlas.size = a.getInt("--size", 2048);
  if (req.atlas.size < 16 || req.atlas.size > 16384) throw InputError("cage: --size must be between 16 and 16384");
  req.atlas.layout = parseLayoutKind(a.get("--layout", "even"));
  req.atlas.slit_gap_px = a.getDouble("--slit-gap", 4.0);
  if (!(req.atlas.slit_gap_px >= 0 && req.atlas.slit_gap_px <= 64)) throw InputError("cage: --slit-gap must be between 0 and 64");
  return req;
}

}  // namespace

int cmdCage(const std::vector<std::string>& argv) {
  std::set<std::string> values = kCommonValues;
  values.insert({"-o", "--output", "--outer", "--inner", "--ordering", "--solver", "--quads", "--limit", "--level", "--grade", "--adapt", "--max-edge",
                 "--displacement", "--displacement-mode", "--size", "--layout", "--slit-gap", "--displaced", "--threads"});
  Args a("cage", argv, values, {"--quiet", "--no-fit", "--allow-external-files"});
  if (a.help()) {
    printCageHelp();
    return 0;
  }
  const std::string input = singleInput(a, "cage");
  const CageOutputs out = cageOutputs(a);
  const CageRequest req = cageRequest(a, input, !out.displacement.empty());
  Progress progress(a.has("--quiet"));
  const CageJobResult r = runCage(req, progress);
  progress.begin("write");
  writeCageObj(out.cage, r.cage.quads, r.cage.points, req.displacement ? &r.cage_uv : nullptr);
  if (!out.limit.empty()) writeLimitObj(out.limit, r.cage.quads, r.cage.points, req.check_level, r.map.map.log_rho);
  if (req.displacement) writeImage(out.displacement, r.displacement.image, ImageEncoding::ExrFloat);
  if (!out.displaced.empty()) writeDisplacedObj(out.displaced, r.displaced);
  progress.end();
  const Cage& c = r.cage;
  std::printf("%s: %zu control points, %zu faces; limit deviation (rel. diagonal, area-weighted RMS) fitted RMS %.2e max %.2e, "
              "unfitted RMS %.2e max %.2e\n",
              out.cage.c_str(), c.points.size(), c.quads.quads.size(), c.fitted.rms, c.fitted.max, c.unfitted.rms, c.unfitted.max);
  if (req.displacement)
    std::printf("%s: %dx%d %s displacement; rebuilt surface to the scan (rel. diagonal) RMS %.2e, Hausdorff %.2e "
                "(limit alone RMS %.2e, Hausdorff %.2e)\n",
                out.displacement.c_str(), r.displacement.image.width, r.displacement.image.height,
                displacementModeName(r.displacement.mode).c_str(), r.displaced_error.rms, r.displaced_error.hausdorff,
                r.limit_error.rms, r.limit_error.hausdorff);
  if (!out.json.empty()) writeJson(out.json, cageReport(req, r, progress));
  return 0;
}

}  // namespace slitmap::cli
