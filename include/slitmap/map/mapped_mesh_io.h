// Writing a mesh with per-corner texture coordinates (the slit-domain coordinates).
//
// OBJ: `v` with 17 significant digits, one `vt` per distinct (vertex, UV) pair in
// first-use order, `f v/vt`. PLY: binary little-endian, vertex x y z (double), face
// vertex_indices and a per-face `texcoord` list of 6 doubles (MeshLab's convention). Both
// are written by slitmap itself because OpenMesh's writers store texture coordinates as
// 32-bit floats, which would break the exact boundary levels. Files are written atomically.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slitmap/util/mesh.h"

namespace slitmap {

// uv indexed by half-edge (corner at to_vertex(h) of face(h)). Format from the extension
// (.obj or .ply); throws InputError for another extension or an unwritable path.
// For OBJ, mtllib/material add `mtllib` and `usemtl` lines when not empty.
void writeMeshWithCornerUV(const std::string& path, const TriMesh& mesh, const std::vector<Eigen::Vector2d>& uv,
                           const std::string& comment = "", const std::string& mtllib = "",
                           const std::string& material = "");

}  // namespace slitmap
