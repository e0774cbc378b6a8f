#include "slitmap/export_job.h"

#include "slitmap/atomic_file.h"
#include "slitmap/error.h"
#include "slitmap/image_io.h"
#include "slitmap/mesh_io.h"

namespace slitmap {

GltfStats writeAtlasGltf(const std::string& path, const AtlasResult& R, int normal_depth) {
  GltfInput in;
  in.mesh = &R.map.surface.clean.mesh;
  in.uv = &R.layout.uv;
  in.normals = &R.vertex_normals;
  in.tangents = &R.vertex_tangents;
  if (auto it = R.bake.images.find("color"); it != R.bake.images.end()) in.color_png = encodePng(it->second, ImageEncoding::Png8Srgb);
  if (auto it = R.bake.images.find("normal"); it != R.bake.images.end())
    in.normal_png = encodePng(it->second, normal_depth == 16 ? ImageEncoding::Png16Linear : ImageEncoding::Png8Linear);
  return writeGltf(path, in);
}

ExportResult runExport(const ExportRequest& req, Progress& progress) {
  if (req.surface == "quad" || req.surface == "limit")
    throw InputError("export: --surface " + req.surface +
                     " needs the quad remesh and cage stage, which this version does not have yet");
  if (req.surface != "original") throw InputError("export: --surface must be original, quad or limit");
  const std::string ext = fileExtension(req.output);
  if (req.output.empty()) throw InputError("export: -o MODEL.glb|MODEL.gltf is required");
  if (ext != "glb" && ext != "gltf") throw InputError(fileMessage(req.output, "output must be .glb or .gltf"));
  checkOutputPath(req.output);
  for (const auto& b : req.atlas.bake.bakes)
    if (b != "color" && b != "normal")
      throw InputError("export: --bake takes color and normal only (glTF has no slot for '" + b + "')");
  ExportResult R;
  R.atlas = computeAtlas(req.atlas, progress);
  progress.begin("gltf");
  R.gltf = writeAtlasGltf(req.output, R.atlas, req.atlas.normal_depth);
  progress.end();
  return R;
}

nlohmann::json exportReport(const ExportResult& R, const Progress& progress) {
  nlohmann::json j = atlasReport(R.atlas, progress);
  j["gltf"] = {{"vertices", R.gltf.vertices}, {"triangles", R.gltf.triangles}, {"index_bits", R.gltf.index32 ? 32 : 16},
               {"bytes", R.gltf.bytes}};
  return j;
}

}  // namespace slitmap
