#include "slitmap/gltf/gltf_export.h"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"

namespace fs = std::filesystem;

namespace slitmap {

namespace {

// Appends bytes to the buffer at a 4-byte aligned offset and returns the bufferView index.
int addView(tinygltf::Model& m, const void* data, size_t n, int target) {
  auto& buf = m.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView v;
  v.buffer = 0;
  v.byteOffset = buf.size();
  v.byteLength = n;
  if (target) v.target = target;
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + n);
  m.bufferViews.push_back(v);
  return int(m.bufferViews.size()) - 1;
}

int addAccessor(tinygltf::Model& m, int view, int comp, int type, size_t count, std::vector<double> mn = {},
                std::vector<double> mx = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = comp;
  a.type = type;
  a.count = count;
  a.minValues = std::move(mn);
  a.maxValues = std::move(mx);
  m.accessors.push_back(a);
  return int(m.accessors.size()) - 1;
}

int addImage(tinygltf::Model& m, const std::vector<unsigned char>& png, const std::string& name, bool embed) {
  tinygltf::Image img;
  img.name = name;
  img.mimeType = "image/png";
  if (embed) img.bufferView = addView(m, png.data(), png.size(), 0);
  else img.uri = name + ".png";
  m.images.push_back(img);
  tinygltf::Texture t;
  t.source = int(m.images.size()) - 1;
  t.sampler = 0;
  m.textures.push_back(t);
  return int(m.textures.size()) - 1;
}

}  // namespace

GltfStats writeGltf(const std::string& path, const GltfInput& in) {
  const std::string ext = fileExtension(path);
  if (ext != "glb" && ext != "gltf") throw InputError(fileMessage(path, "output must be .glb or .gltf"));
  checkOutputPath(path);
  const TriMesh& M = *in.mesh;
  const bool binary = ext == "glb";

  // One glTF vertex per distinct (vertex, uv) pair: seams and slit sides are duplicated.
  std::vector<float> pos, nrm, tan, tex;
  std::vector<uint32_t> idx;
  std::map<std::pair<int, std::pair<double, double>>, uint32_t> key_to_index;
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = Eigen::Vector3f::Constant(-1e30f);
  for (auto f : M.faces())
    for (auto h : M.fh_range(f)) {
      const int v = M.to_vertex_handle(h).idx();
      const Eigen::Vector2d t = (*in.uv)[size_t(h.idx())];
      auto key = std::make_pair(v, std::make_pair(t.x(), t.y()));
      auto it = key_to_index.find(key);
      if (it == key_to_index.end()) {
        const uint32_t id = uint32_t(pos.size() / 3);
        it = key_to_index.emplace(key, id).first;
        const auto& p = M.point(VertexHandle(v));
        const Eigen::Vector3f pf{static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
        lo = lo.cwiseMin(pf);
        hi = hi.cwiseMax(pf);
        pos.insert(pos.end(), {pf.x(), pf.y(), pf.z()});
        const Eigen::Vector3f n = (*in.normals)[size_t(v)];
        nrm.insert(nrm.end(), {n.x(), n.y(), n.z()});
        if (in.tangents) {
          const Eigen::Vector3f tg = (*in.tangents)[size_t(v)];
          // Bitangent along +V of the atlas = +Y of the normal map; w = its handedness.
          tan.insert(tan.end(), {tg.x(), tg.y(), tg.z(), 1.0f});
        }
        tex.insert(tex.end(), {float(t.x()), float(1.0 - t.y())});  // the UV origin flip
      }
      idx.push_back(it->second);
    }
  GltfStats st;
  st.vertices = pos.size() / 3;
  st.triangles = idx.size() / 3;
  st.index32 = st.vertices > 65535;

  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = std::string("slitmap ") + SLITMAP_VERSION;
  m.buffers.resize(1);
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = addAccessor(m, addView(m, pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                            TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, st.vertices,
                                            {lo.x(), lo.y(), lo.z()}, {hi.x(), hi.y(), hi.z()});
  prim.attributes["NORMAL"] = addAccessor(m, addView(m, nrm.data(), nrm.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                          TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, st.vertices);
  if (!tan.empty())
    prim.attributes["TANGENT"] = addAccessor(m, addView(m, tan.data(), tan.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                             TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC4, st.vertices);
  prim.attributes["TEXCOORD_0"] = addAccessor(m, addView(m, tex.data(), tex.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                                              TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, st.vertices);
  if (st.index32) {
    prim.indices = addAccessor(m, addView(m, idx.data(), idx.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, idx.size());
  } else {
    std::vector<uint16_t> i16(idx.begin(), idx.end());
    prim.indices = addAccessor(m, addView(m, i16.data(), i16.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, idx.size());
  }
  tinygltf::Sampler s;
  s.wrapS = TINYGLTF_TEXTURE_WRAP_REPEAT;
  s.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  s.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  s.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  m.samplers.push_back(s);
  tinygltf::Material mat;
  mat.name = "slitmap_atlas";
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  if (!in.color_png.empty()) mat.pbrMetallicRoughness.baseColorTexture.index = addImage(m, in.color_png, "color", binary);
  if (!in.normal_png.empty() && !tan.empty()) mat.normalTexture.index = addImage(m, in.normal_png, "normal", binary);
  mat.doubleSided = false;
  m.materials.push_back(mat);
  prim.material = 0;
  tinygltf::Mesh mesh;
  mesh.name = in.name;
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.name = in.name;
  m.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  while (m.buffers[0].data.size() % 4) m.buffers[0].data.push_back(0);

  const fs::path target(path);
  const std::string stem = target.stem().string();
  if (!binary) {
    m.buffers[0].uri = stem + ".bin";
    for (auto& img : m.images) img.uri = stem + "_" + img.uri;
  }
  writeAtomically(path, [&](const std::string& tmp) {
    tinygltf::TinyGLTF gltf;
    if (binary) {
      if (!gltf.WriteGltfSceneToFile(&m, tmp, false, true, false, true))
        throw InputError(fileMessage(path, "cannot write glTF"));
    } else {
      // The PNGs beside the JSON (atomically each); tinygltf writes the .bin beside it.
      const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
      for (size_t i = 0; i < m.images.size(); ++i) {
        const auto& png = m.images[i].name == "color" ? in.color_png : in.normal_png;
        writeAtomically((dir / m.images[i].uri).string(), [&](const std::string& t2) {
          FILE* f = std::fopen(t2.c_str(), "wb");
          if (!f) throw InputError(fileMessage(path, "cannot write image"));
          std::fwrite(png.data(), 1, png.size(), f);
          std::fclose(f);
        });
      }
      if (!gltf.WriteGltfSceneToFile(&m, tmp, false, false, true, false))
        throw InputError(fileMessage(path, "cannot write glTF"));
    }
    st.bytes = size_t(fs::file_size(tmp));
  });
  return st;
}

}  // namespace slitmap
