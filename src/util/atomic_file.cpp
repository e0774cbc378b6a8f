#include "slitmap/util/atomic_file.h"

#include <atomic>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>
#include <unistd.h>

#include "slitmap/util/error.h"

namespace fs = std::filesystem;

namespace slitmap {
namespace {

std::mutex g_mutex;
std::set<std::string>& protectedPaths() {
  static std::set<std::string> paths;
  return paths;
}

std::string canonicalOrAbsolute(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
  return ec ? fs::absolute(path).lexically_normal().string() : p.string();
}

// Temporaries being written, removed by SIGINT/SIGTERM/SIGHUP before the process dies (an
// interrupted run leaves no temporary; its destinations are untouched or complete). The
// handler only uses async-signal-safe calls (unlink, sigaction, raise) on fixed storage;
// it chains to the handler that was installed before it (the executable and the image module
// each carry this code and may both have installed one).
constexpr int kSlots = 64;
char g_tmp[kSlots][4096];
std::atomic<bool> g_claimed[kSlots], g_ready[kSlots];  // slot taken; its path complete
struct sigaction g_previous[3];
constexpr int kSignals[3] = {SIGINT, SIGTERM, SIGHUP};

void removeTemporaries(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_ready[i].load()) unlink(g_tmp[i]);
  for (int k = 0; k < 3; ++k)
    if (kSignals[k] == sig) sigaction(sig, &g_previous[k], nullptr);
  raise(sig);
}

void installHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = removeTemporaries;
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < 3; ++k) {
      sigaction(kSignals[k], &sa, &g_previous[k]);
      if (g_previous[k].sa_handler == SIG_IGN) sigaction(kSignals[k], &g_previous[k], nullptr);  // nohup: stay ignored
    }
  });
}

// Registers tmp for removal on a signal; returns its slot (-1 if every slot is taken).
int registerTemporary(const std::string& tmp) {
  installHandlers();
  if (tmp.size() >= sizeof g_tmp[0]) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_claimed[i].compare_exchange_strong(expected, true)) {
      std::memcpy(g_tmp[i], tmp.c_str(), tmp.size() + 1);
      g_ready[i].store(true);
      return i;
    }
  }
  return -1;
}

}  // namespace

void protectInputPath(const std::string& path) {
  std::lock_guard<std::mutex> lock(g_mutex);
  protectedPaths().insert(canonicalOrAbsolute(path));
}

void checkOutputPath(const std::string& path) {
  const std::string canon = canonicalOrAbsolute(path);
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    if (protectedPaths().count(canon))
      throw InputError(fileMessage(path, "refusing to overwrite an input file"));
  }
  std::error_code ec;
  if (fs::is_directory(path, ec))
    throw InputError(fileMessage(path, "output path is a directory"));
  fs::path dir = fs::absolute(path).parent_path();
  if (!fs::is_directory(dir, ec))
    throw InputError(fileMessage(path, "output folder does not exist"));
  if (access(dir.c_str(), W_OK) != 0)
    throw InputError(fileMessage(path, "output folder is not writable"));
}

void writeAtomically(const std::string& path,
                     const std::function<void(const std::string&)>& write) {
  checkOutputPath(path);
  fs::path target = fs::absolute(path);
  fs::path tmp = target.parent_path() /
                 ("." + target.filename().string() + ".tmp" + std::to_string(getpid()));
  const int slot = registerTemporary(tmp.string());
  auto release = [&] {
    if (slot >= 0) g_ready[slot].store(false), g_claimed[slot].store(false);
  };
  try {
    write(tmp.string());
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) throw InputError(fileMessage(path, "cannot write output: " + ec.message()));
    release();
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    release();
    throw;
  }
}

}  // namespace slitmap
