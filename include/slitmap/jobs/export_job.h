// The `export` job (mesh -> slit map -> atlas bakes -> glTF) and the `run` main job
// (map, atlas with colour and normal bakes, glTF of the original surface, one report).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "slitmap/displace/displacement_map.h"
#include "slitmap/jobs/atlas_job.h"
#include "slitmap/gltf/gltf_export.h"

namespace slitmap {

struct ExportRequest {
  AtlasRequest atlas;      // bakes restricted to color and normal; out_dir unused
  std::string surface = "original";  // original | quad | limit (the latter two need issue 4)
  std::string output;      // .glb or .gltf
  long quads = 2000;       // quad / cage density for the quad and limit surfaces
  int level = 3;           // limit tessellation level
  bool displaced = false;  // --displaced (limit only): the limit moved by the cage's displacement map
  DisplacementMode displacement_mode = DisplacementMode::Vector;
};

// A derived surface's numbers (quad or limit), and with a displacement map its measure.
struct DerivedSurfaceStats {
  long quads = 0, control_points = 0;
  double fitted_rms = 0, unfitted_rms = 0;
  bool displaced = false;
  DisplacementMode mode = DisplacementMode::Vector;
  ReconstructionError displaced_error, limit_error;  // rebuilt vs the scan; the limit alone
  GltfStats gltf;
};

struct ExportResult {
  AtlasResult atlas;
  GltfStats gltf;
  DerivedSurfaceStats derived;  // --surface quad | limit
};

ExportResult runExport(const ExportRequest& request, Progress& progress);

// A derived surface (quad remesh or cage limit surface) baked through the shared domain from
// the atlas's source and written as glTF. kind: "quad" or "limit". Uses the map, source
// texture and image size of `atlas`; the derived surface's own layout is the exact
// layout of `atlas` (even: its map at the slit coordinates; no slit gap). With also_write_dir, quad.obj or cage.obj + limit.obj too.
// With `displace` (limit only): the cage's displacement map is baked in the atlas layout of
// `atlas` (its slit gap included; a layout without one gets displace->slit_gap_px for the
// map), the tessellation is the displaced limit, and with
// also_write_dir displacement.exr is written and cage.obj carries the atlas UVs.
DerivedSurfaceStats exportDerivedSurface(const std::string& kind, const AtlasResult& atlas, const AtlasRequest& request,
                                         long quads, int level, const std::string& output, Progress& progress,
                                         const std::string& also_write_dir = "", const DisplacementOptions* displace = nullptr);

// Encodes the colour and normal bakes as PNGs and writes the glTF of the mesh.
GltfStats writeAtlasGltf(const std::string& path, const AtlasResult& atlas, int normal_depth);

nlohmann::json exportReport(const ExportResult& result, const Progress& progress);
// The displacement figures of a displaced limit surface (report "limit" of export and run).
nlohmann::json derivedDisplacementJson(const DerivedSurfaceStats& stats);

}  // namespace slitmap
