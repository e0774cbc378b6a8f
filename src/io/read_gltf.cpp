// glTF 2.0 reader through tinygltf (see mesh_io.h): every primitive of the default scene in
// world space, TEXCOORD_0, COLOR_0, and every material's base colour (factor, image,
// KHR_texture_transform) with the material of each triangle.
#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "reader_common.h"
#include "slitmap/io/file_refs.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/util/error.h"
#include "slitmap/util/memory_budget.h"

namespace fs = std::filesystem;

namespace slitmap {
namespace readers {

namespace {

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

// KHR_texture_transform of a texture reference, as an affine map of slitmap's UVs (origin at
// the bottom-left; glTF's is the top-left, t = 1 - t_glTF): glTF's uv' = T R S uv becomes
// F (T R S) F with F the flip, so it applies to the UVs as read.
Eigen::Matrix<float, 2, 3> textureTransform(const tinygltf::ExtensionMap& ext) {
  Eigen::Matrix<float, 2, 3> A;
  A << 1, 0, 0, 0, 1, 0;
  const auto it = ext.find("KHR_texture_transform");
  if (it == ext.end() || !it->second.IsObject()) return A;
  const tinygltf::Value& v = it->second;
  auto num = [](const tinygltf::Value& x, double d) { return x.IsNumber() ? x.GetNumberAsDouble() : d; };
  double ox = 0, oy = 0, sx = 1, sy = 1;
  if (v.Has("offset") && v.Get("offset").IsArray() && v.Get("offset").ArrayLen() == 2)
    ox = num(v.Get("offset").Get(0), 0), oy = num(v.Get("offset").Get(1), 0);
  if (v.Has("scale") && v.Get("scale").IsArray() && v.Get("scale").ArrayLen() == 2)
    sx = num(v.Get("scale").Get(0), 1), sy = num(v.Get("scale").Get(1), 1);
  const double r = v.Has("rotation") ? num(v.Get("rotation"), 0) : 0;
  // glTF: uv' = [[c, s], [-s, c]] diag(sx, sy) uv + o  (KHR_texture_transform's matrix)
  Eigen::Matrix2d M;
  M << std::cos(r) * sx, std::sin(r) * sy, -std::sin(r) * sx, std::cos(r) * sy;
  const Eigen::Vector2d o(ox, oy);
  const Eigen::Matrix2d F = Eigen::Vector2d(1, -1).asDiagonal();
  const Eigen::Vector2d f0(0, 1);
  const Eigen::Matrix2d FMF = F * M * F;
  const Eigen::Vector2d b = F * M * f0 + F * o + f0;
  A << float(FMF(0, 0)), float(FMF(0, 1)), float(b.x()), float(FMF(1, 0)), float(FMF(1, 1)), float(b.y());
  if (!A.allFinite()) throw InputError("KHR_texture_transform with a non-finite value");
  return A;
}

// Every material: its base colour factor (linear RGBA), its base colour image (embedded bytes
// or a file inside the input's folder) and that texture's transform.
void readMaterials(const tinygltf::Model& model, const std::string& path, bool allow_external, SourceMesh& out) {
  for (const auto& m : model.materials) {
    Material mat;
    mat.name = m.name;
    const auto& f = m.pbrMetallicRoughness.baseColorFactor;
    if (f.size() == 4) mat.factor = Eigen::Vector4f(float(f[0]), float(f[1]), float(f[2]), float(f[3]));
    if (!mat.factor.allFinite()) throw InputError(fileMessage(path, "material '" + m.name + "' has a non-finite baseColorFactor"));
    const int tex = m.pbrMetallicRoughness.baseColorTexture.index;
    if (tex >= 0 && tex < int(model.textures.size())) {
      const int src = model.textures[size_t(tex)].source;
      if (src >= 0 && src < int(model.images.size())) {
        const auto& img = model.images[size_t(src)];
        mat.base_color.bytes = img.image;
        mat.base_color.mime = img.mimeType;
        if (!img.uri.empty() && img.uri.rfind("data:", 0) != 0) mat.base_color.path = resolveFileReference(path, img.uri, allow_external);
        try {
          mat.transform = textureTransform(m.pbrMetallicRoughness.baseColorTexture.extensions);
        } catch (const InputError& e) {
          throw InputError(fileMessage(path, e.what()));
        }
      }
    }
    out.materials.push_back(std::move(mat));
  }
}

// The model, external files read only inside the input's folder (file_refs.h).
void loadModel(const std::string& path, const std::string& ext, bool allow_external, tinygltf::Model& model) {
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
}

struct Prim {
  int mesh, prim;
  Eigen::Matrix4d M;
};

// The primitives of the default scene with their world transforms (every mesh once without scenes).
std::vector<Prim> scenePrimitives(const tinygltf::Model& model, const std::string& path) {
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
  return prims;
}

// One primitive's triangles (with their corner UVs and vertex colours) appended to out.
void readPrimitive(const tinygltf::Model& model, const Prim& pr, const std::string& path, long max_faces, SourceMesh& out,
                   bool& any_uv, bool& any_color) {
  const auto& prim = model.meshes[pr.mesh].primitives[pr.prim];
  if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
      prim.mode != TINYGLTF_MODE_TRIANGLE_FAN && prim.mode != -1)
    return;  // points and lines carry no surface
  auto pos_it = prim.attributes.find("POSITION");
  if (pos_it == prim.attributes.end()) return;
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
  const int material = prim.material >= 0 && prim.material < int(model.materials.size()) ? prim.material : -1;
  out.face_material.resize(out.triangles.size(), material);
}

void readGltfFile(const std::string& path, const std::string& ext, SourceMesh& out, bool allow_external, long max_faces) {
  tinygltf::Model model;
  loadModel(path, ext, allow_external, model);
  bool any_uv = false, any_color = false;
  for (const Prim& pr : scenePrimitives(model, path)) readPrimitive(model, pr, path, max_faces, out, any_uv, any_color);
  if (any_uv) out.corner_uv.resize(out.triangles.size(), {Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0), Eigen::Vector2f(0, 0)});
  if (any_color) out.vertex_colors.resize(out.positions.size(), Eigen::Vector4f(1, 1, 1, 1));
  readMaterials(model, path, allow_external, out);
  if (std::all_of(out.face_material.begin(), out.face_material.end(), [](int m) { return m < 0; })) {
    out.face_material.clear();  // no primitive names a material
    out.materials.clear();
  }
}

}  // namespace

void readGltf(const std::string& path, const std::string& ext, SourceMesh& out, const ReadOptions& opt) {
  readGltfFile(path, ext, out, opt.allow_external_files, opt.max_faces);
}

}  // namespace readers
}  // namespace slitmap
