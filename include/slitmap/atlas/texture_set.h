// The base-colour images of a surface's materials, as the bakes sample them.
//
// What it computes: the colour of a source texture at a point, filtered for the size the
// point's sample covers. Each image is a mip pyramid (level 0 the image, each next level half
// the size, 2x2 box-filtered in linear light): a lookup is trilinear at a level of detail
// lod = log2(footprint in source texels) (Williams 1983, "Pyramidal parametrics"), bilinear
// on the two levels around it, so an atlas that samples its sources at a lower resolution
// (16 tiles of 8K into one 8K atlas: 16x by area) averages them instead of aliasing.
// Filtering happens in linear light: 8-bit images are kept sRGB-encoded (a quarter of the
// memory of float RGB; the files are) and each tap is decoded through a table before it is
// weighted. Float and 16-bit images are kept as linear float.
//
// Why not OpenImageIO's TextureSystem: it filters the stored (sRGB-encoded) values, not
// linear light, and a trilinear lookup through it took 118-156 ns against this one's 38-68 ns
// (the same 4M random points of a 2048 tile, lod 2, one thread: 2.3-3.2x; 268M samples of an
// 8K atlas at 4 per texel would spend 30-40 s in it; `slitmap_bench_textures lookups`,
// docs/measurements.md). The level of detail is one footprint per triangle (the bake is affine
// per triangle), from the source UVs' Jacobian over the atlas UVs.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "slitmap/io/mesh_io.h"
#include "slitmap/repair/topology.h"
#include "slitmap/util/image.h"
#include "slitmap/util/mesh.h"

namespace slitmap {

class TextureImage {
 public:
  // From linear float RGB(A) (channels >= 3; grey replicated) or sRGB-encoded 8-bit RGB
  // (row 0 at the top, 3 bytes per pixel).
  static TextureImage fromLinear(const Image& image);
  static TextureImage fromSrgb8(int width, int height, std::vector<std::uint8_t> rgb);
  int width() const { return levels_.empty() ? 0 : levels_[0].width; }
  int height() const { return levels_.empty() ? 0 : levels_[0].height; }
  int levels() const { return int(levels_.size()); }
  bool srgb8() const { return srgb8_; }
  size_t bytes() const;
  // Linear RGB at (s, t) (t = 0 at the bottom row), trilinear at lod >= 0 (0: bilinear on
  // the image itself; never finer than firstLevel()).
  void sample(double s, double t, double lod, Wrap wrap_s, Wrap wrap_t, float out[3]) const;
  // Frees the levels finer than `level`, which a bake that samples the image coarser never
  // reads (16 tiles of 8K into one 8K atlas: level 1 and up, a quarter of the memory);
  // width() and height() stay the image's.
  void dropFinerThan(int level);
  int firstLevel() const { return first_level_; }
  // The bytes a pyramid of a width x height image takes.
  static double estimateBytes(double width, double height, bool srgb8);

 private:
  struct Level {
    int width = 0, height = 0;
    std::vector<std::uint8_t> srgb8;  // 3 per pixel, when the image is 8-bit
    std::vector<float> linear;        // 3 per pixel, otherwise
  };
  std::vector<Level> levels_;
  bool srgb8_ = false;
  int first_level_ = 0;
  void tap(const Level& L, int x, int y, float out[3]) const;
  void bilinear(const Level& L, double s, double t, Wrap ws, Wrap wt, float out[3]) const;
  void buildMips();
};

// Every material's images: the image itself (tile 0) or, for a UDIM set, the tiles its faces
// use (by tile number).
struct TextureSet {
  std::vector<Material> materials;
  std::vector<std::map<int, std::shared_ptr<const TextureImage>>> images;  // per material
  std::vector<int> face_material;  // per source triangle (a face's origin); empty: every face material 0
  // One image for every face (--texture, an array of the Python module).
  static TextureSet single(TextureImage image);
  int materialOf(int origin) const {
    if (face_material.empty()) return materials.empty() ? -1 : 0;
    return origin >= 0 && size_t(origin) < face_material.size() ? face_material[size_t(origin)] : -1;
  }
  // The image and tile of a face whose (transformed) UVs have centroid c: the plain image
  // (REPEAT in both directions), or the UDIM tile holding c with the tile's offset to
  // subtract (CLAMP). Null when the material has no image (or the tile was not loaded).
  const TextureImage* imageFor(int material, const Eigen::Vector2f& c, Eigen::Vector2f& offset, bool& clamp) const;
  size_t bytes() const;
};

// The UDIM tile of UV point c: 1001 + u + 10 v of the square [u, u+1] x [v, v+1] holding it,
// -1 outside the ten columns.
int udimTileOf(const Eigen::Vector2f& c);
// A UDIM pattern's file for a tile ("<UDIM>" replaced by the number).
std::string udimTilePath(const std::string& pattern, int tile);

// Per material, per tile: a value (an image's size, the finest mip level a bake samples).
template <class T>
using PerImage = std::vector<std::map<int, T>>;

// Which images the faces of a prepared mesh (and the punctures' fans) sample: per material,
// the tiles (0 for a plain image). Faces are matched to materials by their origins.
std::vector<std::set<int>> imagesUsed(const TriMesh& mesh, const std::vector<Pole>& poles,
                                      const std::vector<Material>& materials, const std::vector<int>& face_material);

}  // namespace slitmap
