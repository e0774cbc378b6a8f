// STL reader (see mesh_io.h).
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "reader_common.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/util/error.h"
#include "slitmap/util/memory_budget.h"

namespace slitmap {
namespace readers {

namespace {

// STL, binary (80-byte header, uint32 count, 50 bytes per triangle: normal, three float32
// vertices, attribute) or ASCII (solid / facet normal / outer loop / vertex x y z ... /
// endloop / endfacet / endsolid). A file is binary when its size is exactly 84 + 50 count,
// whatever its first bytes say (binary files often start with "solid" too); otherwise it must
// start with "solid". Each triangle gets three positions; cleaning welds the bit-identical
// ones. Binary counts are checked against the file size before anything is allocated; ASCII
// errors name the line; ASCII coordinates are read in double precision.
void readStl(const std::string& path, SourceMesh& out, long max_faces) {
  const std::string buf = fileBytes(path);
  auto addTriangle = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
    const int base = int(out.positions.size());
    out.positions.push_back(a), out.positions.push_back(b), out.positions.push_back(c);
    out.triangles.push_back({base, base + 1, base + 2});
    ++out.polygons_read;
  };
  if (buf.size() >= 84) {
    uint32_t count = 0;
    std::memcpy(&count, buf.data() + 80, 4);
    if (buf.size() == 84 + 50 * uint64_t(count)) {
      checkFaceLimit(path, count, max_faces);
      out.positions.reserve(size_t(count) * 3);
      out.triangles.reserve(count);
      for (uint32_t t = 0; t < count; ++t) {
        const char* r = buf.data() + 84 + 50 * size_t(t) + 12;
        Eigen::Vector3d p[3];
        for (int k = 0; k < 3; ++k) {
          float f[3];
          std::memcpy(f, r + 12 * k, 12);
          p[k] = Eigen::Vector3d(f[0], f[1], f[2]);
          if (!p[k].allFinite())
            throw InputError(fileMessage(path, "binary STL triangle " + std::to_string(t) + " has a NaN or infinite coordinate"));
        }
        addTriangle(p[0], p[1], p[2]);
      }
      return;
    }
  }
  const char* p = buf.data();
  const char* const e = p + buf.size();
  const bool has_nul = std::memchr(buf.data(), '\0', std::min<size_t>(buf.size(), 1024)) != nullptr;  // not text
  if (buf.size() < 5 || buf.compare(0, 5, "solid") != 0 || has_nul) {
    if (buf.size() >= 84)
      throw InputError(fileMessage(path, "binary STL size does not match its triangle count (truncated file or bad header)"));
    throw InputError(fileMessage(path, "not an STL file (no 'solid' and too short for binary STL)"));
  }
  long line = 1;
  std::vector<Eigen::Vector3d> loop;
  while (p < e) {
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(e - p)));
    if (!eol) eol = e;
    const char* q = text::skipSpace(p, eol);
    const std::string key(q, size_t(text::tokenEnd(q, eol) - q));
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, "line " + std::to_string(line) + ": " + what)); };
    if (key == "vertex") {
      q = text::tokenEnd(q, eol);
      double x[3];
      if (text::numbers(q, eol, x, 3) != 3) fail("vertex needs three numbers");
      if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2])) fail("NaN or infinite coordinate");
      loop.emplace_back(x[0], x[1], x[2]);
      if (loop.size() > 1000) fail("more than 1000 vertices in one facet");
    } else if (key == "endloop" || key == "endfacet") {
      if (key == "endloop") {
        if (loop.size() < 3) fail("facet with fewer than three vertices");
        if (loop.size() > 3) ++out.polygons_triangulated;
        for (size_t j = 1; j + 1 < loop.size(); ++j) addTriangle(loop[0], loop[j], loop[j + 1]);
        loop.clear();
      }
    } else if (!key.empty() && key != "solid" && key != "facet" && key != "outer" && key != "endsolid") {
      fail("unexpected '" + key.substr(0, 40) + "' in ASCII STL");
    }
    p = eol + (eol < e ? 1 : 0);
    ++line;
  }
  if (!loop.empty()) throw InputError(fileMessage(path, "truncated ASCII STL (a facet has no endloop)"));
}

}  // namespace

void readStl(const std::string& path, const std::string&, SourceMesh& out, const ReadOptions& opt) { readStl(path, out, opt.max_faces); }

}  // namespace readers
}  // namespace slitmap
