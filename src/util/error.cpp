#include "slitmap/util/error.h"

namespace slitmap {

std::string fileMessage(const std::string& file, const std::string& problem) {
  return file + ": " + problem;
}

}  // namespace slitmap
