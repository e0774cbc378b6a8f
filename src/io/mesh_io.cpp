// Mesh input (see mesh_io.h): the table of readers, the checks every file gets, UDIM sets.
// The readers (src/io/read_*.cpp) keep what the file says as it is (non-manifold scans
// included); cleaning happens afterwards in mesh_clean.cpp.
#include "slitmap/io/mesh_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "reader_common.h"
#include "slitmap/util/error.h"
#include "slitmap/util/memory_budget.h"

namespace fs = std::filesystem;

namespace slitmap {

namespace readers {
void readObj(const std::string& path, const std::string& ext, SourceMesh& out, const ReadOptions& opt);
void readPly(const std::string& path, const std::string& ext, SourceMesh& out, const ReadOptions& opt);
void readOff(const std::string& path, const std::string& ext, SourceMesh& out, const ReadOptions& opt);
void readStl(const std::string& path, const std::string& ext, SourceMesh& out, const ReadOptions& opt);
void readGltf(const std::string& path, const std::string& ext, SourceMesh& out, const ReadOptions& opt);
}  // namespace readers

std::string fileExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext = ext.substr(1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

namespace {

// One row per format: a new format is one reader file and one row here.
struct Reader {
  const char* ext;
  void (*read)(const std::string&, const std::string&, SourceMesh&, const ReadOptions&);
};
const Reader kReaders[] = {{"obj", readers::readObj},  {"ply", readers::readPly},   {"off", readers::readOff},
                           {"stl", readers::readStl},  {"gltf", readers::readGltf}, {"glb", readers::readGltf}};

const Reader* readerFor(const std::string& ext) {
  for (const Reader& r : kReaders)
    if (ext == r.ext) return &r;
  return nullptr;
}

// The UDIM tile of a face: 1001 + u + 10 v of the UV square its centroid lies in, or -1
// outside the 10-column range.
int udimTile(const std::array<Eigen::Vector2f, 3>& uv) {
  const Eigen::Vector2f c = (uv[0] + uv[1] + uv[2]) / 3.f;
  const double u = std::floor(c.x()), v = std::floor(c.y());
  if (!(u >= 0 && u <= 9 && v >= 0 && v <= 99)) return -1;
  return 1001 + int(u) + 10 * int(v);
}

// Materials whose image names a set of UDIM tiles: "<UDIM>" in the file name, or a 4-digit
// tile number (1001 to 1999) in it that the material's faces use while they lie in other
// tiles too (a material per tile, as Meshroom writes, has one image and stays a plain
// texture; so does wood_1024.png on UVs in [0, 1]).
void markUdimSets(SourceMesh& m) {
  for (size_t k = 0; k < m.materials.size(); ++k) {
    Material& mat = m.materials[k];
    if (mat.base_color.path.empty()) continue;
    const std::string file = fs::path(mat.base_color.path).filename().string();
    if (file.find("<UDIM>") != std::string::npos) {
      mat.udim = true;
      continue;
    }
    size_t at = std::string::npos;
    for (size_t i = 0; i + 4 <= file.size(); ++i) {
      const bool digits = std::all_of(file.begin() + long(i), file.begin() + long(i) + 4, [](char c) { return c >= '0' && c <= '9'; });
      const bool alone = (i == 0 || !std::isdigit((unsigned char)file[i - 1])) && (i + 4 == file.size() || !std::isdigit((unsigned char)file[i + 4]));
      if (digits && alone && file[i] == '1' && file.substr(i, 4) >= "1001") at = i;
    }
    if (at == std::string::npos || m.corner_uv.empty()) continue;
    // The tile named must be one the faces use, and not the only one (wood_1024.png on UVs in
    // [0, 1] is a plain texture).
    const int named = std::stoi(file.substr(at, 4));
    bool uses_named = false, other = false;
    for (size_t t = 0; t < m.triangles.size() && !(uses_named && other); ++t)
      if ((m.face_material.empty() ? 0 : m.face_material[t]) == int(k)) {
        const int tile = udimTile(m.corner_uv[t]);
        (tile == named ? uses_named : other) = true;
      }
    if (!uses_named || !other) continue;
    mat.udim = true;
    const size_t dir = mat.base_color.path.size() - file.size();
    mat.base_color.path.replace(dir + at, 4, "<UDIM>");
  }
}

}  // namespace

const std::vector<std::string>& meshFormats() {
  static const std::vector<std::string> f = [] {
    std::vector<std::string> v;
    for (const Reader& r : kReaders) v.push_back(r.ext);
    return v;
  }();
  return f;
}

SourceMesh readMesh(const std::string& path, const ReadOptions& opt) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fileMessage(path, "no such file"));
  if (fs::is_directory(path, ec)) throw InputError(fileMessage(path, "is a directory, not a mesh file"));
  const std::string ext = fileExtension(path);
  const Reader* reader = readerFor(ext);
  if (!reader) {
    std::string list;
    for (const auto& f : meshFormats()) list += (list.empty() ? "." : " .") + f;
    throw InputError(fileMessage(path, "unknown mesh format '." + ext + "' (expected " + list + ")"));
  }
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw InputError(fileMessage(path, "cannot open file for reading"));
  }
  const auto size = fs::file_size(path, ec);
  if (size == 0) throw InputError(fileMessage(path, "empty file (0 bytes)"));
  if (!ec) checkMemory(path, "reading this file", estimateReadBytes(double(size)));

  SourceMesh out;
  out.path = path;
  out.format = ext;
  reader->read(path, ext, out, opt);
  markUdimSets(out);

  if (out.positions.empty()) throw InputError(fileMessage(path, "mesh has no vertices"));
  for (size_t i = 0; i < out.positions.size(); ++i)
    if (!out.positions[i].allFinite()) {
      std::ostringstream ss;
      ss << "vertex " << i << " has a NaN or infinite coordinate";
      throw InputError(fileMessage(path, ss.str()));
    }
  if (out.triangles.empty()) throw InputError(fileMessage(path, "mesh has no faces"));
  readers::checkFaceLimit(path, double(out.triangles.size()), opt.max_faces);  // OBJ, glTF and fanned polygons
  return out;
}

void validateSourceMesh(const SourceMesh& m, const std::string& name) {
  if (m.triangles.empty()) throw InputError(fileMessage(name, "no triangles"));
  for (size_t i = 0; i < m.positions.size(); ++i)
    if (!m.positions[i].allFinite())
      throw InputError(fileMessage(name, "vertex " + std::to_string(i) + " has a non-finite coordinate"));
  const long n = long(m.positions.size());
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (int c : m.triangles[t])
      if (c < 0 || c >= n)
        throw InputError(fileMessage(name, "triangle " + std::to_string(t) + " uses vertex " + std::to_string(c) + " of " +
                                               std::to_string(n)));
  if (!m.corner_uv.empty() && m.corner_uv.size() != m.triangles.size())
    throw InputError(fileMessage(name, "UVs for " + std::to_string(m.corner_uv.size()) + " triangles, the mesh has " +
                                           std::to_string(m.triangles.size())));
  for (size_t t = 0; t < m.corner_uv.size(); ++t)
    for (const auto& uv : m.corner_uv[t])
      if (!uv.allFinite()) throw InputError(fileMessage(name, "triangle " + std::to_string(t) + " has a non-finite UV"));
  if (!m.vertex_colors.empty() && m.vertex_colors.size() != m.positions.size())
    throw InputError(fileMessage(name, "colours for " + std::to_string(m.vertex_colors.size()) + " vertices, the mesh has " +
                                           std::to_string(m.positions.size())));
  for (size_t i = 0; i < m.vertex_colors.size(); ++i)
    if (!m.vertex_colors[i].allFinite()) throw InputError(fileMessage(name, "vertex " + std::to_string(i) + " has a non-finite colour"));
  if (!m.face_material.empty() && m.face_material.size() != m.triangles.size())
    throw InputError(fileMessage(name, "materials for " + std::to_string(m.face_material.size()) + " triangles, the mesh has " +
                                           std::to_string(m.triangles.size())));
  for (size_t t = 0; t < m.face_material.size(); ++t)
    if (m.face_material[t] < -1 || m.face_material[t] >= int(m.materials.size()))
      throw InputError(fileMessage(name, "triangle " + std::to_string(t) + " names material " + std::to_string(m.face_material[t]) +
                                             " of " + std::to_string(m.materials.size())));
}

}  // namespace slitmap
