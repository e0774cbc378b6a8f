// The `atlas` job: slit map -> layout -> bakes -> images, OBJ + MTL and report in a folder.
#pragma once

#include <nlohmann/json.hpp>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "slitmap/atlas/asset_mesh.h"
#include "slitmap/atlas/atlas_layout.h"
#include "slitmap/atlas/part_packing.h"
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
  // Every part of a multi-part asset (PartRule) into one packed atlas, unless
  // map.clean.component names one (--component K).
  bool all_parts = true;
  PartRule parts;
};

// One part of a multi-part atlas (part_packing.h).
struct PartSummary {
  int component = -1;
  long faces = 0;             // of the part's asset
  double area_share = 0;      // of the parts' surface
  PartRect rect;              // where it sits in the atlas
  double efficiency = 0;      // its own chart's texture efficiency (as laid out alone)
  double texel_density = 0;   // median texels per unit area in the packed atlas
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
  // A multi-part asset: every part (map and layout above are the largest part's; asset,
  // bake and vertex frames hold them all), the parts that failed, the packing's density.
  std::vector<PartSummary> parts;
  std::vector<MapResult> part_maps;  // the maps of the parts after the largest (in parts' order)
  std::vector<PartFailure> part_failures;
  double texels_per_area = 0;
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

// The colour bake's source images between the check before the map (headers: a missing
// image is an error before any work) and the decode before the bake (each image down to the
// finest mip level the bake samples, finestLevelsSampled).
struct SourceTextures {
  std::shared_ptr<const TextureSet> set;        // decoded, or --texture / an array, or the factors alone
  std::vector<std::set<int>> images;            // per material, the tiles the faces use
  PerImage<std::pair<int, int>> sizes;          // their sizes
  std::string used;                             // for the report
};
SourceTextures checkSourceTextures(const AtlasRequest& request, const std::vector<const PreparedSurface*>& surfaces);
// Decodes into textures.set (nothing when it is set already), for bakes of these meshes in
// these layouts.
void loadSourceTextures(const AtlasRequest& request, const CleanMesh& clean,
                        const std::vector<std::pair<const TriMesh*, const AtlasLayout*>>& bakes, SourceTextures& textures);
// The multi-part part of computeAtlas: each part mapped, laid out and baked on its own, the
// charts packed into one image (part_packing.h), the asset of all parts (atlas_parts.cpp).
void atlasOfParts(const AtlasRequest& request, const MapRequest& map_request, std::vector<PreparedSurface> parts,
                  std::vector<PartFailure> failed, SourceTextures textures, Progress& progress, AtlasResult& result);
// Map, layout and asset of one prepared part (result.map.surface).
void layOutPart(const AtlasRequest& request, MapRequest& map_request, const AtlasOptions& layout, Progress& progress,
                AtlasResult& result);
void writeAtlasFiles(const AtlasRequest& request, AtlasResult& result, Progress& progress);

nlohmann::json atlasReport(const AtlasResult& result, const Progress& progress);

}  // namespace slitmap
