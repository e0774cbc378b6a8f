// Turns the exceptions of a command into one line on stderr and an exit code: 2 for bad
// input (InputError), 1 for internal failures. Shared by the `slitmap` executable and the
// image module it loads (each with its own copy of the exception types).
#pragma once

#include <cstdio>
#include <exception>
#include <new>

#include "slitmap/util/error.h"

namespace slitmap::cli {

template <class Fn>
int runReportingErrors(Fn&& fn) {
  try {
    return fn();
  } catch (const slitmap::InputError& e) {
    std::fprintf(stderr, "slitmap: %s\n", e.what());
    return 2;
  } catch (const slitmap::InternalError& e) {
    std::fprintf(stderr, "slitmap: internal error: %s\n", e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "slitmap: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "slitmap: internal error: %s\n", e.what());
    return 1;
  }
}

}  // namespace slitmap::cli
