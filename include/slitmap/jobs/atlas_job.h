// The `atlas` job: slit map -> layout -> bakes -> images, OBJ + MTL and report in a folder.
#pragma once

#include <nlohmann/json.hpp>
#include <memory>
#include <string>
#include <vector>

#include "slitmap/atlas/asset_mesh.h"
#include "slitmap/atlas/atlas_layout.h"
#include "slitmap/atlas/bake.h"
#include "slitmap/jobs/pipeline.h"

namespace slitmap {

struct AtlasRequest {
  MapRequest map;             // domain is forced to parallel
  AtlasOptions layout;
  BakeRequest bake;
  int normal_depth = 8;       // 8 or 16 bits for normal maps
  std::string out_dir;
  std::string texture;        // --texture: base-colour image to use instead of the mesh's own
  bool texture_flip_v = false;  // --texture-flip-v: sample it at (s, 1 - t)
  std::shared_ptr<const Image> texture_image;  // a decoded base colour (linear RGB) instead of a file
  int auto_cuts = 0;            // --cuts N: up to N seams, each kept only if the layout improves
};

// --cuts: each seam tried (from the vertex farthest from the boundary), the efficiency of
// the layout with it, and whether it was kept.
struct SeamTrial {
  Eigen::Vector3d from = Eigen::Vector3d::Zero();
  double efficiency = 0;
  bool kept = false;
};

struct AtlasResult {
  MapResult map;
  AtlasLayout layout;              // on the prepared mesh (map.surface.clean.mesh): derived surfaces look it up
  AssetMesh asset;                 // the user's asset with the atlas: what is baked and written
  BakeOutput bake;
  std::string color_source;
  std::string texture_used;        // the base-colour images sampled (comma-separated), if any
  std::vector<std::string> files;  // written, in order
  std::vector<Eigen::Vector3f> vertex_normals, vertex_tangents;  // the frame of the normal bake (per asset vertex)
  std::shared_ptr<const TextureSet> textures;  // the source images sampled (kept for bakes of derived surfaces)
  double efficiency_without_cuts = 0;  // --cuts: the layout before any seam
  std::vector<SeamTrial> seam_trials;  // --cuts: in the order tried
};

// Runs the job and writes OUT_DIR/atlas.obj, atlas.mtl and one image per bake
// (color.png sRGB 8-bit; normal.png, normal_object.png linear 8/16-bit; position.exr,
// scale.exr 32-bit float; checker.png). Everything that can fail on input is checked
// before the first file is written.
AtlasResult runAtlas(const AtlasRequest& request, Progress& progress);

// The parts of runAtlas: checks of the output folder, the computation (writes nothing),
// and the files.
void checkAtlasOutput(const std::string& out_dir);
AtlasResult computeAtlas(const AtlasRequest& request, Progress& progress);
void writeAtlasFiles(const AtlasRequest& request, AtlasResult& result, Progress& progress);

nlohmann::json atlasReport(const AtlasResult& result, const Progress& progress);

}  // namespace slitmap
