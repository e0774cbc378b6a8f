// Mesh input (see mesh_io.h). OpenMesh's readers feed a SoupImporter that records vertices,
// polygons and per-corner UVs as they are, so that non-manifold scans survive reading (an
// OpenMesh mesh cannot hold them); cleaning happens afterwards in mesh_clean.cpp.
#include "slitmap/io/mesh_io.h"

#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <string_view>

#include "slitmap/util/error.h"
#include "slitmap/io/file_refs.h"
#include "slitmap/util/memory_budget.h"

namespace fs = std::filesystem;

namespace slitmap {

std::string fileExtension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext = ext.substr(1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

namespace {

using OpenMesh::IO::BaseImporter;
using OMVH = OpenMesh::VertexHandle;
using OMFH = OpenMesh::FaceHandle;
using OMHH = OpenMesh::HalfedgeHandle;

// Collects what an OpenMesh reader reports, without building connectivity.
// Polygons in one array of corners with offsets. A vector per polygon cost a heap
// allocation per face and about 1 GB at 20M faces (issue 11).
struct PolygonStore {
  std::vector<int> corners;
  std::vector<size_t> start{0};
  std::vector<Eigen::Vector2f> uv;  // per corner; empty until some polygon has texcoords
  std::vector<char> has_uv;         // per polygon: uv holds its corners' texcoords
  bool any_uv = false;              // some polygon came with texcoords (of any count)
  size_t size() const { return start.size() - 1; }
  bool empty() const { return size() == 0; }
  size_t count(size_t f) const { return start[f + 1] - start[f]; }
  const int* vertices(size_t f) const { return corners.data() + start[f]; }
  void add(const int* v, size_t n) {
    corners.insert(corners.end(), v, v + n);
    start.push_back(corners.size());
    has_uv.push_back(0);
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

class SoupImporter : public BaseImporter {
 public:
  std::vector<Eigen::Vector3d> points;
  PolygonStore polygons;
  std::vector<int> polygon_texindex;
  std::vector<Eigen::Vector4f> colors;
  std::vector<char> has_color;
  std::map<int, std::string> textures;
  long bad_index = -1;   // first out-of-range vertex index seen
  long bad_polygon = -1;

  OMVH add_vertex(const OpenMesh::Vec3f& p) override { return add_vertex(OpenMesh::Vec3d(p)); }
  OMVH add_vertex(const OpenMesh::Vec3d& p) override {
    points.emplace_back(p[0], p[1], p[2]);
    colors.emplace_back(1, 1, 1, 1);
    has_color.push_back(0);
    return OMVH(int(points.size()) - 1);
  }
  OMVH add_vertex() override { return add_vertex(OpenMesh::Vec3d(0, 0, 0)); }
  OMHH add_edge(OMVH, OMVH) override { return OMHH(); }
  OMFH add_face(const VHandles& idx) override {
    poly_.clear();
    for (const auto& vh : idx) {
      if (!vh.is_valid() || vh.idx() >= int(points.size())) {
        if (bad_index < 0) { bad_index = vh.idx(); bad_polygon = long(polygons.size()); }
        return OMFH();
      }
      poly_.push_back(vh.idx());
    }
    polygons.add(poly_.data(), poly_.size());
    polygon_texindex.push_back(-1);
    return OMFH(int(polygons.size()) - 1);
  }
  OMFH add_face(OMHH) override { return OMFH(); }
  void add_face_texcoords(OMFH fh, OMVH, const std::vector<OpenMesh::Vec2f>& uv) override {
    // The OBJ reader also reports (empty) 3D texcoords after the 2D ones: ignore empty lists.
    if (uv.empty() || !fh.is_valid() || fh.idx() >= int(polygons.size())) return;
    std::vector<Eigen::Vector2f> t;
    for (const auto& c : uv) t.emplace_back(c[0], c[1]);
    polygons.setUv(size_t(fh.idx()), t.data(), t.size());
  }
  void add_face_texcoords(OMFH fh, OMVH vh, const std::vector<OpenMesh::Vec3f>& uv) override {
    std::vector<OpenMesh::Vec2f> uv2;
    for (const auto& t : uv) uv2.emplace_back(t[0], t[1]);
    add_face_texcoords(fh, vh, uv2);
  }
  void set_face_texindex(OMFH fh, int id) override {
    if (fh.is_valid() && fh.idx() < int(polygons.size())) polygon_texindex[fh.idx()] = id;
  }
  void set_point(OMVH vh, const OpenMesh::Vec3f& p) override {
    if (valid(vh)) points[vh.idx()] = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  void set_halfedge(OMVH, OMHH) override {}
  void set_normal(OMVH, const OpenMesh::Vec3f&) override {}
  void set_normal(OMVH, const OpenMesh::Vec3d&) override {}
  void set_color(OMVH vh, const OpenMesh::Vec3uc& c) override {
    setColor(vh, Eigen::Vector4f(c[0] / 255.f, c[1] / 255.f, c[2] / 255.f, 1.f));
  }
  void set_color(OMVH vh, const OpenMesh::Vec4uc& c) override {
    setColor(vh, Eigen::Vector4f(c[0] / 255.f, c[1] / 255.f, c[2] / 255.f, c[3] / 255.f));
  }
  void set_color(OMVH vh, const OpenMesh::Vec3f& c) override { setColor(vh, Eigen::Vector4f(c[0], c[1], c[2], 1.f)); }
  void set_color(OMVH vh, const OpenMesh::Vec4f& c) override { setColor(vh, Eigen::Vector4f(c[0], c[1], c[2], c[3])); }
  void set_texcoord(OMVH, const OpenMesh::Vec2f&) override {}
  void set_status(OMVH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_next(OMHH, OMHH) override {}
  void set_face(OMHH, OMFH) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OMHH, const OpenMesh::Vec2f&) override {}
  void set_texcoord(OMVH, const OpenMesh::Vec3f&) override {}
  void set_texcoord(OMHH, const OpenMesh::Vec3f&) override {}
  void set_status(OMHH, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4uc&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec3f&) override {}
  void set_color(OpenMesh::EdgeHandle, const OpenMesh::Vec4f&) override {}
  void set_status(OpenMesh::EdgeHandle, const OpenMesh::Attributes::StatusInfo&) override {}
  void set_normal(OMFH, const OpenMesh::Vec3f&) override {}
  void set_normal(OMFH, const OpenMesh::Vec3d&) override {}
  void set_color(OMFH, const OpenMesh::Vec3uc&) override {}
  void set_color(OMFH, const OpenMesh::Vec4uc&) override {}
  void set_color(OMFH, const OpenMesh::Vec3f&) override {}
  void set_color(OMFH, const OpenMesh::Vec4f&) override {}
  void set_status(OMFH, const OpenMesh::Attributes::StatusInfo&) override {}
  void add_texture_information(int id, std::string name) override { textures[id] = name; }
  // Some readers ask the kernel which attributes the target supports; answer with an empty
  // kernel that has texture coordinates and colours (no data is written to it).
  OpenMesh::BaseKernel* kernel() override { return &capabilities_; }
  bool is_triangle_mesh() const override { return false; }
  size_t n_vertices() const override { return points.size(); }
  size_t n_faces() const override { return polygons.size(); }
  size_t n_edges() const override { return 0; }

 private:
  struct Capabilities : OpenMesh::PolyMesh_ArrayKernelT<> {
    Capabilities() {
      request_vertex_texcoords2D();
      request_halfedge_texcoords2D();
      request_vertex_colors();
    }
  } capabilities_;
  std::vector<int> poly_;  // add_face's scratch
  bool valid(OMVH vh) const { return vh.is_valid() && vh.idx() < int(points.size()); }
  void setColor(OMVH vh, const Eigen::Vector4f& c) {
    if (!valid(vh)) return;
    colors[vh.idx()] = c;
    has_color[vh.idx()] = 1;
  }
};

// ---- Minimal PLY header parsing, only to read `tristrips` elements OpenMesh skips ----
struct PlyProperty {
  std::string name, type, count_type;  // count_type non-empty for list properties
};
struct PlyElement {
  std::string name;
  long count = 0;
  std::vector<PlyProperty> props;
};
struct PlyHeader {
  std::string format;  // ascii, binary_little_endian, binary_big_endian
  std::vector<PlyElement> elements;
  std::streamoff data_offset = 0;
  long header_lines = 0;  // lines after the magic, end_header included
};

int plyTypeSize(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

PlyHeader readPlyHeader(std::istream& in, const std::string& path) {
  PlyHeader h;
  std::string line;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0)
    throw InputError(fileMessage(path, "not a PLY file (missing 'ply' magic)"));
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ss(line);
    std::string kw;
    ss >> kw;
    ++h.header_lines;
    if (kw == "format") {
      ss >> h.format;
      if (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian")
        throw InputError(fileMessage(path, "PLY header line " + std::to_string(h.header_lines + 1) + ": unknown format"));
    } else if (kw == "element") {
      PlyElement e;
      if (!(ss >> e.name >> e.count) || e.count < 0)
        throw InputError(fileMessage(path, "PLY header line " + std::to_string(h.header_lines + 1) + ": bad element line"));
      h.elements.push_back(e);
    } else if (kw == "property" && !h.elements.empty()) {
      PlyProperty p;
      std::string t;
      ss >> t;
      if (t == "list") ss >> p.count_type >> p.type >> p.name;
      else { p.type = t; ss >> p.name; }
      if (plyTypeSize(p.type) == 0 || (!p.count_type.empty() && plyTypeSize(p.count_type) == 0))
        throw InputError(fileMessage(path, "PLY header has an unknown property type '" + line + "'"));
      h.elements.back().props.push_back(p);
    } else if (kw == "end_header") {
      if (h.format.empty()) throw InputError(fileMessage(path, "PLY header has no format line"));
      h.data_offset = in.tellg();
      return h;
    }
  }
  throw InputError(fileMessage(path, "PLY header has no end_header (truncated file)"));
}

// The whole file in memory (the text readers parse it in one pass).
std::string fileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  std::string buf(size_t(std::max<std::streamoff>(0, in.tellg())), '\0');
  in.seekg(0);
  if (!in.read(buf.data(), std::streamsize(buf.size()))) throw InputError(fileMessage(path, "read failed"));
  return buf;
}

// OBJ is read here, not by OpenMesh: OpenMesh's iostream reader plus the separate pass that
// catches the nan/inf tokens it cannot report took 1.9 s for a 1M-triangle file, and it
// accepts malformed numbers silently. One pass over the file in memory: v (x y z, optional
// r g b colours), vt (u v), vn (checked, ignored), f (a, a/b, a/b/c, a//c; negative indices
// count back), mtllib / usemtl (the map_Kd texture of each material), everything else
// ignored. Errors name the line.
namespace obj {
const char* skipSpace(const char* p, const char* e) {
  while (p < e && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  return p;
}
const char* tokenEnd(const char* p, const char* e) {
  while (p < e && *p != ' ' && *p != '\t' && *p != '\r' && *p != '\n') ++p;
  return p;
}
// Parses up to `max` numbers; returns how many. Non-numbers stop the parse (count < wanted).
int numbers(const char*& p, const char* e, double* out, int max) {
  int n = 0;
  while (n < max) {
    p = skipSpace(p, e);
    if (p >= e || *p == '\n' || *p == '#') break;
    const char* q = p;
    if (*q == '+') ++q;
    auto r = std::from_chars(q, tokenEnd(q, e), out[n]);
    if (r.ec != std::errc() || (r.ptr < e && *r.ptr != ' ' && *r.ptr != '\t' && *r.ptr != '\r' && *r.ptr != '\n')) return -1;
    p = r.ptr;
    ++n;
  }
  return n;
}
std::map<std::string, std::string> readMtlTextures(const fs::path& file) {
  std::map<std::string, std::string> tex;  // material -> map_Kd
  std::ifstream in(file);
  std::string line, current;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string key;
    ss >> key;
    if (key == "newmtl") {
      ss >> current;
    } else if (key == "map_Kd" && !current.empty()) {
      std::string tok, last;
      while (ss >> tok) last = tok;  // options (-s, -o, ...) come first; the file name last
      if (!last.empty()) tex[current] = last;
    }
  }
  return tex;
}
}  // namespace obj

void readObj(const std::string& path, SoupImporter& soup, bool allow_external) {
  const std::string buf = fileBytes(path);
  const char* p = buf.data();
  const char* const e = p + buf.size();
  std::vector<Eigen::Vector2f> vts;
  std::map<std::string, std::string> material_texture;
  std::map<std::string, int> texture_id;  // texture file -> id (in order of first use)
  int current_tex = -1;
  long line = 0;
  auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, "line " + std::to_string(line) + ": " + what)); };
  std::vector<int> poly;
  std::vector<Eigen::Vector2f> uv;
  while (p < e) {
    ++line;
    const char* eol = static_cast<const char*>(std::memchr(p, '\n', size_t(e - p)));
    if (!eol) eol = e;
    p = obj::skipSpace(p, eol);
    const char* k = p;
    const char* ke = obj::tokenEnd(p, eol);
    const std::string_view key(k, size_t(ke - k));
    p = ke;
    double v[7];
    if (key == "v") {
      const int n = obj::numbers(p, eol, v, 7);
      if (n < 3) fail("a vertex needs three numeric coordinates");
      for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) fail("has a NaN or infinite coordinate");
      soup.points.emplace_back(v[0], v[1], v[2]);
      soup.colors.emplace_back(1, 1, 1, 1);
      soup.has_color.push_back(0);
      if (n >= 6) {
        soup.colors.back() = Eigen::Vector4f(float(v[3]), float(v[4]), float(v[5]), 1.f);
        soup.has_color.back() = 1;
      }
    } else if (key == "vt") {
      const int n = obj::numbers(p, eol, v, 3);
      if (n < 1) fail("a texture coordinate needs numbers");
      for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) fail("has a NaN or infinite coordinate");
      vts.emplace_back(float(v[0]), n > 1 ? float(v[1]) : 0.f);
    } else if (key == "vn") {
      const int n = obj::numbers(p, eol, v, 3);
      if (n < 0) fail("a normal needs numbers");
      for (int i = 0; i < n; ++i)
        if (!std::isfinite(v[i])) fail("has a NaN or infinite coordinate");
    } else if (key == "f") {
      poly.clear();
      uv.clear();
      bool all_uv = true, bad = false;
      while (true) {
        p = obj::skipSpace(p, eol);
        if (p >= eol || *p == '#') break;
        const char* te = obj::tokenEnd(p, eol);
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
        const long nv = long(soup.points.size());
        const long vi = idx[0] < 0 ? nv + idx[0] : idx[0] - 1;
        if (vi < 0 || vi >= nv) {
          if (soup.bad_index < 0) { soup.bad_index = vi; soup.bad_polygon = long(soup.polygons.size()); }
          bad = true;
        }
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
      if (!bad) {
        soup.polygons.add(poly.data(), poly.size());
        if (all_uv && !uv.empty()) soup.polygons.setUv(soup.polygons.size() - 1, uv.data(), uv.size());
        soup.polygon_texindex.push_back(current_tex);
      }
    } else if (key == "mtllib") {
      p = obj::skipSpace(p, eol);
      const std::string name(p, size_t(obj::tokenEnd(p, eol) - p));
      if (!name.empty())
        for (const auto& [m, t] : obj::readMtlTextures(resolveFileReference(path, name, allow_external))) material_texture[m] = t;
    } else if (key == "usemtl") {
      p = obj::skipSpace(p, eol);
      const std::string name(p, size_t(obj::tokenEnd(p, eol) - p));
      current_tex = -1;
      if (auto it = material_texture.find(name); it != material_texture.end()) {
        auto [t, added] = texture_id.emplace(it->second, int(texture_id.size()));
        current_tex = t->second;
        if (added) soup.textures[current_tex] = it->second;
      }
    }
    p = eol + (eol < e ? 1 : 0);
  }
  // A material-less file that names one mtllib texture: OpenMesh reported it too.
  if (soup.textures.empty() && !material_texture.empty()) soup.textures[0] = material_texture.begin()->second;
}



// Binary PLY is read here, not by OpenMesh: OpenMesh's PLY reader took 3 s for a
// 1M-triangle scan and cannot report truncation; this reads the data block once, checks
// every length against the file, and handles `face` and `tristrips` elements, vertex
// colours, and any extra elements or properties (skipped).
enum class PlyType { I8, U8, I16, U16, I32, U32, F32, F64 };

PlyType plyType(const std::string& t) {
  if (t == "char" || t == "int8") return PlyType::I8;
  if (t == "uchar" || t == "uint8") return PlyType::U8;
  if (t == "short" || t == "int16") return PlyType::I16;
  if (t == "ushort" || t == "uint16") return PlyType::U16;
  if (t == "int" || t == "int32") return PlyType::I32;
  if (t == "uint" || t == "uint32") return PlyType::U32;
  if (t == "float" || t == "float32") return PlyType::F32;
  return PlyType::F64;
}

class PlyCursor {
 public:
  PlyCursor(const std::vector<char>& d, bool big, const std::string& path) : d_(d), big_(big), path_(path) {}
  double read(PlyType t) {
    static const size_t sizes[] = {1, 1, 2, 2, 4, 4, 4, 8};
    const size_t n = sizes[int(t)];
    if (pos_ + n > d_.size()) throw InputError(fileMessage(path_, "truncated binary PLY (data ends early)"));
    unsigned char b[8];
    std::memcpy(b, d_.data() + pos_, n);
    pos_ += n;
    if (big_) std::reverse(b, b + n);
    switch (t) {
      case PlyType::I8: return double(int8_t(b[0]));
      case PlyType::U8: return double(b[0]);
      case PlyType::I16: { int16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::U16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
      case PlyType::I32: { int32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::U32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
      case PlyType::F32: { float v; std::memcpy(&v, b, 4); return v; }
      case PlyType::F64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  }
  size_t remaining() const { return d_.size() - pos_; }
  static constexpr size_t kMinValueBytes[8] = {1, 1, 2, 2, 4, 4, 4, 8};

 private:
  const std::vector<char>& d_;
  bool big_;
  std::string path_;
  size_t pos_ = 0;
};

// The ASCII PLY body as a stream of numbers (whitespace-separated; rows need not be lines),
// with the line of each for errors. Integer types must be integers in their range.
class AsciiPlyCursor {
 public:
  AsciiPlyCursor(const std::vector<char>& d, long first_line, const std::string& path)
      : d_(d), path_(path), line_(first_line) {}
  double read(PlyType t) {
    while (pos_ < d_.size() && (d_[pos_] == ' ' || d_[pos_] == '\t' || d_[pos_] == '\r' || d_[pos_] == '\n')) {
      if (d_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= d_.size()) throw InputError(fileMessage(path_, "truncated ASCII PLY (data ends early at line " + std::to_string(line_) + ")"));
    const char* b = d_.data() + pos_;
    const char* e = d_.data() + d_.size();
    double v = 0;
    const auto r = std::from_chars(b, e, v);
    const char* end = r.ptr;
    if (r.ec != std::errc() || (end < e && *end != ' ' && *end != '\t' && *end != '\r' && *end != '\n'))
      throw InputError(fileMessage(path_, "line " + std::to_string(line_) + ": not a number in the PLY data"));
    if (!std::isfinite(v)) throw InputError(fileMessage(path_, "line " + std::to_string(line_) + " has a NaN or infinite value"));
    if (t != PlyType::F32 && t != PlyType::F64) {
      static const double lo[] = {-128, 0, -32768, 0, -2147483648.0, 0}, hi[] = {127, 255, 32767, 65535, 2147483647.0, 4294967295.0};
      if (v != std::floor(v) || v < lo[int(t)] || v > hi[int(t)])
        throw InputError(fileMessage(path_, "line " + std::to_string(line_) + ": value out of range for its integer PLY type"));
    }
    pos_ = size_t(end - d_.data());
    return v;
  }
  size_t remaining() const { return d_.size() - pos_; }
  static constexpr size_t kMinValueBytes[8] = {1, 1, 1, 1, 1, 1, 1, 1};  // one character each

 private:
  const std::vector<char>& d_;
  std::string path_;
  size_t pos_ = 0;
  long line_;
};

// --max-faces: refused before anything is allocated for them where the file states its count.
// A count or index read as a double (PLY lists of any type, OFF's text), as text for an error
// message without converting values no integer type holds.
std::string countText(double x) {
  if (std::abs(x) < 1e15 && x == std::floor(x)) return std::to_string((long long)x);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

// A PLY list length: a whole number from 0 to what is left of the file.
long plyListLength(double n, size_t remaining, const std::string& path, const std::string& element) {
  if (!(n >= 0) || n != std::floor(n))
    throw InputError(fileMessage(path, "bad list length " + countText(n) + " in PLY element '" + element + "'"));
  if (n > double(remaining))
    throw InputError(fileMessage(path, "PLY list longer than the file (element '" + element + "')"));
  return long(n);
}

void checkFaceLimit(const std::string& path, double faces, long max_faces) {
  if (max_faces > 0 && faces > double(max_faces))
    throw InputError(fileMessage(path, countText(faces) + " faces exceed --max-faces " + std::to_string(max_faces)));
}

// The PLY body, binary (PlyCursor) or ASCII (AsciiPlyCursor): every element count is checked
// against the bytes left before anything is allocated for it.
template <class Cursor>
void readPlyBody(Cursor& cur, const std::string& path, const PlyHeader& h, SourceMesh& out, long max_faces) {
  bool have_vertices = false;
  for (const PlyElement& e : h.elements) {
    std::vector<PlyType> types, count_types;
    size_t row_bytes = 0;  // the least a row can take
    for (const auto& p : e.props) {
      types.push_back(plyType(p.type));
      count_types.push_back(p.count_type.empty() ? PlyType::U8 : plyType(p.count_type));
      row_bytes += Cursor::kMinValueBytes[int(p.count_type.empty() ? types.back() : count_types.back())];
    }
    if (e.count < 0) throw InputError(fileMessage(path, "PLY element '" + e.name + "' has a negative count"));
    if (e.name == "face" || e.name == "tristrips") checkFaceLimit(path, double(e.count), max_faces);
    if (row_bytes > 0 && size_t(e.count) > cur.remaining() / row_bytes)
      throw InputError(fileMessage(path, "PLY element '" + e.name + "' count " + std::to_string(e.count) +
                                             " exceeds what the file holds (truncated file or bad header)"));
    // A row of no properties takes no bytes, so its count is not bounded by the file: such an
    // element holds nothing and is skipped (fuzz_ply: `element x 99999999999` with no
    // properties looped for minutes).
    if (row_bytes == 0 && e.name != "vertex") continue;
    if (e.name == "vertex" && !have_vertices) {
      have_vertices = true;
      int ix = -1, iy = -1, iz = -1, ic[4] = {-1, -1, -1, -1};
      for (size_t k = 0; k < e.props.size(); ++k) {
        const std::string& n = e.props[k].name;
        if (n == "x") ix = int(k); else if (n == "y") iy = int(k); else if (n == "z") iz = int(k);
        else if (n == "red" || n == "r") ic[0] = int(k); else if (n == "green" || n == "g") ic[1] = int(k);
        else if (n == "blue" || n == "b") ic[2] = int(k); else if (n == "alpha" || n == "a") ic[3] = int(k);
      }
      if (ix < 0 || iy < 0 || iz < 0) throw InputError(fileMessage(path, "PLY vertex element has no x, y, z"));
      const bool color = ic[0] >= 0 && ic[1] >= 0 && ic[2] >= 0;
      out.positions.resize(size_t(e.count));
      if (color) out.vertex_colors.assign(size_t(e.count), Eigen::Vector4f(1, 1, 1, 1));
      std::vector<double> row(e.props.size());
      for (long r = 0; r < e.count; ++r) {
        for (size_t k = 0; k < e.props.size(); ++k) {
          if (!e.props[k].count_type.empty()) {
            const long n = plyListLength(cur.read(count_types[k]), cur.remaining(), path, e.name);
            for (long j = 0; j < n; ++j) cur.read(types[k]);
            continue;
          }
          row[k] = cur.read(types[k]);
        }
        out.positions[size_t(r)] = Eigen::Vector3d(row[size_t(ix)], row[size_t(iy)], row[size_t(iz)]);
        if (color)
          for (int c = 0; c < 4; ++c) {
            if (ic[c] < 0) continue;
            const bool is_byte = types[size_t(ic[c])] == PlyType::U8;
            out.vertex_colors[size_t(r)][c] = float(is_byte ? row[size_t(ic[c])] / 255.0 : row[size_t(ic[c])]);
          }
      }
      continue;
    }
    const bool faces = e.name == "face", strips = e.name == "tristrips";
    std::vector<int> list;
    for (long r = 0; r < e.count; ++r)
      for (size_t k = 0; k < e.props.size(); ++k) {
        if (e.props[k].count_type.empty()) { cur.read(types[k]); continue; }
        const long n = plyListLength(cur.read(count_types[k]), cur.remaining(), path, e.name);
        const bool indices = (faces || strips) && (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index");
        list.clear();
        const long nv = long(out.positions.size());
        for (long j = 0; j < n; ++j) {
          const double x = cur.read(types[k]);
          if (!indices) continue;
          if (strips && x < 0) {  // a strip restart (-1 by convention)
            list.push_back(-1);
            continue;
          }
          if (!(x >= 0 && x < double(nv)) || x != std::floor(x))  // before converting: x may be any double
            throw InputError(fileMessage(path, e.name + " " + std::to_string(r) + " references vertex index " +
                                                   countText(x) + " out of range (file has " + std::to_string(nv) +
                                                   " vertices)"));
          list.push_back(int(x));
        }
        if (!indices) continue;
        if (faces) {
          ++out.polygons_read;
          if (list.size() > 3) ++out.polygons_triangulated;
          for (size_t j = 1; j + 1 < list.size(); ++j) out.triangles.push_back({list[0], list[j], list[j + 1]});
        } else {
          // Strips restart at -1; the winding alternates along a strip.
          size_t run = 0;
          for (size_t j = 0; j < list.size(); ++j) {
            if (list[j] < 0) { run = 0; continue; }
            if (++run >= 3) {
              int a = list[j - 2], b = list[j - 1], c = list[j];
              if (run % 2 == 0) std::swap(a, b);
              out.triangles.push_back({a, b, c});
              ++out.polygons_read;
            }
          }
        }
      }
  }
  if (!out.triangles.empty() && h.elements.size() && std::none_of(h.elements.begin(), h.elements.end(), [](const PlyElement& e) { return e.name == "face"; }))
    out.notes.push_back("faces read from a PLY 'tristrips' element");
}

void readPly(const std::string& path, const PlyHeader& h, SourceMesh& out, long max_faces) {
  std::vector<char> data(size_t(fs::file_size(path)) - size_t(h.data_offset));
  {
    std::ifstream in(path, std::ios::binary);
    in.seekg(h.data_offset);
    in.read(data.data(), std::streamsize(data.size()));
  }
  if (h.format == "ascii") {
    AsciiPlyCursor cur(data, h.header_lines + 2, path);
    readPlyBody(cur, path, h, out, max_faces);
  } else {
    PlyCursor cur(data, h.format == "binary_big_endian", path);
    readPlyBody(cur, path, h, out, max_faces);
  }
}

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
      b = obj::skipSpace(b, e);
      if (b < e) return true;
    }
    return false;
  };
  const char *b = nullptr, *e = nullptr;
  if (!nextLine(b, e)) fail("empty OFF file");
  std::string magic(b, size_t(obj::tokenEnd(b, e) - b));
  const size_t k = magic.find("OFF");
  if (k == std::string::npos || magic.size() != k + 3) throw InputError(fileMessage(path, "not an OFF file (missing 'OFF' magic)"));
  const std::string prefix = magic.substr(0, k);
  const bool texcoords = prefix.find("ST") != std::string::npos, colors = prefix.find('C') != std::string::npos,
             normals = prefix.find('N') != std::string::npos;
  for (char c : prefix)
    if (c != 'S' && c != 'T' && c != 'C' && c != 'N')
      throw InputError(fileMessage(path, "unsupported OFF variant '" + magic + "' (4D, nOFF and binary OFF are not read)"));
  b = obj::skipSpace(obj::tokenEnd(b, e), e);
  if (b < e && std::string(b, size_t(obj::tokenEnd(b, e) - b)) == "BINARY") fail("binary OFF is not supported");
  double counts[3];
  if (b >= e && !nextLine(b, e)) fail("OFF header has no vertex and face counts (truncated file)");
  const int nc = obj::numbers(b, e, counts, 3);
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
    const int n = obj::numbers(b, e, x, 12);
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
    if (obj::numbers(b, e, &cnt, 1) != 1 || cnt != std::floor(cnt) || cnt < 0) fail("face needs a corner count");
    if (cnt > double(e - b)) fail("face corner count larger than its line");
    idx.resize(size_t(cnt));
    if (obj::numbers(b, e, idx.data(), int(cnt)) != int(cnt)) fail("face has fewer indices than its count");
    ++out.polygons_read;
    if (cnt < 3) continue;  // points and edges carry no surface
    if (cnt > 3) ++out.polygons_triangulated;
    for (double i : idx)
      if (!(i >= 0 && i < double(nv)) || i != std::floor(i))
        fail("face references vertex index " + countText(i) + " out of range (file has " + std::to_string(nv) + " vertices)");
    for (size_t j = 1; j + 1 < idx.size(); ++j) out.triangles.push_back({int(idx[0]), int(idx[j]), int(idx[j + 1])});
  }
}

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
    const char* q = obj::skipSpace(p, eol);
    const std::string key(q, size_t(obj::tokenEnd(q, eol) - q));
    auto fail = [&](const std::string& what) { throw InputError(fileMessage(path, "line " + std::to_string(line) + ": " + what)); };
    if (key == "vertex") {
      q = obj::tokenEnd(q, eol);
      double x[3];
      if (obj::numbers(q, eol, x, 3) != 3) fail("vertex needs three numbers");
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

void finishSoup(const std::string& path, const std::string& ext, bool ok, SoupImporter& soup, SourceMesh& out,
                bool allow_external);

void readOtherFormats(const std::string& path, const std::string& ext, SourceMesh& out, bool allow_external,
                      long max_faces) {
  if (ext == "ply") {
    std::ifstream in(path, std::ios::binary);
    PlyHeader h = readPlyHeader(in, path);
    readPly(path, h, out, max_faces);
    return;
  }
  if (ext == "off") {
    readOff(path, out, max_faces);
    return;
  }
  if (ext == "stl") {
    readStl(path, out, max_faces);
    return;
  }
  SoupImporter soup;
  if (ext == "obj") {
    readObj(path, soup, allow_external);
    finishSoup(path, ext, true, soup, out, allow_external);
    return;
  }
  throw InternalError("no reader for ." + ext);
}

// What every soup reader shares: errors, fan triangulation with per-corner UVs, colours,
// the base-colour texture.
void finishSoup(const std::string& path, const std::string& ext, bool ok, SoupImporter& soup, SourceMesh& out,
                bool allow_external) {
  if (!ok && soup.points.empty())
    throw InputError(fileMessage(path, "cannot parse " + ext + " file (malformed or truncated)"));
  if (soup.bad_index >= 0 || (!ok && !soup.points.empty() && soup.polygons.empty()))
    throw InputError(fileMessage(path, "face " + std::to_string(soup.bad_polygon) +
                                           " references vertex index " + std::to_string(soup.bad_index) +
                                           " out of range (file has " + std::to_string(soup.points.size()) + " vertices)"));
  out.positions = std::move(soup.points);
  bool any_color = std::any_of(soup.has_color.begin(), soup.has_color.end(), [](char c) { return c != 0; });
  if (any_color) out.vertex_colors = std::move(soup.colors);
  const PolygonStore& P = soup.polygons;
  const bool any_uv = P.any_uv;  // then every triangle gets corner UVs (zeros where its polygon has none)
  out.polygons_read = long(P.size());
  out.triangles.reserve(P.corners.size() >= 2 * P.size() ? P.corners.size() - 2 * P.size() : 0);
  if (any_uv) out.corner_uv.reserve(out.triangles.capacity());
  for (size_t f = 0; f < P.size(); ++f) {
    const size_t n = P.count(f);
    const int* poly = P.vertices(f);
    if (n < 3) continue;
    if (n > 3) ++out.polygons_triangulated;
    const bool has_uv = any_uv && P.has_uv[f];
    const Eigen::Vector2f* uv = has_uv ? P.uv.data() + P.start[f] : nullptr;
    for (size_t k = 1; k + 1 < n; ++k) {  // fan triangulation
      out.triangles.push_back({poly[0], poly[k], poly[k + 1]});
      if (any_uv) {
        if (has_uv) out.corner_uv.push_back({uv[0], uv[k], uv[k + 1]});
        else out.corner_uv.push_back({Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0)});
      }
    }
  }
  soup.polygons = PolygonStore();
  if (!soup.textures.empty()) {
    // The first texture the faces use (OBJ: map_Kd of the first material with one).
    int id = soup.textures.begin()->first;
    for (int t : soup.polygon_texindex)
      if (t >= 0 && soup.textures.count(t)) { id = t; break; }
    out.base_color.path = resolveFileReference(path, soup.textures[id], allow_external);
    if (soup.textures.size() > 1)
      out.notes.push_back("file references " + std::to_string(soup.textures.size()) +
                          " textures; only the first used one is the base colour");
  }
}

// ---- glTF 2.0 through tinygltf ----

// Keeps images encoded: slitmap decodes textures with OpenImageIO when it bakes.
bool keepEncodedImage(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                      const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->width = -1;
  image->height = -1;
  return true;
}

// The accessor an attribute or index list names, which must exist.
const tinygltf::Accessor& accessorAt(const tinygltf::Model& m, int index, const std::string& path) {
  if (index < 0 || index >= int(m.accessors.size()))
    throw InputError(fileMessage(path, "glTF primitive names accessor " + std::to_string(index) + ", the file has " +
                                           std::to_string(m.accessors.size())));
  return m.accessors[size_t(index)];
}

const unsigned char* accessorData(const tinygltf::Model& m, const tinygltf::Accessor& a, size_t& stride,
                                  const std::string& path) {
  if (a.sparse.isSparse) throw InputError(fileMessage(path, "sparse glTF accessors are not supported"));
  if (a.bufferView < 0 || a.bufferView >= int(m.bufferViews.size()))
    throw InputError(fileMessage(path, "glTF accessor without a valid bufferView"));
  const auto& view = m.bufferViews[a.bufferView];
  if (view.buffer < 0 || view.buffer >= int(m.buffers.size()))
    throw InputError(fileMessage(path, "glTF bufferView without a valid buffer"));
  const auto& buf = m.buffers[view.buffer];
  const int comp = tinygltf::GetNumComponentsInType(a.type);
  const int csize = tinygltf::GetComponentSizeInBytes(a.componentType);
  if (comp <= 0 || csize <= 0) throw InputError(fileMessage(path, "glTF accessor has an unknown type"));
  stride = a.ByteStride(view);
  if (stride == 0 || stride == size_t(-1)) stride = size_t(comp * csize);
  // Within its bufferView, the view within its buffer; compared without products that could
  // overflow (a hostile count of 2^60 must not wrap around).
  auto past = [&] { throw InputError(fileMessage(path, "glTF accessor reaches past the end of its bufferView or buffer (truncated file?)")); };
  const size_t avail = buf.data.size(), elem = size_t(comp * csize);
  if (view.byteOffset > avail || view.byteLength > avail - view.byteOffset || a.byteOffset > view.byteLength) past();
  const size_t begin = view.byteOffset + a.byteOffset, end = view.byteOffset + view.byteLength;
  if (a.count > 0 && (elem > end - begin || (a.count - 1) > (end - begin - elem) / stride)) past();
  return buf.data.data() + begin;
}

double readComponent(const unsigned char* p, int componentType, bool normalized) {
  switch (componentType) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: { double d; std::memcpy(&d, p, 8); return d; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: { int8_t b = int8_t(p[0]); return normalized ? std::max(b / 127.0, -1.0) : b; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; std::memcpy(&s, p, 2); return normalized ? s / 65535.0 : s; }
    case TINYGLTF_COMPONENT_TYPE_SHORT: { int16_t s; std::memcpy(&s, p, 2); return normalized ? std::max(s / 32767.0, -1.0) : s; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { uint32_t u; std::memcpy(&u, p, 4); return u; }
    case TINYGLTF_COMPONENT_TYPE_INT: { int32_t i; std::memcpy(&i, p, 4); return i; }
  }
  return 0;
}

// Reads accessor element i as up to 4 doubles.
void readElement(const tinygltf::Accessor& a, const unsigned char* base, size_t stride, size_t i, double* out) {
  const int comp = tinygltf::GetNumComponentsInType(a.type);
  const int csize = tinygltf::GetComponentSizeInBytes(a.componentType);
  for (int c = 0; c < comp && c < 4; ++c)
    out[c] = readComponent(base + i * stride + size_t(c * csize), a.componentType, a.normalized);
}

Eigen::Matrix4d nodeMatrix(const tinygltf::Node& n) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  if (n.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) M(r, c) = n.matrix[size_t(c * 4 + r)];
    return M;
  }
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity(), R = Eigen::Matrix4d::Identity(), S = Eigen::Matrix4d::Identity();
  if (n.translation.size() == 3) T.block<3, 1>(0, 3) = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
  if (n.rotation.size() == 4) {
    Eigen::Quaterniond q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);
    R.block<3, 3>(0, 0) = q.normalized().toRotationMatrix();
  }
  if (n.scale.size() == 3) S.diagonal().head<3>() = Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]);
  return T * R * S;
}

// tinygltf's file access for external buffers and images, confined (file_refs.h): it looks a
// URI up as JoinPath(base folder, uri), then as "./uri" (the working directory: never here);
// a reference that leaves the input's folder is recorded and not opened.
struct GltfFiles {
  std::string input, prefix;  // prefix: the base folder tinygltf joins, with its separator
  bool allow = false;
  std::string refused;        // the first refusal's message
  bool resolve(const std::string& p, std::string& real) {
    std::string ref;
    if (prefix.empty()) ref = p;
    else if (p.compare(0, prefix.size(), prefix) == 0) ref = p.substr(prefix.size());
    else return false;  // the working-directory search path
    try {
      real = resolveFileReference(input, ref, allow);
      return true;
    } catch (const InputError& e) {
      if (refused.empty()) refused = e.what();
      return false;
    }
  }
};
bool gltfFileExists(const std::string& p, void* u) {
  std::string real;
  std::error_code ec;
  return static_cast<GltfFiles*>(u)->resolve(p, real) && fs::is_regular_file(real, ec);
}
std::string gltfExpandPath(const std::string& p, void*) { return p; }  // no shell-style expansion
bool gltfReadFile(std::vector<unsigned char>* out, std::string* err, const std::string& p, void* u) {
  std::string real;
  if (!static_cast<GltfFiles*>(u)->resolve(p, real)) {
    if (err) *err = "not read";
    return false;
  }
  std::ifstream in(real, std::ios::binary | std::ios::ate);
  if (!in) {
    if (err) *err = "cannot open";
    return false;
  }
  const std::streamoff n = in.tellg();
  if (n < 0) return false;
  out->resize(size_t(n));
  in.seekg(0);
  return bool(in.read(reinterpret_cast<char*>(out->data()), n));
}
bool gltfWriteFile(std::string*, const std::string&, const std::vector<unsigned char>&, void*) { return false; }

void readGltf(const std::string& path, const std::string& ext, SourceMesh& out, bool allow_external, long max_faces) {
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keepEncodedImage, nullptr);
  GltfFiles files;
  files.input = path;
  files.allow = allow_external;
  if (const size_t cut = path.find_last_of("/\\"); cut != std::string::npos) files.prefix = path.substr(0, cut) + "/";
  loader.SetFsCallbacks({gltfFileExists, gltfExpandPath, gltfReadFile, gltfWriteFile, &files});
  std::string err, warn;
  bool ok = ext == "glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!files.refused.empty()) throw InputError(files.refused);
  if (!ok) {
    std::string msg = err.empty() ? "cannot parse glTF file" : err;
    msg.erase(std::remove(msg.begin(), msg.end(), '\n'), msg.end());
    throw InputError(fileMessage(path, "invalid glTF: " + msg));
  }
  for (const auto& e : model.extensionsRequired)
    if (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression")
      throw InputError(fileMessage(path, "compressed glTF (" + e + ") is not supported"));

  bool any_uv = false, any_color = false;
  int texture_image = -1;
  struct Prim { int mesh, prim; Eigen::Matrix4d M; };
  std::vector<Prim> prims;
  // glTF's nodes form trees (a node has at most one parent): a node reached twice would make
  // a hostile file's few bytes expand exponentially, so it is refused.
  std::vector<char> seen(model.nodes.size(), 0);
  std::function<void(int, const Eigen::Matrix4d&, int)> visit = [&](int node, const Eigen::Matrix4d& parent, int depth) {
    if (node < 0 || node >= int(model.nodes.size()) || depth > 64) return;
    if (seen[size_t(node)])
      throw InputError(fileMessage(path, "glTF node " + std::to_string(node) + " is reached twice (the node hierarchy must be a tree)"));
    seen[size_t(node)] = 1;
    const auto& n = model.nodes[node];
    Eigen::Matrix4d M = parent * nodeMatrix(n);
    if (n.mesh >= 0 && n.mesh < int(model.meshes.size()))
      for (int p = 0; p < int(model.meshes[n.mesh].primitives.size()); ++p) prims.push_back({n.mesh, p, M});
    for (int c : n.children) visit(c, M, depth + 1);
  };
  if (!model.scenes.empty()) {
    int s = model.defaultScene >= 0 && model.defaultScene < int(model.scenes.size()) ? model.defaultScene : 0;
    for (int root : model.scenes[s].nodes) visit(root, Eigen::Matrix4d::Identity(), 0);
  } else {
    for (int m = 0; m < int(model.meshes.size()); ++m)
      for (int p = 0; p < int(model.meshes[m].primitives.size()); ++p) prims.push_back({m, p, Eigen::Matrix4d::Identity()});
  }

  struct Block { size_t first_vertex, first_tri, vcount; bool uv, color; };
  for (const Prim& pr : prims) {
    const auto& prim = model.meshes[pr.mesh].primitives[pr.prim];
    if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
        prim.mode != TINYGLTF_MODE_TRIANGLE_FAN && prim.mode != -1)
      continue;  // points and lines carry no surface
    auto pos_it = prim.attributes.find("POSITION");
    if (pos_it == prim.attributes.end()) continue;
    const auto& pa = accessorAt(model, pos_it->second, path);
    size_t pstride;
    const unsigned char* pdata = accessorData(model, pa, pstride, path);
    // Meshes instanced by several nodes are read once per instance: bound the total early.
    const double corners = double(prim.indices >= 0 ? accessorAt(model, prim.indices, path).count : pa.count);
    const bool list = prim.mode == TINYGLTF_MODE_TRIANGLES || prim.mode == -1;
    const double tris_after = double(out.triangles.size()) + (list ? corners / 3 : std::max(0.0, corners - 2));
    checkFaceLimit(path, tris_after, max_faces);
    checkMemory(path, "the glTF scene's instanced geometry",
                estimateMapBytes(std::max(tris_after, double(out.positions.size() + pa.count) / 2)));
    const size_t base = out.positions.size();
    for (size_t i = 0; i < pa.count; ++i) {
      double xyz[4] = {0, 0, 0, 1};
      readElement(pa, pdata, pstride, i, xyz);
      Eigen::Vector4d p = pr.M * Eigen::Vector4d(xyz[0], xyz[1], xyz[2], 1.0);
      out.positions.emplace_back(p.x(), p.y(), p.z());
    }
    std::vector<Eigen::Vector2f> uv;
    if (auto it = prim.attributes.find("TEXCOORD_0"); it != prim.attributes.end()) {
      const auto& a = accessorAt(model, it->second, path);
      size_t st;
      const unsigned char* d = accessorData(model, a, st, path);
      if (a.count != pa.count) throw InputError(fileMessage(path, "TEXCOORD_0 and POSITION counts differ"));
      uv.resize(a.count);
      for (size_t i = 0; i < a.count; ++i) {
        double t[4] = {0, 0, 0, 0};
        readElement(a, d, st, i, t);
        // glTF's texture origin is the top-left corner; slitmap's (OBJ's) the bottom-left.
        uv[i] = Eigen::Vector2f(float(t[0]), float(1.0 - t[1]));
      }
      any_uv = true;
    }
    if (auto it = prim.attributes.find("COLOR_0"); it != prim.attributes.end()) {
      const auto& a = accessorAt(model, it->second, path);
      size_t st;
      const unsigned char* d = accessorData(model, a, st, path);
      if (a.count != pa.count) throw InputError(fileMessage(path, "COLOR_0 and POSITION counts differ"));
      if (out.vertex_colors.size() < base) out.vertex_colors.resize(base, Eigen::Vector4f(1, 1, 1, 1));
      for (size_t i = 0; i < a.count; ++i) {
        double c[4] = {1, 1, 1, 1};
        readElement(a, d, st, i, c);
        out.vertex_colors.emplace_back(float(c[0]), float(c[1]), float(c[2]), float(c[3]));
      }
      any_color = true;
    }
    std::vector<uint32_t> idx;
    if (prim.indices >= 0) {
      const auto& a = accessorAt(model, prim.indices, path);
      size_t st;
      const unsigned char* d = accessorData(model, a, st, path);
      if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
          a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
          a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
        throw InputError(fileMessage(path, "glTF indices must be unsigned integers"));
      idx.resize(a.count);
      for (size_t i = 0; i < a.count; ++i) {
        double v[4] = {0};
        readElement(a, d, st, i, v);
        if (!(v[0] >= 0 && v[0] < double(pa.count)))
          throw InputError(fileMessage(path, "index " + countText(v[0]) + " out of range (primitive has " +
                                                 std::to_string(pa.count) + " vertices)"));
        idx[i] = uint32_t(v[0]);
      }
    } else {
      idx.resize(pa.count);
      for (size_t i = 0; i < pa.count; ++i) idx[i] = uint32_t(i);
    }
    std::vector<std::array<uint32_t, 3>> tris;
    if (prim.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
      for (size_t k = 2; k < idx.size(); ++k)
        tris.push_back(k % 2 ? std::array<uint32_t, 3>{idx[k - 1], idx[k - 2], idx[k]}
                             : std::array<uint32_t, 3>{idx[k - 2], idx[k - 1], idx[k]});
    } else if (prim.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
      for (size_t k = 2; k < idx.size(); ++k) tris.push_back({idx[0], idx[k - 1], idx[k]});
    } else {
      for (size_t k = 0; k + 2 < idx.size(); k += 3) tris.push_back({idx[k], idx[k + 1], idx[k + 2]});
    }
    // A negative-determinant node transform mirrors the geometry: keep faces front-facing.
    const bool mirrored = pr.M.block<3, 3>(0, 0).determinant() < 0;
    for (auto t : tris) {
      if (mirrored) std::swap(t[1], t[2]);
      out.triangles.push_back({int(base + t[0]), int(base + t[1]), int(base + t[2])});
      if (!uv.empty()) {
        if (out.corner_uv.size() + 1 < out.triangles.size())
          out.corner_uv.resize(out.triangles.size() - 1, {Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0)});
        out.corner_uv.push_back({uv[t[0]], uv[t[1]], uv[t[2]]});
      }
    }
    out.polygons_read += long(tris.size());
    if (texture_image < 0 && prim.material >= 0 && prim.material < int(model.materials.size())) {
      int tex = model.materials[prim.material].pbrMetallicRoughness.baseColorTexture.index;
      if (tex >= 0 && tex < int(model.textures.size())) texture_image = model.textures[tex].source;
    }
  }
  if (any_uv) out.corner_uv.resize(out.triangles.size(), {Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0)});
  if (any_color) out.vertex_colors.resize(out.positions.size(), Eigen::Vector4f(1, 1, 1, 1));
  if (texture_image >= 0 && texture_image < int(model.images.size())) {
    const auto& img = model.images[texture_image];
    out.base_color.bytes = img.image;
    out.base_color.mime = img.mimeType;
    if (!img.uri.empty() && img.uri.rfind("data:", 0) != 0)
      out.base_color.path = resolveFileReference(path, img.uri, allow_external);
  }
}

}  // namespace

SourceMesh readMesh(const std::string& path, const ReadOptions& opt) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(fileMessage(path, "no such file"));
  if (fs::is_directory(path, ec)) throw InputError(fileMessage(path, "is a directory, not a mesh file"));
  const std::string ext = fileExtension(path);
  static const char* known[] = {"obj", "ply", "off", "stl", "gltf", "glb"};
  if (std::find(std::begin(known), std::end(known), ext) == std::end(known))
    throw InputError(fileMessage(path, "unknown mesh format '." + ext + "' (expected .obj .ply .off .stl .gltf .glb)"));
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
  if (ext == "gltf" || ext == "glb") readGltf(path, ext, out, opt.allow_external_files, opt.max_faces);
  else readOtherFormats(path, ext, out, opt.allow_external_files, opt.max_faces);

  if (out.positions.empty()) throw InputError(fileMessage(path, "mesh has no vertices"));
  for (size_t i = 0; i < out.positions.size(); ++i)
    if (!out.positions[i].allFinite()) {
      std::ostringstream ss;
      ss << "vertex " << i << " has a NaN or infinite coordinate";
      throw InputError(fileMessage(path, ss.str()));
    }
  if (out.triangles.empty()) throw InputError(fileMessage(path, "mesh has no faces"));
  checkFaceLimit(path, double(out.triangles.size()), opt.max_faces);  // OBJ, glTF and fanned polygons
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
}

}  // namespace slitmap
