// Quad remeshes of every part of a multi-part asset: each part (its own slit map) remeshed
// with its share of the quads, by surface area (at least 64 quads a part), the same options
// otherwise; --edge-length is absolute and applies to every part as it is.
#pragma once

#include <vector>

#include "slitmap/jobs/pipeline.h"
#include "slitmap/quad/quad_remesh.h"

namespace slitmap {

std::vector<QuadRemeshResult> quadParts(const std::vector<const MapResult*>& maps, const QuadOptions& options,
                                        const std::vector<double>& gradings);

// Every part of the request's mesh mapped (prepareParts, PartRule), for jobs that map without
// an atlas (quad, cage): the maps, largest first, and the parts that failed.
std::vector<MapResult> mapParts(const MapRequest& request, const PartRule& rule, Progress& progress,
                                std::vector<PartFailure>& failed);

}  // namespace slitmap
