// The quad mesh a remesh produces: positions on the input, slit coordinates per vertex,
// quads counter-clockwise as the input, the grid / pole-cap split.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <utility>
#include <vector>

namespace slitmap {

struct QuadMesh {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> tau;         // (u, v) of each vertex, v in [0, 2 pi)
  std::vector<std::array<int, 4>> quads;    // counter-clockwise as the input
  // quads[0, grid_quads) are the grid; after them come the pole caps, quads [begin, end)
  // each. Cap vertices carry their slit coordinates (through the cap's disk); those inside
  // the removed one-ring have none and take the puncture's level u_pole.
  size_t grid_quads = 0;
  struct Cap {
    size_t begin = 0, end = 0;  // its quads
    double u_row = 0, u_pole = 0;  // the row it closes and the puncture's level
    bool top = false;              // at gamma_0 (disk w = exp(u_row - u - i v)), else gamma_1 (exp(u - u_row + i v))
  };
  std::vector<Cap> caps;
  int columns = 0, rows = 0;
  long irregular_vertices = 0;              // valence != 4 at interior vertices
  long slit_ends_exact = 0, slit_ends_snapped = 0;  // slit ends on a column through them / snapped
  // Local refinement (adaptive_grid.h). The spread is p95 / p50 of the grid quads' longest
  // sides on the surface, of the square grid at the requested count (before) and of this mesh.
  struct Adaptation {
    bool adapted = false;
    long refined = 0, turns = 0, passes = 0;  // squares split in four; corner templates; pass splits
    int levels = 0;
    long base_quads = 0;                      // the base grid's quads (before refinement)
    double target = 0;                        // faces above it were refined: deviation / diagonal, or size (mesh units)
    bool by_deviation = false;
    std::string skipped;                      // why a refinement asked for was not done
    double spread_before = 0, spread_after = 0;
    double edge_p5_before = 0, edge_p95_before = 0, edge_p5_after = 0, edge_p95_after = 0;  // quad sides, mesh units
  };
  Adaptation adapt;
};

// Corner slit coordinates of quad f with v unwrapped to corner 0's period.
std::array<Eigen::Vector2d, 4> quadCornerTau(const QuadMesh& q, size_t f);

// Bilinear in the corners' slit coordinates (as quadCornerTau) at (s, t): ptex corner 0 at
// (0, 0), 1 at (1, 0), 2 at (1, 1), 3 at (0, 1). Exact on grid quads (rectangles in the domain).
Eigen::Vector2d quadBilinearTau(const QuadMesh& q, size_t f, double s, double t);

// Slit coordinates at the bilinear point (s, t) of quad f: bilinear in the corners' (u, v)
// on the grid, bilinear in the cap's disk coordinate w on a cap. False inside the removed
// one-ring (no slit coordinates there).
bool quadPointTau(const QuadMesh& q, size_t f, double s, double t, Eigen::Vector2d& tau);

}  // namespace slitmap
