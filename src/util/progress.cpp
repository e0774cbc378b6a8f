#include "slitmap/util/progress.h"

#include <cstdio>
#include <fstream>
#include <sstream>

namespace slitmap {

void Progress::begin(const std::string& stage) {
  if (!current_.empty()) end();
  current_ = stage;
  stage_start_ = Clock::now();
}

void Progress::end() {
  if (current_.empty()) return;
  const double s = std::chrono::duration<double>(Clock::now() - stage_start_).count();
  bool found = false;
  for (auto& t : timings_)
    if (t.first == current_) { t.second += s; found = true; }
  if (!found) timings_.emplace_back(current_, s);
  if (!quiet_) std::fprintf(stderr, "slitmap: %-14s %8.3f s  (total %.3f s)\n", current_.c_str(), s, elapsed());
  current_.clear();
}

void Progress::note(const std::string& message) const {
  if (!quiet_) std::fprintf(stderr, "slitmap: %s\n", message.c_str());
}

double Progress::elapsed() const {
  return std::chrono::duration<double>(Clock::now() - start_).count();
}

double peakMemoryMiB() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream ss(line.substr(6));
      double kb = 0;
      ss >> kb;
      return kb / 1024.0;
    }
  }
  return 0.0;
}

}  // namespace slitmap
