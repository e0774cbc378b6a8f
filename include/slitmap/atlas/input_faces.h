// The input's own faces in a layout of the prepared mesh.
//
// Topology splits some edges at their midpoints for the map (topology.h: chords whose ends
// lie on one loop, non-Delaunay edges at the boundary); the user's asset has the faces
// before the split. splitInputFaces() finds, for each input face that was split, the
// prepared faces it became (by the faces' origins, util/mesh.h) and its three corners in
// them. unsplitLayout() makes a layout one of the input's faces as well: every split vertex
// is moved onto the middle of its edge in the layout (in the order the splits were made, so
// a split of a half lands in the middle of that half), which makes a split face's halves
// exactly the halves of the face. Where that folds a face (the input face is flipped or flat
// with the layout's corners: a chord of an ear on a loop, or a face only its split vertex
// held the right way up) the split vertices around the fold go back where the layout had
// them, and that input face keeps its halves; the layout never gets a fold it had not.
// (Untangling such input faces with fold_untangle.h was tried: on the corpus it removed none
// of them, the ears have all corners on a held loop, and cost up to 25 s on the bunny.)
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "slitmap/map/slit_map.h"
#include "slitmap/repair/topology.h"
#include "slitmap/util/mesh.h"

namespace slitmap {

struct InputFace {
  int origin = -1;                       // the input triangle
  std::vector<int> faces;                // the prepared faces made from it (two or more)
  bool whole = false;                    // three corners found (else only `faces` is meaningful)
  std::array<HalfedgeHandle, 3> corner;  // per corner, counter-clockwise: a half-edge into it (a corner of a prepared face)
  // Per corner, whole periods to add to U(corner) so the three share one chart of the
  // periodic layout (a split face's halves can sit on both sides of the cut).
  std::array<double, 3> u_shift{0, 0, 0};
};

// The input faces the prepared mesh split (two or more faces with one origin), by origin,
// each with its faces and corners; uv (per half-edge, U periodic with period 1) is used only
// to find u_shift. Linear in the faces; empty for a mesh without origins or splits.
std::vector<InputFace> splitInputFaces(const TriMesh& mesh, const std::vector<Eigen::Vector2d>& uv);

struct UnsplitResult {
  long snapped = 0;                      // split vertices on their edges at the end
  long flipped_before = 0, flipped_after = 0;  // input faces with area <= 0 after the snap / at the end
  bool reverted = false;                 // a fold was left: the layout kept as it was (not seen on the corpus)
};

// uv: per half-edge, the layout (U periodic with period 1); changed in place.
UnsplitResult unsplitLayout(const TriMesh& mesh, const std::vector<SplitVertex>& splits, std::vector<Eigen::Vector2d>& uv);

}  // namespace slitmap
