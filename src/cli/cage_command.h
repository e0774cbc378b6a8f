// The `cage` subcommand of the image module (cage_command.cpp).
#pragma once

#include <string>
#include <vector>

namespace slitmap::cli {

int cmdCage(const std::vector<std::string>& args);

}  // namespace slitmap::cli
