// Flags every mapping command shares (cleaning, topology, loops, ordering), parsed the same
// way by the core commands and the image module's cage command.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "args.h"
#include "slitmap/jobs/pipeline.h"
#include "slitmap/quad/quad_remesh.h"

namespace slitmap::cli {

extern const char* kCommonHelp;
extern const std::set<std::string> kCommonValues;

void readCommon(const Args& a, CleanOptions& clean, TopologyOptions& topo);
// The -o path of map and quad: required, .obj or .ply, writable; and the --json path.
std::string meshOutput(const Args& a, const char* cmd);
// --grade G|auto: one grading, or `automatic` (the command's list of gradings to try).
std::vector<double> gradingsFrom(const Args& a, const char* cmd, const std::vector<double>& automatic);
// --adapt auto|none and --max-edge L into the quad options (exit-2 errors for bad values).
void adaptFrom(const Args& a, const char* cmd, QuadOptions& quads);
// The map part of a request: cleaning, topology, loops and ordering flags.
MapRequest mapRequest(const Args& a, const std::string& input);
// The one positional mesh path (checked against the output paths' protection).
std::string singleInput(const Args& a, const char* cmd);

}  // namespace slitmap::cli
