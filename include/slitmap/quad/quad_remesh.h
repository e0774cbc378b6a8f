// Quad remesh from the iso-lines of the parallel slit map (as in QEx, Ebke et al. 2013, on
// one periodic chart with horizontal slits).
//
// Rows are iso-lines of u, columns iso-lines of v. Every boundary level is a row: gamma_0
// and gamma_1 are the first and last rows and each slit's level is a row, so each slit
// becomes a chain of quad edges and every hole survives. Rows between consecutive levels
// are spaced evenly with an integer count chosen so quads are square in the domain (and so,
// the map being conformal, near square on the surface), or graded by the conformal factor
// (QuadOptions::grading). Columns are m values of v (periodic: no seam). A slit at least two
// columns wide gets a column moved *through* each of its ends (at most half a column), so
// the hole ends exactly where the input's does; narrower slits, and ends whose column is
// taken, are *snapped* to the nearest column (a narrow slit spans three columns, so it keeps
// a vertex on each side and its hole). The irregular vertices are exactly the slit ends, two
// per slit (boundary vertices with four quads); QuadMesh counts exact and snapped ends.
// A quad vertex is the crossing of its row and column: the surface point with those slit
// coordinates, found by point location in the domain (DomainLocator), so it lies on the
// input surface; vertices on a slit row inside the slit exist twice, one per side.
//
// Poles: a loop that is a puncture (a closed surface, or a disk, brought to two loops) is
// not a hole of the input. The log-polar rows next to it are replaced, from where the
// conformal factor reaches a quarter of its maximum (at most halfway to the nearest slit),
// by a cap laid out in the conformal disk of that region (pole_cap.h), m made a multiple of
// 4: a closed input gives a closed quad mesh and a disk a disk; each cap adds four valence-3
// vertices (a closed genus-0 quad mesh needs valence defects summing to 4 chi = 8: here
// exactly the eight cap corners, as on a cube). Cap quads count against the requested quads.
#pragma once

#include <vector>

#include "slitmap/map/domain_locator.h"
#include "slitmap/util/mesh.h"
#include "slitmap/quad/quad_mesh.h"
#include "slitmap/quad/quad_quality.h"
#include "slitmap/map/slit_map.h"
#include "slitmap/repair/topology.h"

namespace slitmap {

struct QuadOptions {
  long quads = 0;            // approximate count (0: use edge_length, or 4000 by default)
  double edge_length = 0;    // mean edge length in mesh units
  double grading = 0;        // 0: rows and columns evenly spaced (square quads); > 0: graded
                             // by the conformal factor (grid_spacing.h)
  std::vector<Pole> poles;   // punctures among gamma_0 / gamma_1: closed with a cap (above)
  // Local refinement (adaptive_grid.h): Auto refines when the square grid's quad sizes on the
  // surface spread more than kAdaptSpread (p95 / p50 of the longest sides), or always when
  // max_edge is set; None keeps the tensor grid.
  enum class Adapt { Auto, None } adapt = Adapt::Auto;
  double max_edge = 0;       // > 0: refine every quad longer than this (mesh units); 0: auto target
};

// Auto refinement: when p95 / p50 of the square grid's longest quad sides exceeds
// kAdaptSpread. The base grid then takes kAdaptBase of the requested count and every face
// whose deviation from the input exceeds tau is refined, at most kAdaptLevels times (8x
// finer), tau searched so the total meets the request: refinement goes where the quads
// miss the surface, not merely where they are large, which keeps the transitions (two
// irregular vertices each) few. --max-edge refines by size instead, up to kMaxEdgeLevels
// (16x finer).
inline constexpr double kAdaptSpread = 5.0;
inline constexpr double kAdaptBase = 0.8;
inline constexpr int kAdaptLevels = 3;
inline constexpr int kMaxEdgeLevels = 4;

// Throws InputError for a non-positive or absurd density.
QuadMesh quadRemesh(const TriMesh& mesh, const SlitMap& map, const DomainLocator& locator, const QuadOptions& options);

// The remesh at the first of `gradings` that flips no quad, else the one that flips fewest
// (the first on ties), with its quality. Square quads (grading 0) come first; where a
// quad would span a fold of a crowded scan, grading moves rows and columns onto it.
struct QuadRemeshResult {
  QuadMesh quads;
  QuadQuality quality;
  double grading = 0;
};
inline const std::vector<double> kAutoQuadGradings = {0.0, 0.5, 1.0, 0.75, 0.25};
QuadRemeshResult quadRemeshFewestFlips(const TriMesh& mesh, const SlitMap& map, const DomainLocator& locator,
                                       QuadOptions options, const std::vector<double>& gradings);

}  // namespace slitmap
