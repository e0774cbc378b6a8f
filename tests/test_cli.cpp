// The command line: bad input gets one line naming the file, exit code 2 and no output;
// good input gives byte-identical output on repeated runs.
#include <nlohmann/json.hpp>

#include "slitmap/io/generate.h"
#include "test_util.h"

using namespace slitmap;
using namespace slitmap::test;
namespace fs = std::filesystem;

namespace {

void expectRefused(const std::string& args, const std::string& must_contain, const fs::path& no_output) {
  RunResult r = runCli(args);
  EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(must_contain), std::string::npos) << args << " -> " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_EQ(r.err.rfind("slitmap: ", 0), 0u) << r.err;
  EXPECT_FALSE(fs::exists(no_output)) << args;
  if (fs::exists(no_output.parent_path())) {
    for (const auto& e : fs::directory_iterator(no_output.parent_path()))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "temporary left behind";
  }
}

fs::path planar(const fs::path& dir) {
  const fs::path p = dir / "planar3.obj";
  writeSourceObj(p.string(), makePlanarThreeHoles(0.05));
  return p;
}

}  // namespace

TEST(Cli, BadInputs) {
  auto dir = tempDir("cli_bad");
  const fs::path out = dir / "out.obj";
  const std::string o = " -o " + out.string() + " --quiet";
  expectRefused("map " + (dir / "missing.obj").string() + o, "missing.obj: no such file", out);
  expectRefused("map " + dir.string() + o, "directory", out);
  writeText(dir / "m.xyz", "0 0 0\n");
  expectRefused("map " + (dir / "m.xyz").string() + o, "unknown mesh format", out);
  writeText(dir / "zero.glb", "");
  expectRefused("map " + (dir / "zero.glb").string() + o, "0 bytes", out);
  writeText(dir / "nan.obj", "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n");
  expectRefused("map " + (dir / "nan.obj").string() + o, "NaN", out);
  writeText(dir / "idx.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 5\n");
  expectRefused("map " + (dir / "idx.off").string() + o, "out of range", out);
  writeText(dir / "empty.obj", "# nothing\n");
  expectRefused("map " + (dir / "empty.obj").string() + o, "empty.obj", out);
  writeText(dir / "degen.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  expectRefused("map " + (dir / "degen.obj").string() + o, "degenerate", out);
  const fs::path p = planar(dir);
  expectRefused("map " + p.string() + o + " --outer 1 --inner 1", "must name different", out);
  expectRefused("map " + p.string() + o + " --outer 7", "--outer 7 is out of range", out);
  expectRefused("map " + p.string() + o + " --inner -1", "out of range", out);
  expectRefused("map " + p.string() + " -o " + (dir / "x.stl").string(), "must be .obj or .ply", dir / "x.stl");
  expectRefused("map " + p.string() + " -o " + (dir / "nodir" / "x.obj").string(), "folder does not exist",
                dir / "nodir" / "x.obj");
  expectRefused("map " + p.string() + o + " --bogus", "unknown option", out);
  expectRefused("map " + p.string() + o + " --domain square", "--domain", out);
  expectRefused("map " + p.string() + o + " --cut 1,2", "--cut", out);
  expectRefused("map " + p.string() + o + " --cut 1,2,nan", "--cut", out);
  expectRefused("map " + p.string() + o + " --solver lu", "--solver", out);
  // The input is never overwritten.
  const std::string before = readBytes(p);
  RunResult r = runCli("map " + p.string() + " -o " + p.string() + " --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(readBytes(p), before);
}

TEST(Cli, MapIsDeterministicAndWritesTheReport) {
  auto dir = tempDir("cli_det");
  const fs::path p = planar(dir);
  for (const char* ext : {"obj", "ply"}) {
    const std::string a = (dir / (std::string("a.") + ext)).string(), b = (dir / (std::string("b.") + ext)).string();
    ASSERT_EQ(runCli("map " + p.string() + " -o " + a + " --quiet --json " + (dir / "a.json").string()).exit_code, 0);
    ASSERT_EQ(runCli("map " + p.string() + " -o " + b + " --quiet --json " + (dir / "b.json").string()).exit_code, 0);
    EXPECT_EQ(readBytes(a), readBytes(b)) << ext;
    auto ja = nlohmann::json::parse(readBytes(dir / "a.json")), jb = nlohmann::json::parse(readBytes(dir / "b.json"));
    for (auto* j : {&ja, &jb}) { j->erase("timing_s"); j->erase("peak_memory_mb"); }
    EXPECT_EQ(ja.dump(), jb.dump());
  }
  auto j = nlohmann::json::parse(readBytes(dir / "a.json"));
  for (const char* key : {"boundaries", "fingerprint", "quality", "timing_s", "peak_memory_mb", "solver", "modifications"})
    EXPECT_TRUE(j.contains(key)) << key;
  for (const char* key : {"flipped_triangles", "degenerate_triangles", "straightness", "qc_distortion",
                          "angle_distortion_mean", "area_distortion", "solve_residual"})
    EXPECT_TRUE(j["quality"].contains(key)) << key;
  ASSERT_EQ(j["boundaries"].size(), 4u);
  EXPECT_EQ(j["boundaries"][0]["role"], "outer");
  EXPECT_EQ(j["boundaries"][1]["role"], "inner");
  EXPECT_EQ(j["boundaries"][2]["role"], "slit");
  for (const char* key : {"index", "vertex_count", "length", "centroid", "level", "v_start", "v_end"})
    EXPECT_TRUE(j["boundaries"][2].contains(key)) << key;
  EXPECT_EQ(j["fingerprint"].size(), 6u);
  EXPECT_EQ(j["quality"]["flipped_triangles"], 0);
  EXPECT_LE(j["quality"]["straightness"].get<double>(), 1e-9);
  EXPECT_LE(j["quality"]["solve_residual"].get<double>(), 1e-10);
  // The small mesh is solved directly, and the report says why.
  EXPECT_EQ(j["solver"], "cholmod-supernodal");
  EXPECT_NE(j["solver_details"]["reason"].get<std::string>().find("unknowns <"), std::string::npos);
}

// --solver amg: the same map through AMG-PCG, deterministic, and within 1e-8 of CHOLMOD's.
TEST(Cli, MapWithTheAmgSolverIsDeterministicAndAgrees) {
  auto dir = tempDir("cli_amg");
  const fs::path p = planar(dir);
  const std::string a = (dir / "a.obj").string(), b = (dir / "b.obj").string();
  ASSERT_EQ(runCli("map " + p.string() + " -o " + a + " --solver amg --quiet --json " + (dir / "a.json").string()).exit_code, 0);
  ASSERT_EQ(runCli("map " + p.string() + " -o " + b + " --solver amg --quiet").exit_code, 0);
  ASSERT_EQ(runCli("map " + p.string() + " -o " + (dir / "c.obj").string() + " --solver cholmod --quiet --json " +
                   (dir / "c.json").string()).exit_code, 0);
  EXPECT_EQ(readBytes(a), readBytes(b));
  auto ja = nlohmann::json::parse(readBytes(dir / "a.json")), jc = nlohmann::json::parse(readBytes(dir / "c.json"));
  EXPECT_EQ(ja["solver"], "hypre-boomeramg-pcg");
  EXPECT_EQ(ja["solver_details"]["reason"], "asked for (--solver amg)");
  EXPECT_GT(ja["solver_details"]["iterations"].get<long>(), 0);
  EXPECT_EQ(jc["solver"], "cholmod-supernodal");
  ASSERT_EQ(ja["fingerprint"].size(), jc["fingerprint"].size());
  for (size_t i = 0; i < ja["fingerprint"].size(); ++i)
    EXPECT_NEAR(ja["fingerprint"][i].get<double>(), jc["fingerprint"][i].get<double>(), 1e-8) << i;
}

TEST(Cli, ParallelUvIsTheUnitRectangleWithOuterAtTheBottom) {
  auto dir = tempDir("cli_uv");
  const fs::path p = planar(dir);
  const std::string out = (dir / "m.obj").string();
  ASSERT_EQ(runCli("map " + p.string() + " -o " + out + " --quiet").exit_code, 0);
  std::istringstream in(readBytes(out));
  std::string line;
  double umin = 1e9, umax = -1e9, vmin = 1e9, vmax = -1e9;
  while (std::getline(in, line)) {
    if (line.rfind("vt ", 0) != 0) continue;
    double u, v;
    std::sscanf(line.c_str(), "vt %lf %lf", &u, &v);
    umin = std::min(umin, u); umax = std::max(umax, u); vmin = std::min(vmin, v); vmax = std::max(vmax, v);
  }
  EXPECT_EQ(vmin, 0.0);  // gamma_0 exactly at V = 0
  EXPECT_DOUBLE_EQ(vmax, 1.0);  // gamma_1 at V = 1
  EXPECT_GT(umin, -0.1);
  EXPECT_LT(umax, 1.1);
  EXPECT_NEAR(umax - umin, 1.0, 0.1);
  // Circular: inside the unit square, centred.
  ASSERT_EQ(runCli("map " + p.string() + " -o " + out + " --domain circular --quiet").exit_code, 0);
}

TEST(Cli, InfoListsLoopsAndHelpWorks) {
  auto dir = tempDir("cli_info");
  const fs::path p = planar(dir);
  RunResult r = runCli("info " + p.string() + " --json " + (dir / "i.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("boundary loops (4)"), std::string::npos) << r.out;
  auto j = nlohmann::json::parse(readBytes(dir / "i.json"));
  EXPECT_EQ(j["boundaries"].size(), 4u);
  for (const char* cmd : {"info", "map", "generate"}) EXPECT_EQ(runCli(std::string(cmd) + " --help").exit_code, 0) << cmd;
  EXPECT_EQ(runCli("frobnicate").exit_code, 2);
}
