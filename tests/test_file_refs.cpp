// Confined file references (file_refs.h): glTF image and buffer URIs, OBJ mtllib and MTL
// map_Kd resolve only inside the input's folder; relative-inside, "..", absolute, symbolic
// link and file: cases for both formats, the opt-in, and the CLI's exit code and message.
#include <gtest/gtest.h>

#include <filesystem>

#include "slitmap/util/error.h"
#include "slitmap/io/file_refs.h"
#include "slitmap/io/mesh_io.h"
#include "test_util.h"

using namespace slitmap;
using slitmap::test::tempDir;
using slitmap::test::writeText;
namespace fs = std::filesystem;

namespace {

// One triangle with UVs in an embedded buffer (or buffer_uri), its base colour image_uri.
std::string gltf(const std::string& image_uri, const std::string& buffer_uri = "") {
  const std::string data =
      "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAAAAAAAAAAAAIA/"
      "AAAAAAAAAAAAAIA/AAABAAIAAAA=";
  return R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":68,"uri":")" + (buffer_uri.empty() ? data : buffer_uri) +
         R"("}],"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":24},)"
         R"({"buffer":0,"byteOffset":60,"byteLength":6}],"accessors":[{"bufferView":0,"componentType":5126,"count":3,)"
         R"("type":"VEC3","min":[0,0,0],"max":[1,1,0]},{"bufferView":1,"componentType":5126,"count":3,"type":"VEC2"},)"
         R"({"bufferView":2,"componentType":5123,"count":3,"type":"SCALAR"}],"images":[{"uri":")" + image_uri +
         R"("}],"textures":[{"source":0}],"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},"indices":2,"material":0}]}],)"
         R"("nodes":[{"mesh":0}],"scenes":[{"nodes":[0]}],"scene":0})";
}

const char* kTriangleObj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl mat\nf 1/1 2/2 3/3\n";

// up/secret.png outside, up/sub/ the input's folder with tex/a.png inside it
struct Tree {
  fs::path root, sub;
  Tree() {
    root = tempDir("file_refs");
    sub = root / "up" / "sub";
    fs::create_directories(sub / "tex");
    writeText(root / "up" / "secret.png", "not an image, must never be read");
    writeText(sub / "tex" / "a.png", "inside");
    writeText(root / "up" / "x.bin", std::string(68, '\0'));
  }
};

std::string refused(const std::string& path, const ReadOptions& opt = {}) {
  try {
    readMesh(path, opt);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(FileRefs, ResolveRules) {
  Tree t;
  const std::string in = (t.sub / "m.gltf").string();
  EXPECT_EQ(resolveFileReference(in, "tex/a.png", false), (t.sub / "tex" / "a.png").string());
  EXPECT_EQ(resolveFileReference(in, "tex/../tex/a.png", false), (t.sub / "tex" / "a.png").string());
  EXPECT_EQ(resolveFileReference(in, "missing.png", false), (t.sub / "missing.png").string());  // inside: the reader reports it
  for (const char* bad : {"../secret.png", "tex/../../secret.png", "/etc/passwd", "file:///etc/passwd", "file:../secret.png"})
    EXPECT_THROW(resolveFileReference(in, bad, false), InputError) << bad;
  EXPECT_EQ(resolveFileReference(in, "/etc/passwd", true), "/etc/passwd");
  EXPECT_EQ(resolveFileReference(in, "file:///etc/passwd", true), "/etc/passwd");
  fs::create_symlink("../secret.png", t.sub / "link.png");
  fs::create_directory_symlink("..", t.sub / "parent");
  EXPECT_THROW(resolveFileReference(in, "link.png", false), InputError);
  EXPECT_THROW(resolveFileReference(in, "parent/secret.png", false), InputError);
  EXPECT_TRUE(insideFolder(t.sub.string(), (t.sub / "tex" / "a.png").string()));
  // an input folder reached through a symbolic link (as ../shared may be) is the user's choice
  fs::create_directory_symlink(t.sub, t.root / "alias");
  const std::string via = (t.root / "alias" / "m.gltf").string();
  EXPECT_EQ(resolveFileReference(via, "tex/a.png", false), (t.root / "alias" / "tex" / "a.png").string());
  EXPECT_EQ(resolveFileReference(via, "m.gltf", false), (t.root / "alias" / "m.gltf").string());
  EXPECT_THROW(resolveFileReference(via, "link.png", false), InputError);  // still: the link inside points out
  EXPECT_THROW(resolveFileReference(via, "../secret.png", false), InputError);
  EXPECT_FALSE(insideFolder(t.sub.string(), (t.sub / "parent" / "secret.png").string()));
}

TEST(FileRefs, GltfImagesAndBuffersStayInTheFolder) {
  Tree t;
  fs::create_symlink("../secret.png", t.sub / "link.png");
  struct Case {
    const char* name;
    std::string image, buffer, expect;
  };
  const std::string abs = (t.root / "up" / "secret.png").string();
  for (const Case& c : {Case{"dotdot", "../secret.png", "", "leaves the folder"}, Case{"pct", "..%2Fsecret.png", "", "leaves the folder"},
                        Case{"abs", abs, "", "absolute path"}, Case{"passwd", "/etc/passwd", "", "absolute path"},
                        Case{"fileuri", "file://" + abs, "", "file: URI"}, Case{"link", "link.png", "", "symbolic link"},
                        Case{"buffer", "tex/a.png", "../x.bin", "leaves the folder"}}) {
    const fs::path p = t.sub / (std::string(c.name) + ".gltf");
    writeText(p, gltf(c.image, c.buffer));
    const std::string msg = refused(p.string());
    EXPECT_NE(msg.find(p.string()), std::string::npos) << c.name << ": " << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << c.name;
  }
  // inside the folder: read, and the image's bytes are the file's
  writeText(t.sub / "ok.gltf", gltf("tex/a.png"));
  const SourceMesh m = readMesh((t.sub / "ok.gltf").string());
  EXPECT_EQ(std::string(m.materials.at(0).base_color.bytes.begin(), m.materials.at(0).base_color.bytes.end()), "inside");
  // opted in: the external image is read
  const SourceMesh e = readMesh((t.sub / "dotdot.gltf").string(), ReadOptions{true});
  EXPECT_EQ(std::string(e.materials.at(0).base_color.bytes.begin(), e.materials.at(0).base_color.bytes.end()), "not an image, must never be read");
}

TEST(FileRefs, ObjMtllibAndMapKdStayInTheFolder) {
  Tree t;
  writeText(t.sub / "m.obj", kTriangleObj);
  writeText(t.sub / "m.mtl", "newmtl mat\nmap_Kd tex/a.png\n");
  EXPECT_EQ(readMesh((t.sub / "m.obj").string()).materials.at(0).base_color.path, (t.sub / "tex" / "a.png").string());
  for (const std::string& kd : {std::string("../secret.png"), (t.root / "up" / "secret.png").string(), std::string("file:../secret.png")}) {
    writeText(t.sub / "m.mtl", "newmtl mat\nmap_Kd " + kd + "\n");
    EXPECT_NE(refused((t.sub / "m.obj").string()).find("file reference '" + kd + "'"), std::string::npos) << kd;
    EXPECT_NO_THROW(readMesh((t.sub / "m.obj").string(), ReadOptions{true})) << kd;
  }
  writeText(t.sub / "evil.obj", std::string("mtllib ../evil.mtl\n") + (kTriangleObj + 13));
  writeText(t.root / "up" / "evil.mtl", "newmtl mat\nmap_Kd /etc/passwd\n");
  EXPECT_NE(refused((t.sub / "evil.obj").string()).find("'../evil.mtl' leaves the folder"), std::string::npos);
  fs::create_symlink("../secret.png", t.sub / "link.png");
  writeText(t.sub / "m.mtl", "newmtl mat\nmap_Kd link.png\n");
  EXPECT_NE(refused((t.sub / "m.obj").string()).find("symbolic link"), std::string::npos);
}

TEST(FileRefs, CliExitsTwoWithOneLineAndOptsIn) {
  Tree t;
  writeText(t.sub / "m.obj", kTriangleObj);
  writeText(t.sub / "m.mtl", "newmtl mat\nmap_Kd ../secret.png\n");
  const auto r = slitmap::test::runCli("info " + (t.sub / "m.obj").string() + " --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("file reference '../secret.png' leaves the folder"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // with the opt-in the reference is accepted (the one-triangle mesh then fails for its own reason)
  const auto o = slitmap::test::runCli("info " + (t.sub / "m.obj").string() + " --quiet --allow-external-files");
  EXPECT_EQ(o.err.find("file reference"), std::string::npos) << o.err;
}

// (glTF reading shares the helper above.) Accessor counts are checked against the bufferView
// without products that could overflow: a count of 2^61 is refused, not wrapped around.
TEST(GltfAccessors, HugeOrOverlongCountsAreRefused) {
  Tree t;
  std::string g = gltf("tex/a.png");
  const std::string from = R"("count":3,"type":"VEC3")";
  for (const char* count : {"2305843009213693952", "4"}) {
    std::string h = g;
    h.replace(h.find(from), from.size(), std::string(R"("count":)") + count + R"(,"type":"VEC3")");
    writeText(t.sub / "huge.gltf", h);
    EXPECT_NE(refused((t.sub / "huge.gltf").string()).find("reaches past the end"), std::string::npos) << count;
  }
}
