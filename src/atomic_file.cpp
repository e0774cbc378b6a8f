#include "slitmap/atomic_file.h"

#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>
#include <unistd.h>

#include "slitmap/error.h"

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
  try {
    write(tmp.string());
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) throw InputError(fileMessage(path, "cannot write output: " + ec.message()));
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace slitmap
