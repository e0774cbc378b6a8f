// slitmap command-line entry: dispatches to a subcommand and turns exceptions into one
// line on stderr and an exit code (2: bad input, 1: internal failure).
#include <malloc.h>

#include <dlfcn.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include "commands.h"
#include "guard.h"
#include "slitmap/util/error.h"

namespace {

const char* kUsage =
    "slitmap " SLITMAP_VERSION " - conformal slit maps of multiply connected surfaces\n"
    "\n"
    "usage: slitmap <command> [options]   (slitmap <command> --help for its options)\n"
    "\n"
    "commands:\n"
    "  info MESH       counts, defects fixed, genus and boundary loops of a mesh\n"
    "  map MESH -o OUT parallel or circular slit map, written as per-corner UVs\n"
    "  atlas MESH -o D single-chart texture atlas: bakes on the slit rectangle\n"
    "  diff A B        image comparison for baked-atlas tests\n"
    "  export MESH -o M.glb  glTF 2.0 with the baked atlas textures embedded\n"
    "  run MESH -o D   the main job: map, atlas, glTF and one report\n"
    "  quad MESH -o Q  quad remesh from the iso-lines of the slit map\n"
    "  cage MESH -o C  OpenSubdiv Catmull-Clark cage fitted to the scan (+ limit surface)\n"
    "  generate KIND   procedural meshes (samples, tests, benchmarks)\n";

// Runs an image command from libslitmap_image_cli.so (flag parsing of the image commands,
// over libslitmap_image.so), found next to this executable.
int runImageCommand(const std::string& cmd, const std::vector<std::string>& args) {
  char self[4096];
  const ssize_t n = readlink("/proc/self/exe", self, sizeof self - 1);
  std::string dir = n > 0 ? std::string(self, size_t(n)) : std::string(".");
  dir = dir.substr(0, dir.find_last_of('/'));
  const std::string lib = dir + "/libslitmap_image_cli.so";
  void* h = dlopen(lib.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!h) {
    std::fprintf(stderr, "slitmap: internal error: cannot load %s: %s\n", lib.c_str(), dlerror());
    return 1;
  }
  using Fn = int (*)(const char*, int, const char* const*);
  auto fn = reinterpret_cast<Fn>(dlsym(h, "slitmap_image_command"));
  if (!fn) {
    std::fprintf(stderr, "slitmap: internal error: %s has no slitmap_image_command\n", lib.c_str());
    return 1;
  }
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return fn(cmd.c_str(), int(argv.size()), argv.data());
}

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
  return slitmap::cli::runReportingErrors([&]() -> int {
    if (cmd == "info") return slitmap::cli::cmdInfo(args);
    if (cmd == "map") return slitmap::cli::cmdMap(args);
    if (cmd == "generate" && !args.empty() && args[0] == "scan") return runImageCommand(cmd, args);  // writes PNG tiles
    if (cmd == "generate") return slitmap::cli::cmdGenerate(args);
    if (cmd == "quad") return slitmap::cli::cmdQuad(args);
    if (cmd == "atlas" || cmd == "diff" || cmd == "export" || cmd == "run" || cmd == "cage") return runImageCommand(cmd, args);
    std::fprintf(stderr, "slitmap: unknown command '%s' (try slitmap --help)\n", cmd.c_str());
    return 2;
  });
}
