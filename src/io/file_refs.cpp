#include "slitmap/io/file_refs.h"

#include <filesystem>

#include "slitmap/util/error.h"

namespace slitmap {

namespace fs = std::filesystem;

namespace {
bool isPrefix(const fs::path& folder, const fs::path& p) {
  auto f = folder.begin(), q = p.begin();
  for (; f != folder.end(); ++f, ++q) {
    if (f->empty()) continue;  // a trailing separator
    if (q == p.end() || *f != *q) return false;
  }
  return true;
}
}  // namespace

bool insideFolder(const std::string& folder, const std::string& path) {
  // Lexically against the folder as named (which may itself be reached through symbolic
  // links: the user's choice), then, links resolved, against the folder's real location.
  std::error_code ec;
  const fs::path base = fs::absolute(folder.empty() ? "." : folder, ec).lexically_normal();
  if (ec) return false;
  const fs::path lexical = fs::absolute(path, ec).lexically_normal();
  if (ec || !isPrefix(base, lexical)) return false;
  const fs::path base_real = fs::weakly_canonical(base, ec);
  if (ec) return false;
  const fs::path real = fs::weakly_canonical(lexical, ec);
  return !ec && isPrefix(base_real, real);
}

std::string resolveFileReference(const std::string& input_file, const std::string& ref, bool allow_external) {
  const fs::path folder = fs::path(input_file).parent_path();
  auto refuse = [&](const std::string& why) -> std::string {
    throw InputError(fileMessage(input_file, "file reference '" + ref + "' " + why +
                                                 " (references resolve only inside the input's folder; "
                                                 "--allow-external-files reads it)"));
  };
  if (ref.empty()) throw InputError(fileMessage(input_file, "empty file reference"));
  if (ref.find('\0') != std::string::npos) throw InputError(fileMessage(input_file, "file reference contains a NUL byte"));
  std::string r = ref;
  if (r.rfind("file:", 0) == 0) {
    if (!allow_external) return refuse("is a file: URI");
    r = r.substr(r.rfind("file://", 0) == 0 ? 7 : 5);
  }
  const fs::path p(r);
  if (p.is_absolute()) {
    if (!allow_external) return refuse("is an absolute path");
    return p.lexically_normal().string();
  }
  const fs::path joined = (folder / p).lexically_normal();
  if (allow_external) return joined.string();
  const fs::path rel = p.lexically_normal();
  if (!rel.empty() && *rel.begin() == "..") return refuse("leaves the folder through '..'");
  if (!insideFolder(folder.string(), joined.string())) return refuse("leads out of the folder through a symbolic link");
  return joined.string();
}

}  // namespace slitmap
