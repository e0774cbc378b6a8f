// Shared helpers for the tests: temporary folders, running the CLI, file contents.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>
#include <unistd.h>

namespace slitmap::test {

inline std::filesystem::path tempDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string tag = name;
  if (info) tag += std::string("_") + info->test_suite_name() + "_" + info->name();
  for (auto& c : tag)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  auto dir = std::filesystem::temp_directory_path() / ("slitmap_test_" + std::to_string(getpid()) + "_" + tag);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void writeText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

inline std::string readBytes(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs the slitmap CLI with the given argument string (shell syntax).
inline RunResult runCli(const std::string& args) {
  const auto dir = std::filesystem::temp_directory_path();
  const std::string base = (dir / ("slitmap_cli_" + std::to_string(getpid()))).string();
  const std::string cmd = std::string(SLITMAP_CLI) + " " + args + " >" + base + ".out 2>" + base + ".err";
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.out = readBytes(base + ".out");
  r.err = readBytes(base + ".err");
  return r;
}

inline std::string corpus(const std::string& file) { return std::string(SLITMAP_CORPUS_DIR) + "/" + file; }
inline bool haveCorpus() { return std::filesystem::exists(SLITMAP_CORPUS_DIR "/MANIFEST.md"); }

}  // namespace slitmap::test
