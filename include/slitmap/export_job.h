// The `export` job (mesh -> slit map -> atlas bakes -> glTF) and the `run` main job
// (map, atlas with colour and normal bakes, glTF of the original surface, one report).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "slitmap/atlas_job.h"
#include "slitmap/gltf_export.h"

namespace slitmap {

struct ExportRequest {
  AtlasRequest atlas;      // bakes restricted to color and normal; out_dir unused
  std::string surface = "original";  // original | quad | limit (the latter two need issue 4)
  std::string output;      // .glb or .gltf
};

struct ExportResult {
  AtlasResult atlas;
  GltfStats gltf;
};

ExportResult runExport(const ExportRequest& request, Progress& progress);

// Encodes the colour and normal bakes as PNGs and writes the glTF of the mesh.
GltfStats writeAtlasGltf(const std::string& path, const AtlasResult& atlas, int normal_depth);

nlohmann::json exportReport(const ExportResult& result, const Progress& progress);

}  // namespace slitmap
