// CHOLMOD's OpenMP regions on the calling thread (see single_thread_env.h).
#include "single_thread_env.h"

extern "C" void GOMP_parallel(void (*fn)(void*), void* data, unsigned /*num_threads*/, unsigned /*flags*/) {
  fn(data);
}
