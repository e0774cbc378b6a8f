// Error types of slitmap.
//
// InputError: the input (a file, a flag, a mesh) is unusable; the CLI prints one line
// "slitmap: <file>: <problem>" and exits with code 2. InternalError: a numerical or
// program failure that is not the user's fault (exit code 1).
#pragma once
#include <stdexcept>
#include <string>

namespace slitmap {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

class InternalError : public std::runtime_error {
 public:
  explicit InternalError(const std::string& what) : std::runtime_error(what) {}
};

// Builds "<file>: <problem>".
std::string fileMessage(const std::string& file, const std::string& problem);

}  // namespace slitmap
