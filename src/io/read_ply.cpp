// PLY reader (ASCII and binary; see mesh_io.h).
#include <algorithm>
#include <charconv>
#include <filesystem>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "reader_common.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/util/error.h"
#include "slitmap/util/memory_budget.h"

namespace fs = std::filesystem;

namespace slitmap {
namespace readers {

namespace {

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

// A PLY list length: a whole number from 0 to what is left of the file.
long plyListLength(double n, size_t remaining, const std::string& path, const std::string& element) {
  if (!(n >= 0) || n != std::floor(n))
    throw InputError(fileMessage(path, "bad list length " + countText(n) + " in PLY element '" + element + "'"));
  if (n > double(remaining))
    throw InputError(fileMessage(path, "PLY list longer than the file (element '" + element + "')"));
  return long(n);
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
}  // namespace

void readPly(const std::string& path, const std::string&, SourceMesh& out, const ReadOptions& opt) {
  std::ifstream in(path, std::ios::binary);
  const PlyHeader h = readPlyHeader(in, path);
  readPly(path, h, out, opt.max_faces);
}

}  // namespace readers
}  // namespace slitmap
