#include "slitmap/map/mapped_mesh_io.h"

#include <charconv>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"

namespace slitmap {

namespace {

// Shortest representation that reads back to the same double (std::to_chars): exact,
// deterministic, and several times faster than printf("%.17g").
void putNumber(FILE* f, double x) {
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  std::fwrite(buf, 1, size_t(r.ptr - buf), f);
}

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
  for (auto v : M.vertices()) {
    const auto& p = M.point(v);
    std::fputs("v ", f.get());
    putNumber(f.get(), p[0]);
    std::fputc(' ', f.get());
    putNumber(f.get(), p[1]);
    std::fputc(' ', f.get());
    putNumber(f.get(), p[2]);
    std::fputc('\n', f.get());
  }
  // One vt per distinct (vertex, uv) pair, in first-use order.
  std::vector<int> vt_of(M.n_halfedges(), -1);
  std::vector<std::vector<std::pair<Eigen::Vector2d, int>>> per_vertex(M.n_vertices());
  int nvt = 0;
  for (auto fh : M.faces())
    for (auto h : M.fh_range(fh)) {
      const Eigen::Vector2d& t = uv[size_t(h.idx())];
      auto& list = per_vertex[size_t(M.to_vertex_handle(h).idx())];
      int id = -1;
      for (const auto& e : list)
        if (e.first == t) { id = e.second; break; }
      if (id < 0) {
        id = nvt++;
        list.emplace_back(t, id);
        std::fputs("vt ", f.get());
        putNumber(f.get(), t.x());
        std::fputc(' ', f.get());
        putNumber(f.get(), t.y());
        std::fputc('\n', f.get());
      }
      vt_of[size_t(h.idx())] = id;
    }
  if (!material.empty()) std::fprintf(f.get(), "usemtl %s\n", material.c_str());
  for (auto fh : M.faces()) {
    std::fputc('f', f.get());
    for (auto h : M.fh_range(fh))
      std::fprintf(f.get(), " %d/%d", M.to_vertex_handle(h).idx() + 1, vt_of[size_t(h.idx())] + 1);
    std::fputc('\n', f.get());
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
