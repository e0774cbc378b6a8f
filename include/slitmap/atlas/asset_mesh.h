// The user's asset with its atlas: what the atlas, export and run jobs bake and write.
//
// The slit map lives on a prepared mesh: cleaned, with handles cut and, for closed surfaces
// and disks, punctured (topology.h). A puncture removes a vertex's one-ring fan to make a
// boundary loop; that is a device of the computation, not an edit of the asset. The asset
// mesh puts every fan back (a watertight input stays watertight), with the pole at the image
// edge of its loop inside the band the layout left for it (atlas_layout.h, "Pole bands"): each
// fan triangle (pole, a, b) takes the ring corners' UVs of the face across ring edge a-b and
// the pole corner at (the middle of their U, the band's edge V), as the triangles at a
// latitude-longitude sphere's pole do. A face split for the map is merged back into the
// input's face where the layout has it the right way up (input_faces.h), so the asset has
// the input's faces; a face that would lie flat (an ear on a loop) keeps its halves. Faces
// are in the input's order (by their source triangle; kept halves side by side), and every
// face and vertex knows where it came from (face_map, vertex_map: output -> input, like
// xatlas's xref).
//
// inputFaceUV gives the atlas on the caller's own triangles: for each input triangle the UVs
// of its corners, taken from the asset face(s) made from it (a split face's halves share
// their original corners), so a caller can use the UVs without adopting slitmap's mesh.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "slitmap/atlas/atlas_layout.h"
#include "slitmap/repair/topology.h"
#include "slitmap/util/mesh.h"

namespace slitmap {

struct AssetMesh {
  TriMesh mesh;            // source UVs on half-edges, vertex colours, origins (util/mesh.h)
  AtlasLayout layout;      // the atlas layout on this mesh (uv, uv_exact per half-edge; stretch as written)
  std::vector<int> face_map;    // per face: the input triangle it came from (-1: none)
  std::vector<int> vertex_map;  // per vertex: the input position it came from (-1: made by slitmap)
  long restored_faces = 0;      // fan faces put back
  long merged_faces = 0;        // halves of split faces merged back into the input's face
  long unrestored_faces = 0;    // fan faces whose ring edge was not found (0 unless a bug)
};

// The asset of a prepared mesh and its layout (layoutAtlas with the same poles).
AssetMesh buildAssetMesh(const TriMesh& prepared, const AtlasLayout& layout, const std::vector<Pole>& poles);

// Per input triangle, the atlas UVs (as written, slitmap's convention) of its three corners in
// the input's corner order. Corners are matched by vertex origin (position_rep maps an input
// position to the one it was welded into). A triangle the cleaning dropped (zero area,
// duplicate) takes its vertices' UVs; across the periodic seam the corners of such a
// triangle (and of a split one put together from its halves) are unwrapped to lie within half
// a period of its first corner. A triangle with no
// UV at all (another connected component) gets NaN and mapped[t] = 0.
struct InputFaceUV {
  std::vector<std::array<Eigen::Vector2d, 3>> uv;
  std::vector<char> mapped;
  long unmapped = 0;
};
// period: of U in the layout (1 for an atlas of one part, 0 where nothing repeats: a packed
// atlas of several parts, whose faces already sit whole in their rectangles, or the circular
// domain); axis: which coordinate repeats (0 U, 1 V: the parallel map's tau repeats in v).
InputFaceUV inputFaceUV(const AssetMesh& asset, const std::vector<std::array<int, 3>>& input_triangles,
                        const std::vector<int>& position_rep, double period = 1, int axis = 0);

}  // namespace slitmap
