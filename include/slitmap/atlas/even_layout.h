// The even layout: a stretch-optimized, flip-free piecewise-linear map of the parallel slit
// domain onto the atlas image, so texels spread evenly over the surface.
//
// Why: the conformal slit map shrinks tube-like parts of a surface exponentially (about
// e^(2 pi length / circumference)), so a conformal atlas gives them almost no texels. No
// conformal map avoids that; this layout gives up conformality inside the chart and keeps
// the slit domain's structure: one chart, gamma_0 on the bottom edge (V = 0), gamma_1 on the
// top edge (V = 1), each slit a horizontal segment at a level of its own (a free unknown,
// so it stays a zero-area segment and the chart stays gap-free), U periodic with period 1
// (the cut is the left/right image edge; boundary vertices slide freely along U).
//
// What it minimizes: the symmetric Dirichlet energy of surface -> image,
//   E = sum_T A_T (s1^2 + s2^2 + s1^-2 + s2^-2) / sum_T A_T,  s_i = sigma_i / (k s0),
// sigma_i the singular values of the triangle's Jacobian in texel-isotropic units (the image
// is aspect x 1, aspect = width / height), s0 = sqrt(aspect / surface area) the scale of an
// isometry, k = surface_scale. With k > 1 the surface is treated as k times larger than
// the image, so the s^-2 (under-sampling) terms dominate and E approaches Sander's L2
// stretch, whose reciprocal square is the texture efficiency (uv_stretch.h); the s^2 terms
// still keep triangles from growing without bound. The energy is infinite for degenerate
// triangles, so a line search that stops short of the first one keeps the map flip-free.
//
// How: SLIM (Rabinovich, Poranne, Panozzo, Sorkine-Hornung 2017, "Scalable locally
// injective mappings", §4): each iteration a local step (per triangle the closest rotation
// R and the reweighting W = U diag(w) U^T, w_i^2 = f'(s_i) / (2 (s_i - 1)) = (1 + s_i)(1 +
// s_i^2) / s_i^3 for f(s) = s^2 + s^-2), a global step (the quadratic proxy sum A |W (J -
// k s0 R)|^2, one sparse SPD solve of 2 unknowns per vertex minus the fixed levels, the
// project's Cholesky with one symbolic analysis for every iteration), and a line search
// whose step stays below 0.8 of the first triangle inversion (Smith & Schaefer 2015, §3.1)
// and decreases E (backtracking). Once an iteration lowers E by less than 2% and every face
// is in the barrier, the steps become projected Newton steps instead (the exact Hessian of E,
// each face's 4 x 4 block clamped to positive semi-definite, Teran et al. 2005; same pattern,
// same symbolic analysis, same line search): SLIM converges fast far from the optimum and
// slowly near it, Newton the other way round. Measured on the corpus at 1024 px: bunny res2
// 0.447 -> 0.506, lato000 0.478 -> 0.545, ogre 0.371 -> 0.427 at the same iteration caps
// (SLIM alone reaches 0.511 on bunny res2 only after 2000 iterations). Every few
// iterations the aspect is re-chosen in closed
// form: scaling U by alpha changes the normalized L2^2 to alpha P + Q / alpha (P, Q the
// area-weighted squared lengths of the inverse Jacobian's columns), minimal at alpha =
// sqrt(Q / P); with power_of_two the best power-of-two aspect is taken instead.
//
// Crushed starts: where the conformal map shrinks faces by many orders of magnitude (start
// energy above 1e9, or folds), one SLIM run stalls: the barrier weights of crushed faces
// would need 1e18 and more, beyond what a double-precision factorization can hold. Those
// starts are solved along a homotopy of the target metric instead: stage j of J asks for
// the surface triangle scaled by lambda_T^(1 - j/J), lambda_T the start's own (vertex-
// smoothed) scale, so the start is an isometry up to scale at beta = 0 and each stage asks
// at most a factor 3 of a face (J from the whole range of lambda, at most 40;
// up to 8 iterations per stage, then the surface itself). The proxy's stiffness A s^2 |D /
// s|^2 is that of the cotan Laplacian however crushed the face (in the spirit of Liu et al.
// 2018, "Progressive parameterizations", with a smooth reference instead of a per-face one).
//
// Triangles that the conformal start leaves flipped, or collapsed against their neighbours,
// are first untangled (fold_untangle.h: Garanzha et al.'s regularized Winslow functional on
// their neighbourhood, boundary vertices sliding along their levels). Measured on the corpus:
// beetle 4, lato000 8, nefertiti 1, ycb_scissors 11, fertility 5 start folds, all removed
// (these atlases fell back to the conformal layout before). Faces still flipped are not in
// the barrier: they are pulled toward a rotation until they are positive, then join it; the
// atlas falls back to the conformal layout if any stays flipped. If a global system cannot
// be factorized, the flip-free iterate reached so far is returned.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slitmap/util/mesh.h"
#include "slitmap/map/slit_map.h"
#include "slitmap/repair/topology.h"

namespace slitmap {

struct EvenLayoutOptions {
  double surface_scale = 5.0;  // k above
  int max_iterations = 60;
  double tolerance = 5e-4;     // stop when an iteration lowers E by less than this fraction (twice)
  bool newton = true;          // projected Newton steps once every face is in the barrier
  bool square = false;         // aspect fixed at 1
  bool power_of_two = false;   // aspect restricted to 2^j
  double aspect = 0;           // > 0: fixed aspect (width / height)
  // Coarse to fine (layout_coarsen.h): meshes with more than 3 x coarse_faces faces are laid
  // out on a coarse triangulation of the domain with about coarse_faces faces, read off at the
  // fine vertices and relaxed locally. 0: always on the mesh itself.
  long coarse_faces = 50000;
};

struct EvenLayoutResult {
  std::vector<Eigen::Vector2d> uv;  // per half-edge with a face: (U, V), U periodic with period 1
  double aspect = 1;                // image width / height
  std::vector<double> level;        // per loop: its V (0 for gamma_0, 1 for gamma_1)
  int iterations = 0;
  int newton_iterations = 0;        // of those, projected Newton steps
  int best_iteration = 0;           // the iterate kept: the best texture efficiency (0: the start)
  double energy_start = 0, energy = 0;  // E above, at the conformal start and at the end
  long flipped = 0;                 // triangles with non-positive area at the end
  long barrier_excluded_start = 0;  // triangles flipped or degenerate in the start
  long start_folds_untangled = 0;   // of those, removed by the fold untangler (fold_untangle.h)
  long start_slivers_untangled = 0; // faces collapsed against their neighbours, spread out by it
  long untangle_iterations = 0;     // its L-BFGS iterations
  double solve_residual = 0;        // largest relative residual of the global solves
  bool stopped_by_solver = false;   // a global system could not be factorized or solved accurately
  long coarse_faces = 0;            // faces of the coarse level (0: solved on the mesh itself;
                                    // iterations, energies and start counts are then the coarse level's)
  long relaxed_vertices = 0;        // vertices relaxed locally after the coarse level
  double coarse_efficiency = 0;     // texture efficiency of the coarse level's own layout
  struct CoarseTiming {             // seconds per step of the coarse-to-fine path
    double coarsen = 0, coarse_layout = 0, prolong = 0, untangle = 0, relax = 0;
  } coarse_timing;
};

// Requires map to be the parallel slit map of mesh with loops = the mesh's boundary loops.
EvenLayoutResult evenLayout(const TriMesh& mesh, const SlitMap& map, const std::vector<BoundaryLoop>& loops,
                            const EvenLayoutOptions& options);

}  // namespace slitmap
