// Image input, output and comparison through OpenImageIO (module slitmap_image; the core
// library stays free of OpenImageIO, whose shared libraries cost 0.36 s at process start).
#pragma once

#include <memory>
#include <set>
#include <string>
#include <vector>

#include "slitmap/atlas/texture_set.h"
#include "slitmap/util/image.h"
#include "slitmap/io/mesh_io.h"

namespace slitmap {

// Reads a colour texture (file or embedded bytes) into linear float RGB. 8- and 16-bit
// images are taken as sRGB-encoded (base-colour textures are), float images as linear.
// Throws InputError ("<file>: <problem>") when it cannot be read.
Image readColorTexture(const TextureRef& ref, const std::string& context);
// Reads a colour texture into a mip pyramid (texture_set.h): 8-bit images kept sRGB-encoded,
// 16-bit (sRGB-encoded) and float (linear) ones as linear float; flip_v reverses the rows
// (sampling (s, t) reads the file at (s, 1 - t)). Same errors as readColorTexture.
TextureImage readTextureImage(const TextureRef& ref, const std::string& context, bool flip_v = false);

// The images a surface samples (imagesUsed): each file read once, UDIM tiles by their
// numbers, the decoded total checked against --max-memory before the first is decoded. A
// missing or unreadable image (a tile too) is an InputError naming its file.
// finest (finestLevelsSampled): per image the finest mip level a bake samples; the finer
// ones are dropped as soon as the pyramid is built, and the memory check counts without them.
std::shared_ptr<const TextureSet> loadTextureSet(const std::vector<Material>& materials, const std::vector<int>& face_material,
                                                 const std::vector<std::set<int>>& used, const std::string& context,
                                                 const PerImage<int>* finest = nullptr);
// The sizes of the images a surface samples, from their headers (the same errors as
// loadTextureSet for a missing or unreadable one, before anything is decoded).
PerImage<std::pair<int, int>> textureSizes(const std::vector<Material>& materials, const std::vector<std::set<int>>& used,
                                           const std::string& context);

// Reads any image as stored (no transfer function), for comparisons.
Image readImageRaw(const std::string& path);

enum class ImageEncoding { Png8Srgb, Png8Linear, Png16Linear, ExrFloat };

// Writes atomically. Linear float in; PNG values are clamped to [0, 1].
void writeImage(const std::string& path, const Image& image, ImageEncoding encoding);

// Encodes a PNG in memory (for embedding in GLB).
std::vector<unsigned char> encodePng(const Image& image, ImageEncoding encoding);

struct ImageComparison {
  double mean_error = 0, rms_error = 0, max_error = 0, psnr = 0;
  long pixels_over = 0;  // pixels with an error above the threshold
  long pixels = 0;
  int max_x = 0, max_y = 0;
};

// OpenImageIO's ImageBufAlgo::compare (per-channel absolute differences of values in
// [0, 1]); optionally writes |A - B| scaled to the full range as a PNG.
ImageComparison compareImages(const std::string& a, const std::string& b, double threshold,
                              const std::string& diff_png = "");

}  // namespace slitmap
