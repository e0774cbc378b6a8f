// Image input, output and comparison through OpenImageIO (module slitmap_image; the core
// library stays free of OpenImageIO, whose shared libraries cost 0.36 s at process start).
#pragma once

#include <string>
#include <vector>

#include "slitmap/util/image.h"
#include "slitmap/io/mesh_io.h"

namespace slitmap {

// Reads a colour texture (file or embedded bytes) into linear float RGB. 8- and 16-bit
// images are taken as sRGB-encoded (base-colour textures are), float images as linear.
// Throws InputError ("<file>: <problem>") when it cannot be read.
Image readColorTexture(const TextureRef& ref, const std::string& context);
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
