// A small flag parser for the subcommands: positional arguments, `--flag VALUE`, `-o VALUE`,
// boolean flags, and repeated flags. Unknown flags and missing values are InputErrors.
#pragma once

#include <Eigen/Core>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace slitmap::cli {

class Args {
 public:
  // value_flags take a value; bool_flags do not.
  Args(const std::string& command, const std::vector<std::string>& argv, const std::set<std::string>& value_flags,
       const std::set<std::string>& bool_flags);
  bool has(const std::string& flag) const;
  std::string get(const std::string& flag, const std::string& fallback = "") const;
  std::vector<std::string> all(const std::string& flag) const;
  int getInt(const std::string& flag, int fallback) const;
  long getLong(const std::string& flag, long fallback) const;
  double getDouble(const std::string& flag, double fallback) const;
  const std::vector<std::string>& positional() const { return positional_; }
  bool help() const { return has("--help"); }

 private:
  std::string command_;
  std::multimap<std::string, std::string> values_;
  std::vector<std::string> positional_;
};

// Parses "X,Y,Z" (the --puncture flag); throws InputError naming the flag.
Eigen::Vector3d parsePoint(const std::string& flag, const std::string& text);

// The limits every command that reads a mesh takes (shared by the executable and the image
// module): --max-memory MB sets the process-wide budget (memory_budget.h); --max-faces N
// returns N, or 0 when absent. Values below 1 are InputErrors.
void applyMemoryBudget(const Args& a);
long maxFacesFlag(const Args& a);

}  // namespace slitmap::cli
