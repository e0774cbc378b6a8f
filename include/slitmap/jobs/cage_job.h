// The `cage` job: slit map -> quad remesh -> fitted Catmull-Clark cage, and with a
// displacement map: the atlas layout of the scan -> the displacement bake on the cage's
// limit surface -> the displaced limit rebuilt and measured against the scan.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "slitmap/atlas/atlas_layout.h"
#include "slitmap/cage/cage.h"
#include "slitmap/displace/displacement_map.h"
#include "slitmap/jobs/pipeline.h"

namespace slitmap {

struct CageRequest {
  MapRequest map;
  QuadOptions quads;                 // quads.quads: the cage density
  std::vector<double> gradings = kDefaultCageGradings;
  CageOptions cage;
  bool displacement = false;         // bake a displacement map
  DisplacementOptions displace;
  AtlasOptions atlas;                // the layout the map is baked in (size, even/conformal, slit gap)
  int check_level = 3;               // limit tessellation level of the rebuilt surface
};

struct CageJobResult {
  MapResult map;
  Cage cage;
  // With a displacement map:
  AtlasLayout layout;
  DisplacementMap displacement;
  std::vector<std::array<Eigen::Vector2d, 4>> cage_uv;  // atlas UVs of the cage's face corners
  DisplacedSurface displaced;
  ReconstructionError displaced_error;  // limit + displacement vs the scan
  ReconstructionError limit_error;      // the limit alone, the same measure
};

CageJobResult runCage(const CageRequest& request, Progress& progress);

// The map report plus "cage" (and "cage.displacement" with a map).
nlohmann::json cageReport(const CageRequest& request, const CageJobResult& result, const Progress& progress);

}  // namespace slitmap
