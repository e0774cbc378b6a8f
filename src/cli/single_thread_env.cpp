// Runs the numeric libraries on one thread (see single_thread_env.h).
#include "single_thread_env.h"

#include <unistd.h>

#include <cstdlib>

namespace slitmap {

void pinNumericThreads(char** argv) {
  if (std::getenv("OMP_THREAD_LIMIT") && std::getenv("OPENBLAS_NUM_THREADS")) return;
  setenv("OMP_THREAD_LIMIT", "1", 0);
  setenv("OPENBLAS_NUM_THREADS", "1", 0);
  execv("/proc/self/exe", argv);  // returns only if it failed: then run as we are
}

}  // namespace slitmap
