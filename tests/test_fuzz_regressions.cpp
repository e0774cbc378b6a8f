// Every input the fuzz targets (tests/fuzz, tools/fuzz.sh) ever found stays a test: through
// the CLI's `info` each must exit 2 with one line naming the file, quickly (a bound on
// hangs: 1 s, ~50x the measured time), and never crash. Under the sanitizer build
// (tools/sanitize.sh) the same runs also catch the undefined behaviour they once triggered.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "slitmap/util/error.h"
#include "slitmap/image/image_io.h"
#include "test_util.h"

using namespace slitmap;
using slitmap::test::readBytes;
using slitmap::test::runCli;
using slitmap::test::tempDir;
using slitmap::test::writeText;
namespace fs = std::filesystem;

namespace {
const fs::path kRegressions = fs::path(SLITMAP_SOURCE_DIR) / "tests/fuzz/regressions";
}

TEST(FuzzRegressions, MeshInputsExitTwoWithOneLine) {
  const auto dir = tempDir("fuzz_regressions");
  int cases = 0;
  for (const char* target : {"obj", "ply", "off", "stl", "gltf", "glb", "info"}) {
    if (!fs::is_directory(kRegressions / target)) continue;
    for (const auto& entry : fs::directory_iterator(kRegressions / target)) {
      std::string bytes = readBytes(entry.path());
      std::string ext = target;
      if (ext == "info") {  // fuzz_info: the first byte picks the format
        static const char* kExt[] = {"obj", "ply", "off", "stl", "gltf", "glb"};
        ASSERT_FALSE(bytes.empty());
        ext = kExt[static_cast<unsigned char>(bytes[0]) % 6];
        bytes.erase(0, 1);
      }
      const fs::path input = dir / ("in." + ext);
      writeText(input, bytes);
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = runCli("info " + input.string() + " --quiet");
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const std::string name = entry.path().filename().string();
      EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << name << ": " << r.err;
      EXPECT_NE(r.err.find(input.string() + ": "), std::string::npos) << name << ": " << r.err;
      EXPECT_LT(s, 1.0) << name;
      ++cases;
    }
  }
  EXPECT_GE(cases, 5);
}

TEST(FuzzRegressions, TextureBytesAreInputErrors) {
  int cases = 0;
  for (const auto& entry : fs::directory_iterator(kRegressions / "texture")) {
    const std::string bytes = readBytes(entry.path());
    TextureRef ref;
    ref.bytes.assign(bytes.begin(), bytes.end());
    ref.mime = "image/png";
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_THROW(readColorTexture(ref, "fuzz.glb"), InputError) << entry.path();
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0) << entry.path();
    ++cases;
  }
  EXPECT_GE(cases, 1);
}
