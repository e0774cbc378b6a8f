#include "slitmap/util/memory_budget.h"

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>

#include "slitmap/util/error.h"

namespace slitmap {

namespace {
std::atomic<double> g_budget_mib{0.0};
constexpr double kMiB = 1024.0 * 1024.0;
constexpr double kFixed = 96 * kMiB;  // libraries, the process image, small buffers
}  // namespace

double physicalMemoryBytes() {
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? double(pages) * double(page) : 0.0;
}

void setMemoryBudgetMiB(double mib) { g_budget_mib = mib > 0 ? mib : 0.0; }

double memoryBudgetMiB() {
  const double set = g_budget_mib;
  if (set > 0) return set;
  const double phys = physicalMemoryBytes();
  return phys > 0 ? 0.8 * phys / kMiB : 1e12;
}

void checkMemory(const std::string& file, const std::string& what, double bytes) {
  const double budget = memoryBudgetMiB();
  const double need = bytes / kMiB;
  if (!(need <= budget)) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s needs about %.0f MB, over the memory budget of %.0f MB (--max-memory)",
                  what.c_str(), std::ceil(need), budget);
    throw InputError(fileMessage(file, buf));
  }
}

// Measured peaks (generated sheets, docs/reliability.md "Limits"): map 0.70-0.73 KB per face at 62k-1M
// faces, even-layout atlas 2.5 KB per face at 1M, the atlas images 18 bytes per texel with one bake and 44 with three at 4096-8192 (buffers, encoders).
// The factors below leave 30-40% headroom.
double estimateReadBytes(double file_bytes) { return kFixed + 2.0 * file_bytes; }
double estimateMapBytes(double faces) { return kFixed + 1000.0 * faces; }
double estimateEvenLayoutBytes(double faces) { return kFixed + 3500.0 * faces; }
double estimateAtlasImageBytes(double texels, int bakes) { return texels * (8.0 + 16.0 * bakes); }
double estimateDecodedImageBytes(double pixels, int channels) { return 2.0 * 4.0 * pixels * channels; }

}  // namespace slitmap
