#include "slitmap/map/mapped_mesh_io.h"

#include <charconv>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <vector>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"

namespace slitmap {

namespace {

// Text written through a 1 MiB buffer with std::to_chars (the shortest representation that
// reads back to the same double: exact and deterministic): the face lines went through
// fprintf("%d/%d"), 19 s of the 20M-triangle map's OBJ (issue 11).
class TextOut {
 public:
  explicit TextOut(FILE* f) : f_(f) {}
  ~TextOut() { flush(); }
  TextOut(const TextOut&) = delete;
  TextOut& operator=(const TextOut&) = delete;
  void put(char c) { room(1); buf_[n_++] = c; }
  void put(const char* s) {
    const size_t k = std::strlen(s);
    if (k > buf_.size()) {
      flush();
      std::fwrite(s, 1, k, f_);
      return;
    }
    room(k);
    std::memcpy(buf_.data() + n_, s, k);
    n_ += k;
  }
  void number(double x) { room(32); n_ = size_t(std::to_chars(buf_.data() + n_, buf_.data() + n_ + 32, x).ptr - buf_.data()); }
  void integer(long x) { room(24); n_ = size_t(std::to_chars(buf_.data() + n_, buf_.data() + n_ + 24, x).ptr - buf_.data()); }
  void flush() {
    if (n_) std::fwrite(buf_.data(), 1, n_, f_);
    n_ = 0;
  }

 private:
  void room(size_t k) {
    if (n_ + k > buf_.size()) flush();
  }
  FILE* f_;
  std::vector<char> buf_ = std::vector<char>(size_t(1) << 20);
  size_t n_ = 0;
};

struct FileCloser {
  void operator()(FILE* f) const { if (f) std::fclose(f); }
};
using FilePtr = std::unique_ptr<FILE, FileCloser>;

FilePtr openOut(const std::string& tmp, const std::string& path) {
  FilePtr f(std::fopen(tmp.c_str(), "wb"));
  if (!f) throw InputError(fileMessage(path, "cannot open output for writing"));
  return f;
}

void finish(FilePtr& f, const std::string& path) {
  if (std::ferror(f.get()) || std::fclose(f.release()) != 0)
    throw InputError(fileMessage(path, "write failed (disk full?)"));
}

void writeObj(const std::string& tmp, const std::string& path, const TriMesh& M, const std::vector<Eigen::Vector2d>& uv,
              const std::string& comment, const std::string& mtllib, const std::string& material) {
  FilePtr f = openOut(tmp, path);
  std::fprintf(f.get(), "# slitmap %s\n", SLITMAP_VERSION);
  if (!comment.empty()) std::fprintf(f.get(), "# %s\n", comment.c_str());
  if (!mtllib.empty()) std::fprintf(f.get(), "mtllib %s\n", mtllib.c_str());
  {
    TextOut out(f.get());
    for (auto v : M.vertices()) {
      const auto& p = M.point(v);
      out.put("v ");
      out.number(p[0]);
      out.put(' ');
      out.number(p[1]);
      out.put(' ');
      out.number(p[2]);
      out.put('\n');
    }
    // One vt per distinct (vertex, uv) pair, in first-use order. Most vertices have one: its
    // first pair is kept per vertex, and only vertices with more (cut and slit sides) keep a
    // list.
    std::vector<int> vt_of(M.n_halfedges(), -1), first_id(M.n_vertices(), -1);
    std::vector<Eigen::Vector2d> first_uv(M.n_vertices());
    std::map<int, std::vector<std::pair<Eigen::Vector2d, int>>> more;
    int nvt = 0;
    for (auto fh : M.faces())
      for (auto h : M.fh_range(fh)) {
        const Eigen::Vector2d& t = uv[size_t(h.idx())];
        const int v = M.to_vertex_handle(h).idx();
        int id = -1;
        if (first_id[size_t(v)] >= 0 && first_uv[size_t(v)] == t) {
          id = first_id[size_t(v)];
        } else if (first_id[size_t(v)] >= 0) {
          for (const auto& e : more[v])
            if (e.first == t) { id = e.second; break; }
        }
        if (id < 0) {
          id = nvt++;
          if (first_id[size_t(v)] < 0) { first_id[size_t(v)] = id; first_uv[size_t(v)] = t; }
          else more[v].emplace_back(t, id);
          out.put("vt ");
          out.number(t.x());
          out.put(' ');
          out.number(t.y());
          out.put('\n');
        }
        vt_of[size_t(h.idx())] = id;
      }
    if (!material.empty()) {
      out.put("usemtl ");
      out.put(material.c_str());
      out.put('\n');
    }
    for (auto fh : M.faces()) {
      out.put('f');
      for (auto h : M.fh_range(fh)) {
        out.put(' ');
        out.integer(M.to_vertex_handle(h).idx() + 1);
        out.put('/');
        out.integer(vt_of[size_t(h.idx())] + 1);
      }
      out.put('\n');
    }
  }
  finish(f, path);
}

void writePly(const std::string& tmp, const std::string& path, const TriMesh& M, const std::vector<Eigen::Vector2d>& uv,
              const std::string& comment) {
  FilePtr f = openOut(tmp, path);
  std::fprintf(f.get(),
               "ply\nformat binary_little_endian 1.0\ncomment slitmap %s\n%s%s%s"
               "element vertex %zu\nproperty double x\nproperty double y\nproperty double z\n"
               "element face %zu\nproperty list uchar int vertex_indices\nproperty list uchar double texcoord\n"
               "end_header\n",
               SLITMAP_VERSION, comment.empty() ? "" : "comment ", comment.c_str(), comment.empty() ? "" : "\n",
               M.n_vertices(), M.n_faces());
  for (auto v : M.vertices()) {
    const auto& p = M.point(v);
    double xyz[3] = {p[0], p[1], p[2]};
    std::fwrite(xyz, sizeof(double), 3, f.get());
  }
  for (auto fh : M.faces()) {
    unsigned char three = 3, six = 6;
    int idx[3];
    double t[6];
    int k = 0;
    for (auto h : M.fh_range(fh)) {
      idx[k] = M.to_vertex_handle(h).idx();
      t[2 * k] = uv[size_t(h.idx())].x();
      t[2 * k + 1] = uv[size_t(h.idx())].y();
      ++k;
    }
    std::fwrite(&three, 1, 1, f.get());
    std::fwrite(idx, sizeof(int), 3, f.get());
    std::fwrite(&six, 1, 1, f.get());
    std::fwrite(t, sizeof(double), 6, f.get());
  }
  finish(f, path);
}

}  // namespace

void writeMeshWithCornerUV(const std::string& path, const TriMesh& M, const std::vector<Eigen::Vector2d>& uv,
                           const std::string& comment, const std::string& mtllib, const std::string& material) {
  const std::string ext = fileExtension(path);
  if (ext != "obj" && ext != "ply")
    throw InputError(fileMessage(path, "output must be .obj or .ply"));
  writeAtomically(path, [&](const std::string& tmp) {
    if (ext == "obj") writeObj(tmp, path, M, uv, comment, mtllib, material);
    else writePly(tmp, path, M, uv, comment);
  });
}

}  // namespace slitmap
