// Shared by the libFuzzer targets: each input becomes a file in a private scratch folder
// (the readers take paths, and file references are resolved against the input's folder),
// and only slitmap::InputError counts as a correct answer. Anything else -- a crash, a
// sanitizer report, another exception, a hang (> -timeout) or memory beyond -rss_limit_mb
// -- is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "slitmap/util/memory_budget.h"

namespace slitmap::fuzz {

// The scratch folder, created once per process (in /dev/shm when there is one) and removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    namespace fs = std::filesystem;
    const fs::path base = fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    const fs::path d = base / ("slitmap_fuzz_" + std::to_string(getpid()));
    fs::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(scratch(), ec);
    });
    // Work estimated above 1 GB is refused as it would be under --max-memory 1024, well below
    // libFuzzer's 2 GB RSS limit: only unbudgeted allocations can reach that limit.
    setMemoryBudgetMiB(1024);
    return d;
  }();
  return dir;
}

// Writes bytes to scratch()/name and returns the path.
inline std::string put(const std::string& name, const uint8_t* data, size_t size) {
  const auto p = scratch() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return p.string();
}
inline std::string put(const std::string& name, const std::string& text) {
  return put(name, reinterpret_cast<const uint8_t*>(text.data()), text.size());
}

}  // namespace slitmap::fuzz
