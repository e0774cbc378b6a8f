// slitmap command-line entry: dispatches to a subcommand and turns exceptions into one
// line on stderr and an exit code (2: bad input, 1: internal failure).
#include <malloc.h>

#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "commands.h"
#include "slitmap/error.h"

namespace {

const char* kUsage =
    "slitmap " SLITMAP_VERSION " - conformal slit maps of multiply connected surfaces\n"
    "\n"
    "usage: slitmap <command> [options]   (slitmap <command> --help for its options)\n"
    "\n"
    "commands:\n"
    "  info MESH       counts, defects fixed, genus and boundary loops of a mesh\n"
    "  map MESH -o OUT parallel or circular slit map, written as per-corner UVs\n"
    "  generate KIND   procedural meshes (samples, tests, benchmarks)\n";

}  // namespace

int main(int argc, char** argv) {
  // Keep freed memory in the heap: large meshes allocate and free many big arrays, and
  // returning each to the kernel costs a page fault per page when the next one is made
  // (measured: -10% wall time on a 1M-triangle map).
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(kUsage, args.empty() ? stderr : stdout);
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::printf("slitmap %s\n", SLITMAP_VERSION);
    return 0;
  }
  const std::string cmd = args[0];
  args.erase(args.begin());
  try {
    if (cmd == "info") return slitmap::cli::cmdInfo(args);
    if (cmd == "map") return slitmap::cli::cmdMap(args);
    if (cmd == "generate") return slitmap::cli::cmdGenerate(args);
    std::fprintf(stderr, "slitmap: unknown command '%s' (try slitmap --help)\n", cmd.c_str());
    return 2;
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
