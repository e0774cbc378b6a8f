#include "slitmap/jobs/textured_scan_job.h"

#include <filesystem>
#include <thread>
#include <vector>

#include "slitmap/image/image_io.h"
#include "slitmap/util/error.h"
#include "slitmap/util/memory_budget.h"

namespace fs = std::filesystem;

namespace slitmap {

TexturedScanFiles writeTexturedScan(const std::string& obj_path, long faces, int tiles, int tile_size, int threads) {
  if (tile_size < 16 || tile_size > 16384) throw InputError("generate scan: --tile-size must be between 16 and 16384");
  if (faces < 100 || faces > 50000000) throw InputError("generate scan: --faces must be between 100 and 50000000");
  checkMemory(obj_path, "a " + std::to_string(tile_size) + " texture tile", double(tile_size) * tile_size * 3 * 4 * 2);
  TexturedScan S = makeTexturedScan(faces, tiles);
  const fs::path dir = fs::path(obj_path).parent_path();
  const std::string mtl = fs::path(obj_path).stem().string() + ".mtl";
  Image img(tile_size, tile_size, 3);
  for (int k = 0; k < int(S.mesh.materials.size()); ++k) {
    auto rows = [&](int first, int step) {
      for (int y = first; y < tile_size; y += step)
        for (int x = 0; x < tile_size; ++x) {
          const Eigen::Vector2d p = scanTilePoint(S, k, x, y, tile_size);
          const Eigen::Vector3f c = scanColor(p.x(), p.y());
          std::copy(c.data(), c.data() + 3, img.at(x, y));
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < std::max(1, threads); ++t) pool.emplace_back(rows, t, std::max(1, threads));
    rows(0, std::max(1, threads));
    for (auto& t : pool) t.join();
    writeImage((dir / S.mesh.materials[size_t(k)].base_color.path).string(), img, ImageEncoding::Png8Srgb);
  }
  writeSourceMtl((dir / mtl).string(), S.mesh.materials);
  writeSourceObj(obj_path, S.mesh, mtl);
  return {long(S.mesh.positions.size()), long(S.mesh.triangles.size()), int(S.mesh.materials.size()), tile_size};
}

}  // namespace slitmap
