#include "slitmap/quad/quad_io.h"

#include <cmath>
#include <cstdio>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"

namespace slitmap {

void writeQuadObj(const std::string& path, const QuadMesh& Q, double log_rho) { writeQuadObj(path, {QuadPart{&Q, log_rho}}); }

void writeQuadObj(const std::string& path, const std::vector<QuadPart>& parts) {
  const std::string ext = fileExtension(path);
  if (ext != "obj" && ext != "ply") throw InputError(fileMessage(path, "output must be .obj or .ply"));
  size_t points = 0, quads = 0;
  for (const auto& P : parts) points += P.quads->points.size(), quads += P.quads->quads.size();
  writeAtomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(fileMessage(path, "cannot open output for writing"));
    if (ext == "obj") {
      if (parts.size() == 1)
        std::fprintf(f, "# slitmap %s quad remesh: %zu quads, %d columns x %d rows\n", SLITMAP_VERSION, quads,
                     parts[0].quads->columns, parts[0].quads->rows);
      else
        std::fprintf(f, "# slitmap %s quad remesh: %zu quads in %zu parts\n", SLITMAP_VERSION, quads, parts.size());
      for (const auto& P : parts)
        for (const auto& p : P.quads->points) std::fprintf(f, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
      // Two vt per vertex: U and U + 1 (the quads of the last column continue past U = 1).
      for (const auto& P : parts)
        for (int pass = 0; pass < 2; ++pass)
          for (const auto& t : P.quads->tau) std::fprintf(f, "vt %.17g %.17g\n", t.y() / (2 * M_PI) + pass, t.x() / P.log_rho);
      size_t vbase = 0;
      for (size_t k = 0; k < parts.size(); ++k) {
        const QuadMesh& Q = *parts[k].quads;
        if (parts.size() > 1) std::fprintf(f, "o part_%zu\n", k);
        const int n = int(Q.points.size());
        for (size_t fi = 0; fi < Q.quads.size(); ++fi) {
          const auto& q = Q.quads[fi];
          const std::array<Eigen::Vector2d, 4> t = quadCornerTau(Q, fi);
          std::fputc('f', f);
          for (int c = 0; c < 4; ++c) {
            const long v = long(q[size_t(c)]);
            const bool wrap = t[size_t(c)].y() >= 2 * M_PI;  // column 0 seen from the last column
            std::fprintf(f, " %ld/%ld", long(vbase) + v + 1, 2 * long(vbase) + v + 1 + (wrap ? n : 0));
          }
          std::fputc('\n', f);
        }
        vbase += Q.points.size();
      }
    } else {
      std::fprintf(f, "ply\nformat binary_little_endian 1.0\ncomment slitmap %s quad remesh\nelement vertex %zu\n"
                      "property double x\nproperty double y\nproperty double z\nproperty double u\nproperty double v\n"
                      "element face %zu\nproperty list uchar int vertex_indices\nend_header\n",
                   SLITMAP_VERSION, points, quads);
      for (const auto& P : parts)
        for (size_t i = 0; i < P.quads->points.size(); ++i) {
          const auto& p = P.quads->points[i];
          const auto& t = P.quads->tau[i];
          const double d[5] = {p.x(), p.y(), p.z(), t.x(), t.y()};
          std::fwrite(d, sizeof(double), 5, f);
        }
      int base = 0;
      for (const auto& P : parts) {
        for (const auto& q : P.quads->quads) {
          const unsigned char four = 4;
          const int idx[4] = {q[0] + base, q[1] + base, q[2] + base, q[3] + base};
          std::fwrite(&four, 1, 1, f);
          std::fwrite(idx, sizeof(int), 4, f);
        }
        base += int(P.quads->points.size());
      }
    }
    const bool bad = std::ferror(f) != 0;
    std::fclose(f);
    if (bad) throw InputError(fileMessage(path, "write failed"));
  });
}

}  // namespace slitmap
