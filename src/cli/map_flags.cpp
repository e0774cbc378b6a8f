#include "map_flags.h"

#include <cmath>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"

namespace slitmap::cli {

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

std::string meshOutput(const Args& a, const char* cmd) {
  const std::string out = a.has("-o") ? a.get("-o") : a.get("--output");
  if (out.empty()) throw InputError(std::string(cmd) + ": -o OUT.obj|OUT.ply is required");
  const std::string ext = fileExtension(out);
  if (ext != "obj" && ext != "ply") throw InputError(fileMessage(out, "output must be .obj or .ply"));
  checkOutputPath(out);
  if (a.has("--json")) checkOutputPath(a.get("--json"));
  return out;
}

std::vector<double> gradingsFrom(const Args& a, const char* cmd, const std::vector<double>& automatic) {
  std::vector<double> g = automatic;
  if (a.has("--grade") && a.get("--grade") != "auto") g = {a.getDouble("--grade", 0.0)};
  for (double x : g)
    if (!(x >= 0 && x <= 4)) throw InputError(std::string(cmd) + ": --grade must be between 0 and 4, or auto");
  return g;
}

void adaptFrom(const Args& a, const char* cmd, QuadOptions& q) {
  const std::string mode = a.has("--adapt") ? a.get("--adapt") : "auto";
  if (mode != "auto" && mode != "none") throw InputError(std::string(cmd) + ": --adapt must be auto or none");
  q.adapt = mode == "none" ? QuadOptions::Adapt::None : QuadOptions::Adapt::Auto;
  if (a.has("--max-edge")) {
    q.max_edge = a.getDouble("--max-edge", 0.0);
    if (!(q.max_edge > 0) || !std::isfinite(q.max_edge)) throw InputError(std::string(cmd) + ": --max-edge must be a positive length");
    if (q.adapt == QuadOptions::Adapt::None) throw InputError(std::string(cmd) + ": --max-edge needs --adapt auto");
  }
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
  req.map.solver = parseSolverKind(a.get("--solver", "auto"));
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

}  // namespace slitmap::cli
