// Stage timing and progress lines. Every long step of the pipeline runs inside a Stage; its
// wall time lands in the report's "timing_s" and, unless quiet, a line
// "slitmap: <stage> ... 0.123 s" goes to stderr.
#pragma once
#include <chrono>
#include <map>
#include <string>
#include <vector>

namespace slitmap {

class Progress {
 public:
  explicit Progress(bool quiet = true) : quiet_(quiet), start_(Clock::now()) {}
  void begin(const std::string& stage);
  void end();  // ends the current stage
  void note(const std::string& message) const;  // a free-form progress line
  // Stage name -> seconds, in the order stages ran (repeated stages add up).
  const std::vector<std::pair<std::string, double>>& timings() const { return timings_; }
  double elapsed() const;
  bool quiet() const { return quiet_; }

 private:
  using Clock = std::chrono::steady_clock;
  bool quiet_;
  Clock::time_point start_;
  std::string current_;
  Clock::time_point stage_start_;
  std::vector<std::pair<std::string, double>> timings_;
};

// RAII stage.
class ScopedStage {
 public:
  ScopedStage(Progress& p, const std::string& stage) : p_(p) { p_.begin(stage); }
  ~ScopedStage() { p_.end(); }
  ScopedStage(const ScopedStage&) = delete;
  ScopedStage& operator=(const ScopedStage&) = delete;

 private:
  Progress& p_;
};

// Peak resident memory of this process so far, in MiB (from /proc/self/status VmHWM).
double peakMemoryMiB();

}  // namespace slitmap
