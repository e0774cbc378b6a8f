// Atomic output under signals: a process killed (SIGTERM, SIGINT, SIGHUP) while writing leaves
// neither the destination nor the temporary behind; a signal ignored at start (nohup) stays
// ignored and the write completes. Each case runs in a forked child that signals itself
// from inside the write, so the kill lands at an exact point.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "slitmap/util/atomic_file.h"
#include "test_util.h"

using namespace slitmap;
namespace fs = std::filesystem;

namespace {
int childWritesAndSignals(const fs::path& out, int sig, bool ignore_first) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (ignore_first) std::signal(sig, SIG_IGN);
    writeAtomically(out.string(), [&](const std::string& tmp) {
      std::ofstream(tmp) << "half of a file";
      raise(sig);
      std::ofstream(tmp, std::ios::app) << " and the rest";
    });
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return status;
}
}  // namespace

TEST(AtomicFile, KilledWhileWritingLeavesNothing) {
  for (int sig : {SIGTERM, SIGINT, SIGHUP}) {
    const auto dir = slitmap::test::tempDir("atomic_signal_" + std::to_string(sig));
    const int status = childWritesAndSignals(dir / "out.obj", sig, false);
    ASSERT_TRUE(WIFSIGNALED(status)) << sig;  // died of the signal (re-raised after the clean-up)
    EXPECT_EQ(WTERMSIG(status), sig);
    EXPECT_TRUE(fs::is_empty(dir)) << sig << ": " << (fs::is_empty(dir) ? "" : fs::directory_iterator(dir)->path().string());
  }
}

TEST(AtomicFile, IgnoredSignalStaysIgnored) {
  const auto dir = slitmap::test::tempDir("atomic_nohup");
  const int status = childWritesAndSignals(dir / "out.obj", SIGHUP, true);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(dir / "out.obj");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "half of a file and the rest");
}
