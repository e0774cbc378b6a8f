// Writing a quad remesh: OBJ with per-corner texture coordinates, or binary PLY with u, v.
#pragma once

#include <string>

#include "slitmap/quad/quad_mesh.h"

namespace slitmap {

// OBJ with per-corner `vt` (U = v / 2 pi, V = u / log rho; U continues past 1 on the last
// column so textures repeat across it), written atomically.
void writeQuadObj(const std::string& path, const QuadMesh& q, double log_rho);

}  // namespace slitmap
