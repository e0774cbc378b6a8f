// glTF 2.0 export (tinygltf): one triangle mesh with POSITION (min/max), NORMAL, TANGENT
// (the frame the normal map was baked in: +U tangent, w = handedness of the +V bitangent),
// TEXCOORD_0 (the atlas), 16- or 32-bit indices, a metallic-roughness material with the
// baked base colour and normal textures, and a sampler with wrapS REPEAT (the atlas is
// seamless across the cut) and wrapT CLAMP_TO_EDGE. `.glb` embeds the PNGs in the binary
// chunk; `.gltf` writes JSON with the .bin and the PNGs beside it.
//
// UV origin: glTF's is the top-left corner of the image, slitmap's (OBJ's) the bottom-left.
// This is the one place that flips: TEXCOORD_0 = (U, 1 - V).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slitmap/util/mesh.h"

namespace slitmap {

struct GltfInput {
  const TriMesh* mesh = nullptr;
  const std::vector<Eigen::Vector2d>* uv = nullptr;      // per half-edge, slitmap convention
  const std::vector<Eigen::Vector3f>* normals = nullptr;  // per vertex
  const std::vector<Eigen::Vector3f>* tangents = nullptr; // per vertex (+U), or null
  std::vector<unsigned char> color_png, normal_png;       // encoded images (may be empty)
  std::string name = "slitmap";
};

struct GltfStats {
  size_t vertices = 0, triangles = 0;
  bool index32 = false;
  size_t bytes = 0;
};

// Writes atomically (.glb or .gltf by extension; the .gltf's side files too). Throws
// InputError for another extension or an unwritable path.
GltfStats writeGltf(const std::string& path, const GltfInput& in);

}  // namespace slitmap
