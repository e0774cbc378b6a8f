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
//
// Poles: a loop that is a puncture (a closed surface, or a disk, brought to two loops) is
// not a hole of the input. Its boundary row (m vertices, m made a multiple of 4) is closed
// again with a cap: an (m/4) x (m/4) grid of quads, like a face of a cube, whose boundary is
// the row and whose interior vertices lie on the removed one-ring fan (transfinite
// interpolation of the row, projected onto the fan triangles). A closed input gives a
// closed quad mesh and a disk a disk; each cap adds four valence-3 vertices at its corners
// (a closed genus-0 quad mesh needs valence defects summing to 4 chi = 8: here exactly the
// eight cap corners, as on a cube). Caps are one-ring sized.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slitmap/domain_locator.h"
#include "slitmap/mesh.h"
#include "slitmap/slit_map.h"
#include "slitmap/topology.h"

namespace slitmap {

struct QuadOptions {
  long quads = 0;            // approximate count (0: use edge_length, or 4000 by default)
  double edge_length = 0;    // mean edge length in mesh units
  double grading = 0;        // 0: rows evenly spaced (square quads); > 0: rows graded by the
                             // conformal factor, see AxisGrading in quad_remesh.cpp
  std::vector<Pole> poles;   // punctures among gamma_0 / gamma_1: closed with a pole (below)
};

struct QuadMesh {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> tau;         // (u, v) of each vertex, v in [0, 2 pi)
  std::vector<std::array<int, 4>> quads;    // counter-clockwise as the input
  // quads[0, grid_quads) are the grid; after them come the pole caps, quads [begin, end)
  // each. Cap vertices have no slit coordinates of their own: tau is their row's u and the
  // v of the nearest row vertex by angle (zero-area texture coordinates).
  size_t grid_quads = 0;
  std::vector<std::pair<size_t, size_t>> caps;
  int columns = 0, rows = 0;
  long irregular_vertices = 0;              // valence != 4 at interior vertices
  long slit_ends_exact = 0, slit_ends_snapped = 0;  // slit ends on a column through them / snapped
};

struct QuadQuality {
  long quads = 0, irregular_vertices = 0, flipped = 0, nonmanifold = 0, degenerate = 0;
  double angle_min = 0, angle_mean = 0, angle_max = 0;        // corner angles, degrees
  double aspect_mean = 0, aspect_max = 0;                     // longer / shorter side pairs
  double area_ratio = 0;                                      // max / min quad area
  double rms_distance = 0, hausdorff = 0;                     // quad -> input, / bbox diagonal
};

// Corner slit coordinates of quad f with v unwrapped to corner 0's period.
std::array<Eigen::Vector2d, 4> quadCornerTau(const QuadMesh& q, size_t f);

// Throws InputError for a non-positive or absurd density.
QuadMesh quadRemesh(const TriMesh& mesh, const SlitMap& map, const DomainLocator& locator, const QuadOptions& options);

// Distances: each quad's centre and edge midpoints (bilinear) against the input surface at
// the point with the same slit coordinates, measured along that point's face normal (the
// distance to the surface's tangent plane there); RMS and max (the one-sided Hausdorff
// estimate) over those samples, relative to the bbox diagonal. Quad vertices lie on the
// surface, so these carry the deviation; pole caps are not measured. A quad is flipped
// when its vector area points against the vector area of the surface patch it replaces
// (1/2 of the closed integral of x cross dx along the patch's traced boundary), not against
// one triangle normal, which on a scan is noise.
QuadQuality measureQuads(const QuadMesh& quads, const TriMesh& mesh, const DomainLocator& locator);

// OBJ with per-corner `vt` (U = v / 2 pi, V = u / log rho; U continues past 1 on the last
// column so textures repeat across it), written atomically.
void writeQuadObj(const std::string& path, const QuadMesh& q, double log_rho);

}  // namespace slitmap
