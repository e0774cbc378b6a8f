// Mesh input: every format, every corpus quirk we rely on, every bad input.
#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstring>

#include "slitmap/util/error.h"
#include "slitmap/io/mesh_io.h"
#include "test_util.h"

using namespace slitmap;
using slitmap::test::tempDir;
using slitmap::test::writeText;

namespace {

const char* kQuadObj =
    "mtllib m.mtl\n"
    "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
    "usemtl mat\n"
    "f 1/1 2/2 3/3 4/4\n";

std::string expectInputError(const std::string& path) {
  try {
    readMesh(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError for " << path;
  return "";
}

}  // namespace

TEST(MeshIo, ObjWithUvAndMtlTexture) {
  auto dir = tempDir("obj");
  writeText(dir / "q.obj", kQuadObj);
  writeText(dir / "m.mtl", "newmtl mat\nKd 1 1 1\nmap_Kd tex.png\n");
  SourceMesh m = readMesh((dir / "q.obj").string());
  ASSERT_EQ(m.positions.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.polygons_triangulated, 1);
  ASSERT_EQ(m.corner_uv.size(), 2u);
  // Fan triangulation keeps each corner's UV: corner (vertex 2) has UV (1, 1).
  EXPECT_EQ(m.triangles[0][2], 2);
  EXPECT_FLOAT_EQ(m.corner_uv[0][2].x(), 1.f);
  EXPECT_FLOAT_EQ(m.corner_uv[0][2].y(), 1.f);
  EXPECT_EQ(m.materials.at(0).base_color.path, (dir / "tex.png").string());
}

TEST(MeshIo, ObjIndexFormsColoursAndErrors) {
  auto dir = tempDir("obj_forms");
  // Negative (relative) indices, v//vn and v/vt/vn forms, vertex colours, comments, CRLF.
  writeText(dir / "forms.obj",
            "# comment\r\nv 0 0 0 1 0 0\r\nv 1 0 0 0 1 0\r\nv 1 1 0 0 0 1\r\nv 0 1 0 1 1 1\r\n"
            "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
            "f -4//1 -3//1 -2//1\nf 1/1/1 3/3/1 4/1/1  # trailing comment\n");
  SourceMesh m = readMesh((dir / "forms.obj").string());
  ASSERT_EQ(m.positions.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[0], (std::array<int, 3>{0, 1, 2}));
  EXPECT_EQ(m.triangles[1], (std::array<int, 3>{0, 2, 3}));
  ASSERT_EQ(m.vertex_colors.size(), 4u);
  EXPECT_FLOAT_EQ(m.vertex_colors[1].y(), 1.f);
  ASSERT_EQ(m.corner_uv.size(), 2u);  // the first face has no vt: zero UVs
  EXPECT_FLOAT_EQ(m.corner_uv[1][1].x(), 1.f);
  EXPECT_FLOAT_EQ(m.corner_uv[0][1].x(), 0.f);
  // Full double precision (not rounded to float on the way in).
  writeText(dir / "precise.obj", "v 0.1000000000000000055511151231257827 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_EQ(readMesh((dir / "precise.obj").string()).positions[0].x(), 0.1);
  // Errors name the file and the line.
  writeText(dir / "badv.obj", "v 0 0 0\nv 1 zero 0\nv 0 1 0\nf 1 2 3\n");
  const std::string e1 = expectInputError((dir / "badv.obj").string());
  EXPECT_NE(e1.find("badv.obj: line 2"), std::string::npos) << e1;
  writeText(dir / "badvt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/5 3/1\n");
  EXPECT_NE(expectInputError((dir / "badvt.obj").string()).find("line 5"), std::string::npos);
  writeText(dir / "badf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n");
  EXPECT_NE(expectInputError((dir / "badf.obj").string()).find("malformed face index"), std::string::npos);
}

TEST(MeshIo, PlyAsciiWithColorsAndExtraElement) {
  auto dir = tempDir("ply");
  writeText(dir / "c.ply",
            "ply\nformat ascii 1.0\nelement camera 1\nproperty float view_px\nproperty float view_py\n"
            "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float confidence\n"
            "property uchar red\nproperty uchar green\nproperty uchar blue\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
            "1 2\n0 0 0 1 255 0 0\n1 0 0 1 0 255 0\n0 1 0 1 0 0 255\n3 0 1 2\n");
  SourceMesh m = readMesh((dir / "c.ply").string());
  ASSERT_EQ(m.positions.size(), 3u);
  ASSERT_EQ(m.triangles.size(), 1u);
  ASSERT_EQ(m.vertex_colors.size(), 3u);
  EXPECT_NEAR(m.vertex_colors[1][1], 1.0, 1e-6);
  EXPECT_NEAR(m.vertex_colors[1][0], 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(m.positions[1].x(), 1.0);
}

namespace {
std::string binaryPlyTristrips(bool truncate) {
  std::string h =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element tristrips 1\nproperty list int int vertex_indices\nend_header\n";
  const float v[12] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  std::string body(reinterpret_cast<const char*>(v), sizeof v);
  const int strip[5] = {4, 0, 1, 2, 3};
  body += std::string(reinterpret_cast<const char*>(strip), sizeof strip);
  if (truncate) body.resize(body.size() - 6);
  return h + body;
}
}  // namespace

TEST(MeshIo, PlyTristripsAreRead) {
  auto dir = tempDir("strip");
  writeText(dir / "s.ply", binaryPlyTristrips(false));
  SourceMesh m = readMesh((dir / "s.ply").string());
  ASSERT_EQ(m.triangles.size(), 2u);
  // Strip 0 1 2 3: triangles (0,1,2) and (2,1,3) - both counter-clockwise seen from +z.
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d n = (m.positions[size_t(t[1])] - m.positions[size_t(t[0])])
                                  .cross(m.positions[size_t(t[2])] - m.positions[size_t(t[0])]);
    EXPECT_GT(n.z(), 0);
  }
  // ASCII, with a restart (-1) between two strips: 0 1 2 | 1 3 2 -> (0,1,2) and (1,3,2).
  writeText(dir / "a.ply",
            "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
            "element tristrips 1\nproperty list uchar int vertex_indices\nend_header\n"
            "0 0 0\n1 0 0\n0 1 0\n1 1 0\n7 0 1 2 -1 1 3 2\n");
  m = readMesh((dir / "a.ply").string());
  ASSERT_EQ(m.triangles.size(), 2u);
  EXPECT_EQ(m.triangles[1], (std::array<int, 3>{1, 3, 2}));
}

TEST(MeshIo, OffAndStl) {
  auto dir = tempDir("offstl");
  writeText(dir / "a.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  SourceMesh off = readMesh((dir / "a.off").string());
  EXPECT_EQ(off.positions.size(), 4u);
  EXPECT_EQ(off.triangles.size(), 2u);
  writeText(dir / "a.stl",
            "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nendloop\nendfacet\n"
            "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n");
  SourceMesh stl = readMesh((dir / "a.stl").string());
  EXPECT_EQ(stl.triangles.size(), 2u);
}

namespace {
// A one-quad GLB with UVs and an embedded 1x1 PNG, written by tinygltf.
void writeQuadGlb(const std::string& path) {
  tinygltf::Model model;
  const float pos[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
  const uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
  tinygltf::Buffer buf;
  buf.data.resize(sizeof pos + sizeof uv + sizeof idx);
  std::memcpy(buf.data.data(), pos, sizeof pos);
  std::memcpy(buf.data.data() + sizeof pos, uv, sizeof uv);
  std::memcpy(buf.data.data() + sizeof pos + sizeof uv, idx, sizeof idx);
  model.buffers.push_back(buf);
  auto view = [&](size_t off, size_t len, int target) {
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = off;
    v.byteLength = len;
    v.target = target;
    model.bufferViews.push_back(v);
    return int(model.bufferViews.size()) - 1;
  };
  auto accessor = [&](int view_id, int comp, int type, size_t count) {
    tinygltf::Accessor a;
    a.bufferView = view_id;
    a.componentType = comp;
    a.type = type;
    a.count = count;
    if (type == TINYGLTF_TYPE_VEC3) { a.minValues = {0, 0, 0}; a.maxValues = {1, 1, 0}; }
    model.accessors.push_back(a);
    return int(model.accessors.size()) - 1;
  };
  const int ap = accessor(view(0, sizeof pos, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, 4);
  const int at = accessor(view(sizeof pos, sizeof uv, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, 4);
  const int ai = accessor(view(sizeof pos + sizeof uv, sizeof idx, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                          TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, TINYGLTF_TYPE_SCALAR, 6);
  tinygltf::Primitive prim;
  prim.attributes["POSITION"] = ap;
  prim.attributes["TEXCOORD_0"] = at;
  prim.indices = ai;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  node.translation = {0, 0, 5};
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  model.asset.version = "2.0";
  tinygltf::TinyGLTF gltf;
  ASSERT_TRUE(gltf.WriteGltfSceneToFile(&model, path, false, true, false, true));
}
}  // namespace

TEST(MeshIo, GlbWithNodeTransformAndUv) {
  auto dir = tempDir("glb");
  writeQuadGlb((dir / "q.glb").string());
  SourceMesh m = readMesh((dir / "q.glb").string());
  ASSERT_EQ(m.positions.size(), 4u);
  ASSERT_EQ(m.triangles.size(), 2u);
  ASSERT_EQ(m.corner_uv.size(), 2u);
  EXPECT_DOUBLE_EQ(m.positions[2].z(), 5.0);  // node translation applied
  EXPECT_FLOAT_EQ(m.corner_uv[0][2].x(), 1.f);
}

TEST(MeshIo, BadInputsGiveOneLineErrorsNamingTheFile) {
  auto dir = tempDir("bad");
  const std::string d = dir.string();
  EXPECT_NE(expectInputError(d + "/missing.obj").find("no such file"), std::string::npos);
  EXPECT_NE(expectInputError(d).find("directory"), std::string::npos);
  writeText(dir / "x.xyz", "1 2 3\n");
  EXPECT_NE(expectInputError(d + "/x.xyz").find("unknown mesh format"), std::string::npos);
  writeText(dir / "empty.ply", "");
  EXPECT_NE(expectInputError(d + "/empty.ply").find("0 bytes"), std::string::npos);
  writeText(dir / "trunc.ply", binaryPlyTristrips(true));
  EXPECT_NE(expectInputError(d + "/trunc.ply").find("truncated"), std::string::npos);
  writeQuadGlb(d + "/full.glb");
  std::string glb = slitmap::test::readBytes(dir / "full.glb");
  writeText(dir / "trunc.glb", glb.substr(0, glb.size() / 2));
  EXPECT_NE(expectInputError(d + "/trunc.glb").find("trunc.glb"), std::string::npos);
  writeText(dir / "nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  EXPECT_NE(expectInputError(d + "/nan.obj").find("NaN"), std::string::npos);
  writeText(dir / "inf.off", "OFF\n3 1 0\n0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_NE(expectInputError(d + "/inf.off").find("infinite"), std::string::npos);
  writeText(dir / "range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  EXPECT_NE(expectInputError(d + "/range.off").find("out of range"), std::string::npos);
  writeText(dir / "range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  EXPECT_NE(expectInputError(d + "/range.obj").find("range.obj"), std::string::npos);
  writeText(dir / "nofaces.obj", "v 0 0 0\nv 1 0 0\n");
  EXPECT_NE(expectInputError(d + "/nofaces.obj").find("no faces"), std::string::npos);
  writeText(dir / "garbage.glb", "this is not a glb file at all");
  EXPECT_NE(expectInputError(d + "/garbage.glb").find("garbage.glb"), std::string::npos);
  // Every message starts with the file name.
  EXPECT_EQ(expectInputError(d + "/nan.obj").rfind(d + "/nan.obj: ", 0), 0u);
}

// Inputs that crashed, hung or read uninitialized memory through OpenMesh's OFF and ASCII PLY
// readers (found by mutating files); slitmap's own readers give one line each at once.
TEST(MeshIo, MutatedOffAndAsciiPlyGiveOneLineErrors) {
  auto dir = tempDir("mutated");
  struct Case {
    const char* name;
    std::string bytes, expect;
  };
  const std::string plyHead = "ply\nformat ascii 1.0\n";
  for (const Case& c : {
           Case{"a.off", "OFF&[ 2", "not an OFF file"},
           Case{"b.off", "OFF\n4 2", "exceed what the file holds"},
           Case{"c.off", "OFF\n-3 2 0\n", "non-negative integers"},
           Case{"d.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "line 6: face references vertex index 7"},
           Case{"e.off", "OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", "line 4: NaN"},
           Case{"f.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n# a comment long enough to pass the size check\n", "file ends after 2 of 3 vertices"},
           Case{"g.ply",
                plyHead + "eleme\nnt vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 2\n"
                          "property list uchar int vertex_ind\xb9" "ces\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0 1 1 3 2\n3 0 2 3\n",
                "no vertices"},
           Case{"h.ply",
                plyHead + "element vertex\xe1 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\n"
                          "property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n3 0" +
                    std::string(1, '\0') + " 1 2\n",
                "line 14: not a number"},
           Case{"i.ply", plyHead + "element vertex 99999999999\nproperty float x\nend_header\n1\n", "exceeds what the file holds"},
           Case{"j.ply", plyHead + "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0\n",
                "truncated ASCII PLY"},
           Case{"k.ply", "ply\nformat ascii_ish 1.0\nend_header\n", "unknown format"},
       }) {
    writeText(dir / c.name, c.bytes);
    const std::string msg = expectInputError((dir / c.name).string());
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
    EXPECT_NE(msg.find(c.name), std::string::npos) << c.name << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << c.name;
  }
}

TEST(MeshIo, OffAndAsciiPlyKeepDoublePrecisionAndColours) {
  auto dir = tempDir("off_ply_double");
  writeText(dir / "c.off", "COFF\n# comment\n4 2 0\n0.1234567890123 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 10 20 30\n"
                           "4 0 1 2 3\n3 0 2 3\n");
  const SourceMesh m = readMesh((dir / "c.off").string());
  EXPECT_EQ(m.positions[0].x(), 0.1234567890123);  // exact: not through float
  ASSERT_EQ(m.vertex_colors.size(), 4u);
  EXPECT_FLOAT_EQ(m.vertex_colors[1].y(), 1.0f);
  EXPECT_EQ(m.triangles.size(), 3u);
  EXPECT_EQ(m.polygons_triangulated, 1);
  writeText(dir / "a.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\n"
                           "element face 1\nproperty list uchar int vertex_indices\nend_header\n0.1234567890123 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  const SourceMesh p = readMesh((dir / "a.ply").string());
  EXPECT_EQ(p.positions[0].x(), 0.1234567890123);
  EXPECT_EQ(p.triangles.size(), 1u);
}

TEST(MeshIo, StlBinaryAndAsciiAndTheirErrors) {
  auto dir = tempDir("stl");
  // binary: a header that starts with "solid" (common), two triangles of a unit square
  std::string bin(80, ' ');
  bin.replace(0, 5, "solid");
  const uint32_t n = 2;
  bin.append(reinterpret_cast<const char*>(&n), 4);
  const float tri[2][9] = {{0, 0, 0, 1, 0, 0, 1, 1, 0}, {0, 0, 0, 1, 1, 0, 0, 1, 0.1f}};
  for (const auto& t : tri) {
    const float normal[3] = {0, 0, 1};
    bin.append(reinterpret_cast<const char*>(normal), 12);
    bin.append(reinterpret_cast<const char*>(t), 36);
    bin.append(2, '\0');
  }
  writeText(dir / "b.stl", bin);
  const SourceMesh b = readMesh((dir / "b.stl").string());
  ASSERT_EQ(b.triangles.size(), 2u);
  EXPECT_EQ(b.positions[5].z(), double(0.1f));  // float32 as stored
  // a count that does not match the size, a facet cut short, a NaN: one line each
  std::string bad = bin.substr(0, 80);
  const uint32_t huge = 0x7fffffff;
  bad.append(reinterpret_cast<const char*>(&huge), 4);
  bad.append(100, '\0');
  writeText(dir / "bad.stl", bad);
  EXPECT_NE(expectInputError((dir / "bad.stl").string()).find("does not match its triangle count"), std::string::npos);
  writeText(dir / "cut.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n");
  EXPECT_NE(expectInputError((dir / "cut.stl").string()).find("line 5: vertex needs three numbers"), std::string::npos);
  writeText(dir / "nan.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 inf\nvertex 0 1 0\nendloop\nendfacet\n");
  EXPECT_NE(expectInputError((dir / "nan.stl").string()).find("line 5: NaN or infinite"), std::string::npos);
  writeText(dir / "open.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n");
  EXPECT_NE(expectInputError((dir / "open.stl").string()).find("no endloop"), std::string::npos);
  writeText(dir / "junk.stl", "not an stl");
  EXPECT_NE(expectInputError((dir / "junk.stl").string()).find("not an STL file"), std::string::npos);
}

TEST(MeshIo, MaxFacesRefusesLargerMeshes) {
  auto dir = tempDir("max_faces");
  writeText(dir / "a.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n");
  writeText(dir / "q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");  // one quad: two triangles
  ReadOptions opt;
  opt.max_faces = 1;
  for (const char* f : {"a.off", "q.obj"}) {
    try {
      readMesh((dir / f).string(), opt);
      ADD_FAILURE() << f;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("2 faces exceed --max-faces 1"), std::string::npos) << e.what();
    }
    opt.max_faces = 2;
    EXPECT_NO_THROW(readMesh((dir / f).string(), opt)) << f;
    opt.max_faces = 1;
  }
  const auto r = slitmap::test::runCli("info " + (dir / "a.off").string() + " --max-faces 1 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("exceed --max-faces 1"), std::string::npos) << r.err;
  EXPECT_EQ(slitmap::test::runCli("info " + (dir / "a.off").string() + " --max-faces 0 --quiet").exit_code, 2);
}
