// `generate scan`: the photogrammetry-style textured sample (io/generate.h, makeTexturedScan)
// written as Meshroom writes its exports: OBJ + MTL (one material per UDIM tile) + one PNG per
// tile, texel centres holding the analytic colour (8-bit sRGB).
#pragma once

#include <string>

#include "slitmap/io/generate.h"

namespace slitmap {

struct TexturedScanFiles {
  long vertices = 0, triangles = 0;
  int tiles = 0, tile_size = 0;
};

// Writes OBJ_PATH, OBJ_PATH's stem + ".mtl" and texture_<tile>.png beside it (each atomically).
// Throws InputError for bad sizes or an unwritable path.
TexturedScanFiles writeTexturedScan(const std::string& obj_path, long faces, int tiles, int tile_size, int threads = 2);

}  // namespace slitmap
