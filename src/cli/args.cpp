#include "args.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "slitmap/util/error.h"
#include "slitmap/util/memory_budget.h"

namespace slitmap::cli {

Args::Args(const std::string& command, const std::vector<std::string>& argv, const std::set<std::string>& value_flags,
           const std::set<std::string>& bool_flags)
    : command_(command) {
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& a = argv[i];
    if (a == "--help" || a == "-h") { values_.emplace("--help", ""); continue; }
    if (a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'))) {
      std::string flag = a, value;
      const auto eq = a.find('=');
      const bool inline_value = eq != std::string::npos && a.rfind("--", 0) == 0;
      if (inline_value) { flag = a.substr(0, eq); value = a.substr(eq + 1); }
      if (bool_flags.count(flag)) {
        if (inline_value) throw InputError(command_ + ": " + flag + " takes no value");
        values_.emplace(flag, "");
      } else if (value_flags.count(flag)) {
        if (!inline_value) {
          if (i + 1 >= argv.size()) throw InputError(command_ + ": " + flag + " needs a value");
          value = argv[++i];
        }
        values_.emplace(flag, value);
      } else {
        throw InputError(command_ + ": unknown option '" + flag + "' (see slitmap " + command_ + " --help)");
      }
    } else {
      positional_.push_back(a);
    }
  }
}

bool Args::has(const std::string& flag) const { return values_.count(flag) > 0; }

std::string Args::get(const std::string& flag, const std::string& fallback) const {
  auto range = values_.equal_range(flag);
  if (range.first == range.second) return fallback;
  auto last = range.second;
  --last;
  return last->second;
}

std::vector<std::string> Args::all(const std::string& flag) const {
  std::vector<std::string> out;
  auto range = values_.equal_range(flag);
  for (auto it = range.first; it != range.second; ++it) out.push_back(it->second);
  return out;
}

long Args::getLong(const std::string& flag, long fallback) const {
  if (!has(flag)) return fallback;
  const std::string s = get(flag);
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0' || errno == ERANGE)
    throw InputError(command_ + ": " + flag + " expects an integer, got '" + s + "'");
  return v;
}

int Args::getInt(const std::string& flag, int fallback) const {
  const long v = getLong(flag, fallback);
  if (v < -2147483647L || v > 2147483647L) throw InputError(command_ + ": " + flag + " is out of range");
  return int(v);
}

double Args::getDouble(const std::string& flag, double fallback) const {
  if (!has(flag)) return fallback;
  const std::string s = get(flag);
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (s.empty() || *end != '\0' || !std::isfinite(v))
    throw InputError(command_ + ": " + flag + " expects a number, got '" + s + "'");
  return v;
}

Eigen::Vector3d parsePoint(const std::string& flag, const std::string& s) {
  std::istringstream ss(s);
  double x, y, z;
  char c1, c2;
  if (!(ss >> x >> c1 >> y >> c2 >> z) || c1 != ',' || c2 != ',' || !ss.eof() || !std::isfinite(x + y + z))
    throw InputError(flag + " expects X,Y,Z, got '" + s + "'");
  return {x, y, z};
}

void applyMemoryBudget(const Args& a) {
  if (!a.has("--max-memory")) return;
  const double mb = a.getDouble("--max-memory", 0.0);
  if (!(mb >= 1)) throw InputError("--max-memory must be >= 1 (MB)");
  setMemoryBudgetMiB(mb);
}

long maxFacesFlag(const Args& a) {
  if (!a.has("--max-faces")) return 0;
  const long n = a.getInt("--max-faces", 0);
  if (n < 1) throw InputError("--max-faces must be >= 1");
  return n;
}

}  // namespace slitmap::cli
