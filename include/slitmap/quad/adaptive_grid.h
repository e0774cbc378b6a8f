// Local refinement of the quad grid: a conforming all-quad 2:1 refinement of the iso-line
// grid, on an integer lattice of the domain.
//
// The base grid's cells (m periodic columns, n rows) are lattice squares of side 2^levels.
// Refinement splits a square whose surface size exceeds the target into four (a quadtree
// step), level by level. That leaves hanging points on the neighbours' edges; an all-quad
// mesh cannot keep them (a face with one hanging point has five corners, and a face with an
// odd number of boundary points has no all-quad split), so each one is carried on by the two
// templates of 2-refinement:
//   - pass: the face is split in two by the line through the point (the line continues to the
//     face's opposite edge, into the next face); no irregular vertex;
//   - turn: a face with one hanging point on a horizontal edge and one on an adjacent vertical
//     edge becomes three quads around a centre where the two lines meet (the corner template:
//     the centre has valence 3, the corner diagonal to the lines' corner gains one edge,
//     valence 5). A line that arrives on a vertical edge (a row line, which would otherwise
//     run around the whole periodic direction) turns into a column line at the face it
//     enters; a column line passes on until it ends on a boundary edge (gamma_0, gamma_1 or
//     a slit: nothing is across, so a point there needs no partner) or meets a row line in a
//     face, where the two turn into each other.
// A face that receives points on more edges than a template takes is split by every line
// through it (they cross at regular vertices). Points are never added on a pole cap's row
// (Fixed edges): a column line about to reach one turns instead, and cells near a cap are not
// refined. So every transition costs exactly one valence-3 and one valence-5 vertex, slits and
// gamma_0 / gamma_1 stay edge chains, and the mesh stays manifold and watertight. In the
// quadtree-meshing literature (Schneiders 1996 and after) these are the conforming
// transition templates of 2-refinement; here the lines run to the boundary where the
// periodic slit domain makes that free of irregular vertices.
#pragma once

#include <array>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace slitmap {

struct LatticeGrid {
  int columns = 0, rows = 0, levels = 0;  // m periodic columns, n rows of cells, 2^levels lattice units a cell
  enum Edge : char { Interior = 0, Free = 1, Fixed = 2 };
  std::vector<Edge> hedge;                // horizontal base edges, (rows + 1) x columns: hedge[r * columns + j]
  Edge edge(long r, long j) const { return hedge[size_t(r) * size_t(columns) + size_t(((j % columns) + columns) % columns)]; }
  long scale() const { return 1L << levels; }
  long period() const { return long(columns) << levels; }
};

// A vertex: lattice position (x in [0, period), y in [0, rows * scale]) and side. On a Free
// interior row (a slit) a point exists twice: side 1 is the copy of the faces above the row
// (smaller y), side 2 of the faces below; elsewhere side is 0.
struct LatticePoint {
  long x = 0, y = 0;
  int side = 0;
};

struct AdaptiveGrid {
  std::vector<LatticePoint> points;       // sorted by (y, x, side)
  std::vector<std::array<int, 4>> quads;  // corners (x0,y0), (x1,y0), (x1,y1), (x0,y1) in turn, as the base cells
  long refined = 0;                       // squares split in four
  long turns = 0;                         // corner templates: one valence-3 and one valence-5 vertex each
  long passes = 0;                        // faces split in two by a line passing through
  int levels_used = 0;                    // the deepest split-in-four (or long-side) step taken
};

// The surface size of the lattice face [x0, x1] x [y0, y1] (x1 may equal the period).
using LatticeFaceSize = std::function<double(long x0, long y0, long x1, long y1)>;

// The refinement stopped where it may: a line would have to end on a Fixed (cap) row, or the
// faces would exceed max_faces. The caller keeps the tensor grid (or a coarser target).
class LatticeRefinementStopped : public std::runtime_error {
 public:
  LatticeRefinementStopped(const std::string& why, bool face_limit) : std::runtime_error(why), face_limit(face_limit) {}
  bool face_limit;  // else: a cap row
};

// Refines, in up to 2 x grid.levels rounds, every face (not a corner template, not within two
// rows of a Fixed edge, at least 2 lattice units on a side) whose size exceeds `target`:
// faces under 2:1 into four, longer ones across their long side; then resolves the hanging
// points. target = inf: the base grid itself. Throws LatticeRefinementStopped (above), and
// InternalError for a malformed grid (fewer than 4 columns, rows 0 and `rows` not Free or
// Fixed) or a hanging point left (a bug).
AdaptiveGrid refineLatticeGrid(const LatticeGrid& grid, const LatticeFaceSize& size, double target, long max_faces);

}  // namespace slitmap
