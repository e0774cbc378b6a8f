// The memory budget (--max-memory): work estimated not to fit is refused with one line and
// exit 2 before its big allocations, and nothing is written; a texture whose header claims
// more pixels than fit is refused before it is decoded.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <filesystem>

#include "slitmap/util/error.h"
#include "slitmap/image/image_io.h"
#include "slitmap/util/memory_budget.h"
#include "test_util.h"

using namespace slitmap;
using slitmap::test::readBytes;
using slitmap::test::runCli;
using slitmap::test::tempDir;
using slitmap::test::writeText;
namespace fs = std::filesystem;

namespace {

const std::string kSamples = std::string(SLITMAP_SOURCE_DIR) + "/samples/";

uint32_t crc32(const unsigned char* p, size_t n) {
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return ~c;
}

void putBigEndian(std::string& s, size_t at, uint32_t v) {
  for (int k = 0; k < 4; ++k) s[at + size_t(k)] = char((v >> (24 - 8 * k)) & 0xff);
}

// The sample albedo PNG with its IHDR claiming width x height (CRC fixed, so decoders accept
// the header and would allocate for it).
std::string pngClaiming(uint32_t width, uint32_t height) {
  std::string png = readBytes(kSamples + "face_shell_albedo.png");
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  putBigEndian(png, 16, width);
  putBigEndian(png, 20, height);
  putBigEndian(png, 29, crc32(reinterpret_cast<const unsigned char*>(png.data()) + 12, 17));
  return png;
}

int lines(const std::string& s) { return int(std::count(s.begin(), s.end(), '\n')); }

}  // namespace

TEST(MemoryBudget, CheckAgainstTheBudget) {
  setMemoryBudgetMiB(100);
  EXPECT_DOUBLE_EQ(memoryBudgetMiB(), 100);
  EXPECT_NO_THROW(checkMemory("a.obj", "the map", 50.0 * 1024 * 1024));
  try {
    checkMemory("a.obj", "the map", 200.0 * 1024 * 1024);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "a.obj: the map needs about 200 MB, over the memory budget of 100 MB (--max-memory)");
  }
  setMemoryBudgetMiB(0);  // the default: 80% of the physical memory
  ASSERT_GT(physicalMemoryBytes(), 0);
  EXPECT_NEAR(memoryBudgetMiB(), 0.8 * physicalMemoryBytes() / (1024.0 * 1024.0), 1.0);
  // The estimates grow with the work they bound.
  EXPECT_LT(estimateMapBytes(1e5), estimateMapBytes(1e6));
  EXPECT_LT(estimateMapBytes(1e6), estimateEvenLayoutBytes(1e6));
  EXPECT_LT(estimateAtlasImageBytes(1 << 20, 1), estimateAtlasImageBytes(1 << 20, 3));
}

TEST(MemoryBudget, CliRefusesBeforeWriting) {
  const auto dir = tempDir("budget");
  const std::string mesh = kSamples + "face_shell.obj";
  // Reading the 2.6 MB sample is estimated at ~100 MB: a 20 MB budget refuses it.
  auto r = runCli("map " + mesh + " -o " + (dir / "m.obj").string() + " --max-memory 20 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("face_shell.obj: reading this file needs about"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "m.obj"));
  // A 4096 atlas with three bakes needs ~900 MB of images: refused before the map is computed.
  r = runCli("atlas " + mesh + " -o " + (dir / "atlas").string() +
             " --size 4096 --bake color,normal,position --max-memory 300 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("a 4096 atlas needs about"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "atlas"));
  // The same within the budget works.
  r = runCli("atlas " + mesh + " -o " + (dir / "atlas") .string() + " --size 256 --max-memory 300 --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  // Bad values.
  for (const char* v : {"0", "-5", "lots"}) {
    r = runCli("map " + mesh + " -o " + (dir / "m.obj").string() + " --max-memory " + v + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << v;
    EXPECT_EQ(lines(r.err), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir / "m.obj"));
}

TEST(MemoryBudget, TextureBombRefusedBeforeDecoding) {
  setMemoryBudgetMiB(0);
  const std::string bomb = pngClaiming(60000, 60000);  // 86 GB as float RGB
  TextureRef ref;
  ref.bytes.assign(bomb.begin(), bomb.end());
  ref.mime = "image/png";
  const auto t0 = std::chrono::steady_clock::now();
  try {
    readColorTexture(ref, "bomb.glb");
    ADD_FAILURE() << "a 60000x60000 texture was decoded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("decoding this 60000x60000 image needs about"), std::string::npos)
        << e.what();
  }
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 1.0);

  // Through the CLI: an OBJ whose material names the bomb.
  const auto dir = tempDir("bomb");
  fs::copy_file(kSamples + "face_shell.obj", dir / "face_shell.obj");
  writeText(dir / "face_shell.mtl", "newmtl skin\nmap_Kd face_shell_albedo.png\n");
  writeText(dir / "face_shell_albedo.png", bomb);
  const auto r = runCli("atlas " + (dir / "face_shell.obj").string() + " -o " + (dir / "out").string() +
                        " --size 256 --quiet");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("60000x60000"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}
