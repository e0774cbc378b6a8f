// slitmap subcommands. Each returns the process exit code; errors are thrown as
// InputError (exit 2) or InternalError (exit 1) and reported by main().
#pragma once

#include <string>
#include <vector>

namespace slitmap::cli {

int cmdInfo(const std::vector<std::string>& args);
int cmdMap(const std::vector<std::string>& args);
int cmdGenerate(const std::vector<std::string>& args);
int cmdQuad(const std::vector<std::string>& args);

}  // namespace slitmap::cli
