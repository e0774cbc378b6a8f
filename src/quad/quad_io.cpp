#include "slitmap/quad/quad_io.h"

#include <cmath>
#include <cstdio>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"

namespace slitmap {

void writeQuadObj(const std::string& path, const QuadMesh& Q, double log_rho) {
  const std::string ext = fileExtension(path);
  if (ext != "obj" && ext != "ply") throw InputError(fileMessage(path, "output must be .obj or .ply"));
  writeAtomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(fileMessage(path, "cannot open output for writing"));
    if (ext == "obj") {
      std::fprintf(f, "# slitmap %s quad remesh: %zu quads, %d columns x %d rows\n", SLITMAP_VERSION, Q.quads.size(), Q.columns,
                   Q.rows);
      for (const auto& p : Q.points) std::fprintf(f, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
      // Two vt per vertex: U and U + 1 (the quads of the last column continue past U = 1).
      for (int pass = 0; pass < 2; ++pass)
        for (const auto& t : Q.tau) std::fprintf(f, "vt %.17g %.17g\n", t.y() / (2 * M_PI) + pass, t.x() / log_rho);
      const int n = int(Q.points.size());
      for (size_t fi = 0; fi < Q.quads.size(); ++fi) {
        const auto& q = Q.quads[fi];
        const std::array<Eigen::Vector2d, 4> t = quadCornerTau(Q, fi);
        std::fputc('f', f);
        for (int k = 0; k < 4; ++k) {
          const int v = q[size_t(k)];
          const bool wrap = t[size_t(k)].y() >= 2 * M_PI;  // column 0 seen from the last column
          std::fprintf(f, " %d/%d", v + 1, v + 1 + (wrap ? n : 0));
        }
        std::fputc('\n', f);
      }
    } else {
      std::fprintf(f, "ply\nformat binary_little_endian 1.0\ncomment slitmap %s quad remesh\nelement vertex %zu\n"
                      "property double x\nproperty double y\nproperty double z\nproperty double u\nproperty double v\n"
                      "element face %zu\nproperty list uchar int vertex_indices\nend_header\n",
                   SLITMAP_VERSION, Q.points.size(), Q.quads.size());
      for (size_t i = 0; i < Q.points.size(); ++i) {
        const double d[5] = {Q.points[i].x(), Q.points[i].y(), Q.points[i].z(), Q.tau[i].x(), Q.tau[i].y()};
        std::fwrite(d, sizeof(double), 5, f);
      }
      for (const auto& q : Q.quads) {
        const unsigned char four = 4;
        std::fwrite(&four, 1, 1, f);
        std::fwrite(q.data(), sizeof(int), 4, f);
      }
    }
    const bool bad = std::ferror(f) != 0;
    std::fclose(f);
    if (bad) throw InputError(fileMessage(path, "write failed"));
  });
}

}  // namespace slitmap
