// OFF reader (see mesh_io.h).
#include <cmath>
#include <string>
#include <vector>

#include "reader_common.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/util/error.h"
#include "slitmap/util/memory_budget.h"

namespace slitmap {
namespace readers {

namespace {

// OFF (Geomview): "[ST][C][N]OFF", then "nv nf ne", nv vertex lines (x y z [nx ny nz] [r g b
// [a]] [s t]) and nf face lines (n i1 .. in [colour]); '#' starts a comment. One pass over the
// file in memory, double precision, line-numbered errors; the counts are checked against the
// file's size before anything is allocated (each vertex line takes at least 6 bytes, each
// face line 8).
void readOff(const std::string& path, SourceMesh& out, long max_faces) {
  const std::string buf = fileBytes(path);
  const char* p = buf.data();
  const char* const end = p + buf.size();
  long line = 0;
  auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, "line " + std::to_string(line) + ": " + what)); };
  // the next line that is not blank or a comment, without its comment
  auto nextLine = [&](const char*& b, const char*& e) {
    while (p < end) {
      b = p;
      const char* nl = static_cast<const char*>(std::memchr(p, '\n', size_t(end - p)));
      e = nl ? nl : end;
      p = nl ? nl + 1 : end;
      ++line;
      if (const char* hash = static_cast<const char*>(std::memchr(b, '#', size_t(e - b)))) e = hash;
      b = text::skipSpace(b, e);
      if (b < e) return true;
    }
    return false;
  };
  const char *b = nullptr, *e = nullptr;
  if (!nextLine(b, e)) fail("empty OFF file");
  std::string magic(b, size_t(text::tokenEnd(b, e) - b));
  const size_t k = magic.find("OFF");
  if (k == std::string::npos || magic.size() != k + 3) throw InputError(fileMessage(path, "not an OFF file (missing 'OFF' magic)"));
  const std::string prefix = magic.substr(0, k);
  const bool texcoords = prefix.find("ST") != std::string::npos, colors = prefix.find('C') != std::string::npos,
             normals = prefix.find('N') != std::string::npos;
  for (char c : prefix)
    if (c != 'S' && c != 'T' && c != 'C' && c != 'N')
      throw InputError(fileMessage(path, "unsupported OFF variant '" + magic + "' (4D, nOFF and binary OFF are not read)"));
  b = text::skipSpace(text::tokenEnd(b, e), e);
  if (b < e && std::string(b, size_t(text::tokenEnd(b, e) - b)) == "BINARY") fail("binary OFF is not supported");
  double counts[3];
  if (b >= e && !nextLine(b, e)) fail("OFF header has no vertex and face counts (truncated file)");
  const int nc = text::numbers(b, e, counts, 3);
  if (nc < 2) fail("OFF header needs the vertex and face counts");
  for (int i = 0; i < 2; ++i)
    if (!(counts[i] >= 0) || counts[i] != std::floor(counts[i])) fail("OFF vertex and face counts must be non-negative integers");
  const size_t left = size_t(end - p);
  if (counts[0] > double(left) / 6 || counts[1] > double(left) / 8 || counts[0] * 6 + counts[1] * 8 > double(left))
    fail("OFF counts (" + countText(counts[0]) + " vertices, " + countText(counts[1]) +
         " faces) exceed what the file holds (truncated file or bad header)");
  checkFaceLimit(path, counts[1], max_faces);
  const size_t nv = size_t(counts[0]), nf = size_t(counts[1]);
  out.positions.resize(nv);
  bool any_color = false;
  std::vector<Eigen::Vector4f> color(colors ? nv : 0, Eigen::Vector4f(1, 1, 1, 1));
  for (size_t v = 0; v < nv; ++v) {
    if (!nextLine(b, e)) fail("file ends after " + std::to_string(v) + " of " + std::to_string(nv) + " vertices");
    double x[12];
    const int n = text::numbers(b, e, x, 12);
    if (n < 3) fail("vertex needs three coordinates");
    if (!std::isfinite(x[0]) || !std::isfinite(x[1]) || !std::isfinite(x[2])) fail("NaN or infinite coordinate");
    out.positions[v] = Eigen::Vector3d(x[0], x[1], x[2]);
    const int c0 = 3 + (normals ? 3 : 0);
    if (colors && n >= c0 + 3) {
      const bool bytes = x[c0] > 1 || x[c0 + 1] > 1 || x[c0 + 2] > 1;
      for (int c = 0; c < 3 + (n >= c0 + 4 ? 1 : 0); ++c) color[v][c] = float(bytes ? x[c0 + c] / 255.0 : x[c0 + c]);
      any_color = true;
    }
    (void)texcoords;  // per-vertex texture coordinates of STOFF are not used
  }
  if (any_color) out.vertex_colors = std::move(color);
  std::vector<double> idx;
  for (size_t f = 0; f < nf; ++f) {
    if (!nextLine(b, e)) fail("file ends after " + std::to_string(f) + " of " + std::to_string(nf) + " faces");
    double cnt;
    if (text::numbers(b, e, &cnt, 1) != 1 || cnt != std::floor(cnt) || cnt < 0) fail("face needs a corner count");
    if (cnt > double(e - b)) fail("face corner count larger than its line");
    idx.resize(size_t(cnt));
    if (text::numbers(b, e, idx.data(), int(cnt)) != int(cnt)) fail("face has fewer indices than its count");
    ++out.polygons_read;
    if (cnt < 3) continue;  // points and edges carry no surface
    if (cnt > 3) ++out.polygons_triangulated;
    for (double i : idx)
      if (!(i >= 0 && i < double(nv)) || i != std::floor(i))
        fail("face references vertex index " + countText(i) + " out of range (file has " + std::to_string(nv) + " vertices)");
    for (size_t j = 1; j + 1 < idx.size(); ++j) out.triangles.push_back({int(idx[0]), int(idx[j]), int(idx[j + 1])});
  }
}

}  // namespace

void readOff(const std::string& path, const std::string&, SourceMesh& out, const ReadOptions& opt) { readOff(path, out, opt.max_faces); }

}  // namespace readers
}  // namespace slitmap
