// Benchmark helpers: run a measurement in a fresh child process (so peak memory and caches
// are per measurement) and read back its key/value results; medians.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace slitmap::bench {

using Results = std::map<std::string, double>;

inline Results measureInChild(const std::function<Results()>& measure) {
  int fd[2];
  if (pipe(fd) != 0) return {};
  const pid_t pid = fork();
  if (pid == 0) {
    close(fd[0]);
    std::ostringstream ss;
    ss.precision(17);
    for (const auto& [k, v] : measure()) ss << k << " " << v << "\n";
    const std::string s = ss.str();
    if (write(fd[1], s.data(), s.size()) < 0) _exit(1);
    _exit(0);
  }
  close(fd[1]);
  std::string text;
  char buf[4096];
  ssize_t k;
  while ((k = read(fd[0], buf, sizeof buf)) > 0) text.append(buf, size_t(k));
  close(fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  Results out;
  std::istringstream in(text);
  std::string key;
  double v;
  while (in >> key >> v) out[key] = v;
  return out;
}

inline double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace slitmap::bench
