// Writing a quad remesh: OBJ with per-corner texture coordinates, or binary PLY with u, v.
#pragma once

#include <string>
#include <vector>

#include "slitmap/quad/quad_mesh.h"

namespace slitmap {

// OBJ with per-corner `vt` (U = v / 2 pi, V = u / log rho; U continues past 1 on the last
// column so textures repeat across it), written atomically.
void writeQuadObj(const std::string& path, const QuadMesh& q, double log_rho);

// Every part of a multi-part asset in one file: OBJ with an `o part_K` group per part (each
// part's vt from its own log rho), PLY with the parts' vertices and faces one after another.
struct QuadPart {
  const QuadMesh* quads = nullptr;
  double log_rho = -1;
};
void writeQuadObj(const std::string& path, const std::vector<QuadPart>& parts);

}  // namespace slitmap
