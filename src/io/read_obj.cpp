// OBJ reader with its MTL materials (see mesh_io.h).
//
// OBJ is read here, not by OpenMesh: OpenMesh's iostream reader plus the separate pass that
// catches the nan/inf tokens it cannot report took 1.9 s for a 1M-triangle file, and it
// accepts malformed numbers silently. One pass over the file in memory: v (x y z, optional
// r g b colours), vt (u v), vn (checked, ignored), f (a, a/b, a/b/c, a//c; negative indices
// count back), mtllib (every material of the MTL file: Kd, map_Kd with its -o / -s options),
// usemtl (the material of the faces that follow), everything else ignored. Errors name the
// line. Polygons are fan-triangulated.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>

#include "reader_common.h"
#include "slitmap/io/file_refs.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/util/error.h"

namespace fs = std::filesystem;

namespace slitmap {
namespace readers {

namespace {

// Polygons in one array of corners with offsets. A vector per polygon cost a heap
// allocation per face and about 1 GB at 20M faces (issue 11).
struct PolygonStore {
  std::vector<int> corners;
  std::vector<size_t> start{0};
  std::vector<Eigen::Vector2f> uv;  // per corner; empty until some polygon has texcoords
  std::vector<char> has_uv;         // per polygon: uv holds its corners' texcoords
  std::vector<int> material;        // per polygon, -1 for none
  bool any_uv = false;              // some polygon came with texcoords (of any count)
  size_t size() const { return start.size() - 1; }
  size_t count(size_t f) const { return start[f + 1] - start[f]; }
  const int* vertices(size_t f) const { return corners.data() + start[f]; }
  void add(const int* v, size_t n, int mat) {
    corners.insert(corners.end(), v, v + n);
    start.push_back(corners.size());
    has_uv.push_back(0);
    material.push_back(mat);
    if (!uv.empty()) uv.resize(corners.size());
  }
  // Texcoords of polygon f, used only when there is one per corner.
  void setUv(size_t f, const Eigen::Vector2f* t, size_t n) {
    any_uv |= n > 0;
    has_uv[f] = n == count(f) ? 1 : 0;
    if (!has_uv[f]) return;
    if (uv.empty()) uv.resize(corners.size());
    std::copy(t, t + n, uv.begin() + long(start[f]));
  }
};

// A material of an MTL file as written (Kd is applied later, once vertex colours are known).
struct MtlMaterial {
  Material material;
  Eigen::Vector3f kd = Eigen::Vector3f::Ones();
  bool has_kd = false;
};

// The numbers of a map_Kd option (-o u [v [w]], -s u [v [w]]), from the tokens after it.
std::vector<double> optionNumbers(const std::vector<std::string>& tok, size_t& i) {
  std::vector<double> v;
  while (i + 1 < tok.size() && v.size() < 3) {
    double x;
    const auto r = std::from_chars(tok[i + 1].data(), tok[i + 1].data() + tok[i + 1].size(), x);
    if (r.ec != std::errc() || r.ptr != tok[i + 1].data() + tok[i + 1].size()) break;
    v.push_back(x);
    ++i;
  }
  return v;
}

// map_Kd [options] file: the file name (it may hold spaces) and the -o / -s transform.
void readMapKd(const std::vector<std::string>& tok, const std::string& obj_path, bool allow_external, Material& m) {
  static const std::map<std::string, int> kArgs = {{"-blendu", 1}, {"-blendv", 1}, {"-bm", 1}, {"-boost", 1}, {"-cc", 1},
                                                    {"-clamp", 1}, {"-imfchan", 1}, {"-mm", 2}, {"-texres", 1}, {"-t", -1}};
  double o[2] = {0, 0}, s[2] = {1, 1};
  size_t i = 1;
  for (; i < tok.size(); ++i) {
    if (tok[i] == "-o" || tok[i] == "-s") {
      const bool off = tok[i] == "-o";
      const std::vector<double> v = optionNumbers(tok, i);
      for (size_t k = 0; k < std::min<size_t>(2, v.size()); ++k) (off ? o : s)[k] = v[k];
      continue;
    }
    const auto it = kArgs.find(tok[i]);
    if (it == kArgs.end()) break;
    if (it->second < 0) optionNumbers(tok, i);
    else i += size_t(it->second);
  }
  std::string name;
  for (; i < tok.size(); ++i) name += (name.empty() ? "" : " ") + tok[i];
  if (name.empty()) return;
  m.base_color.path = resolveFileReference(obj_path, name, allow_external);
  m.transform << float(s[0]), 0, float(o[0]), 0, float(s[1]), float(o[1]);
}

// Every material of an MTL file, in the order defined.
std::vector<MtlMaterial> readMtl(const fs::path& file, const std::string& obj_path, bool allow_external) {
  std::vector<MtlMaterial> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::vector<std::string> tok;
    for (std::string t; ss >> t;) tok.push_back(t);
    if (tok.empty()) continue;
    if (tok[0] == "newmtl") {
      out.emplace_back();
      out.back().material.name = tok.size() > 1 ? tok[1] : "";
    } else if (out.empty()) {
      continue;
    } else if (tok[0] == "map_Kd") {
      readMapKd(tok, obj_path, allow_external, out.back().material);
    } else if (tok[0] == "Kd" && tok.size() >= 4) {
      Eigen::Vector3f kd;
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        const auto r = std::from_chars(tok[size_t(k) + 1].data(), tok[size_t(k) + 1].data() + tok[size_t(k) + 1].size(), kd[k]);
        ok = ok && r.ec == std::errc() && std::isfinite(kd[k]);
      }
      if (ok) out.back().kd = kd, out.back().has_kd = true;
    }
  }
  return out;
}

// The parse of the file into points, colours and polygons.
struct ObjParse {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector4f> colors;
  bool any_color = false;
  PolygonStore polygons;
  std::vector<MtlMaterial> materials;
  bool any_usemtl = false;
};

void parseObj(const std::string& path, bool allow_external, ObjParse& P) {
  const std::string buf = fileBytes(path);
  const char* p = buf.data();
  const char* const e = p + buf.size();
  std::vector<Eigen::Vector2f> vts;
  std::map<std::string, int> by_name;
  int current = -1;
  long line = 0;
  auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, "line " + std::to_string(line) + ": " + what)); };
  std::vector<int> poly;
  std::vector<Eigen::Vector2f> uv;
  while (p < e) {
    ++line;
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(e - p)));
    if (!eol) eol = e;
    p = text::skipSpace(p, eol);
    const char* k = p;
    const char* ke = text::tokenEnd(p, eol);
    const std::string_view key(k, size_t(ke - k));
    p = ke;
    double v[7];
    if (key == "v") {
      const int n = text::numbers(p, eol, v, 7);
      if (n < 3) fail("a vertex needs three numeric coordinates");
      for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) fail("has a NaN or infinite coordinate");
      P.points.emplace_back(v[0], v[1], v[2]);
      P.colors.emplace_back(1, 1, 1, 1);
      if (n >= 6) {
        P.colors.back() = Eigen::Vector4f(float(v[3]), float(v[4]), float(v[5]), 1.f);
        P.any_color = true;
      }
    } else if (key == "vt") {
      const int n = text::numbers(p, eol, v, 3);
      if (n < 1) fail("a texture coordinate needs numbers");
      for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) fail("has a NaN or infinite coordinate");
      vts.emplace_back(float(v[0]), n > 1 ? float(v[1]) : 0.f);
    } else if (key == "vn") {
      const int n = text::numbers(p, eol, v, 3);
      if (n < 0) fail("a normal needs numbers");
      for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) fail("has a NaN or infinite coordinate");
    } else if (key == "f") {
      poly.clear();
      uv.clear();
      bool all_uv = true;
      while (true) {
        p = text::skipSpace(p, eol);
        if (p >= eol || *p == '#') break;
        const char* te = text::tokenEnd(p, eol);
        long idx[3] = {0, 0, 0};
        bool have[3] = {false, false, false};
        int slot = 0;
        const char* q = p;
        while (q < te && slot < 3) {
          if (*q == '/') { ++slot; ++q; continue; }
          auto r = std::from_chars(q, te, idx[slot]);
          if (r.ec != std::errc()) fail("malformed face index '" + std::string(p, size_t(te - p)) + "'");
          have[slot] = true;
          q = r.ptr;
        }
        if (!have[0]) fail("malformed face index '" + std::string(p, size_t(te - p)) + "'");
        const long nv = long(P.points.size());
        const long vi = idx[0] < 0 ? nv + idx[0] : idx[0] - 1;
        if (vi < 0 || vi >= nv)
          throw InputError(fileMessage(path, "face " + std::to_string(P.polygons.size()) + " references vertex index " +
                                                 std::to_string(vi) + " out of range (file has " + std::to_string(nv) + " vertices)"));
        poly.push_back(int(vi));
        if (have[1]) {
          const long nt = long(vts.size());
          const long ti = idx[1] < 0 ? nt + idx[1] : idx[1] - 1;
          if (ti < 0 || ti >= nt) fail("face references texture coordinate " + std::to_string(idx[1]) + " out of range");
          uv.push_back(vts[size_t(ti)]);
        } else {
          all_uv = false;
        }
        p = te;
      }
      P.polygons.add(poly.data(), poly.size(), current);
      if (all_uv && !uv.empty()) P.polygons.setUv(P.polygons.size() - 1, uv.data(), uv.size());
    } else if (key == "mtllib") {
      p = text::skipSpace(p, eol);
      const std::string name(p, size_t(eol - p) - (eol > p && eol[-1] == '\r' ? 1 : 0));
      if (!name.empty())
        for (auto& m : readMtl(resolveFileReference(path, name, allow_external), path, allow_external)) {
          if (by_name.count(m.material.name)) continue;  // the first definition of a name counts
          by_name[m.material.name] = int(P.materials.size());
          P.materials.push_back(std::move(m));
        }
    } else if (key == "usemtl") {
      p = text::skipSpace(p, eol);
      const std::string name(p, size_t(text::tokenEnd(p, eol) - p));
      P.any_usemtl = true;
      auto it = by_name.find(name);
      if (it == by_name.end()) {  // named but not defined: a material of its own, no texture
        it = by_name.emplace(name, int(P.materials.size())).first;
        P.materials.emplace_back();
        P.materials.back().material.name = name;
      }
      current = it->second;
    }
    p = eol + (eol < e ? 1 : 0);
  }
}

}  // namespace

void readObj(const std::string& path, const std::string&, SourceMesh& out, const ReadOptions& opt) {
  ObjParse P;
  parseObj(path, opt.allow_external_files, P);
  out.positions = std::move(P.points);
  if (P.any_color) out.vertex_colors = std::move(P.colors);
  const PolygonStore& S = P.polygons;
  // A file that names an MTL but no usemtl: its faces take the first textured material.
  int fallback = -1;
  if (!P.any_usemtl)
    for (size_t m = 0; m < P.materials.size() && fallback < 0; ++m)
      if (P.materials[m].material.base_color.present()) fallback = int(m);
  const bool any_uv = S.any_uv;  // then every triangle gets corner UVs (zeros where its polygon has none)
  out.polygons_read = long(S.size());
  out.triangles.reserve(S.corners.size() >= 2 * S.size() ? S.corners.size() - 2 * S.size() : 0);
  if (any_uv) out.corner_uv.reserve(out.triangles.capacity());
  const bool materials = !P.materials.empty() && (P.any_usemtl || fallback >= 0);
  if (materials) out.face_material.reserve(out.triangles.capacity());
  for (size_t f = 0; f < S.size(); ++f) {
    const size_t n = S.count(f);
    const int* poly = S.vertices(f);
    if (n < 3) continue;
    if (n > 3) ++out.polygons_triangulated;
    const bool has_uv = any_uv && S.has_uv[f];
    const Eigen::Vector2f* uv = has_uv ? S.uv.data() + S.start[f] : nullptr;
    for (size_t k = 1; k + 1 < n; ++k) {  // fan triangulation
      out.triangles.push_back({poly[0], poly[k], poly[k + 1]});
      if (any_uv) {
        if (has_uv) out.corner_uv.push_back({uv[0], uv[k], uv[k + 1]});
        else out.corner_uv.push_back({Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0)});
      }
      if (materials) out.face_material.push_back(P.any_usemtl ? S.material[f] : fallback);
    }
  }
  if (!materials) return;
  // Kd is the colour of an untextured material; with a texture, or on a file with vertex
  // colours (scanners write Kd 0.8 next to them), it is left out.
  for (auto& m : P.materials) {
    if (m.has_kd && !m.material.base_color.present() && !P.any_color) m.material.factor.head<3>() = m.kd;
    out.materials.push_back(std::move(m.material));
  }
}

}  // namespace readers
}  // namespace slitmap
