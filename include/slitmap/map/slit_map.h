// The slit maps of a genus-0 surface with n >= 2 boundary loops (Yin, Dai, Gu et al.,
// "Slit Map: Conformal Parameterization for Multiply Connected Surfaces").
//
// Loops: gamma_0 (outer), gamma_1 (inner), the others slits. The parallel slit map is
// tau = u + i v with
//   u  cotan-harmonic, u = 0 on gamma_0, u = log rho on gamma_1, u = log rho_k on slit k,
//      flux -2 pi through gamma_1 and 0 through every slit (paper §3.1: u is the
//      combination of the harmonic measures f_k fixed by their fluxes);
//   v  its harmonic conjugate: +2 pi once around gamma_0 (surface on the left),
//      single-valued around each slit, with a jump of 2 pi across one cut path from
//      gamma_1 to gamma_0, so vertices on the cut have two values (v lives on corners).
// The circular slit map is phi = exp(tau): the unit disk with gamma_1 on |phi| = rho and
// each slit on an arc |phi| = rho_k.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slitmap/util/mesh.h"
#include "slitmap/util/progress.h"
#include "slitmap/map/sparse_solver.h"
#include "slitmap/repair/topology.h"

namespace slitmap {

enum class LoopRole { Outer, Inner, Slit };

struct SlitMapOptions {
  int outer = 0;
  int inner = 1;
  Ordering ordering = Ordering::Amd;
  SolverKind solver = SolverKind::Auto;
};

struct SlitMap {
  int outer = 0, inner = 1;
  std::vector<LoopRole> role;      // per loop index
  std::vector<double> level;       // u on each loop (0 on gamma_0, log rho on gamma_1)
  std::vector<double> v_min, v_max;  // per loop: range of v (unreduced; slits: v_start, v_end)
  std::vector<double> flux;        // per loop: discrete flux of u (sum of (Lu)_i over the loop)
  double log_rho = 0;
  std::vector<double> u;           // per vertex
  std::vector<double> v;           // per half-edge with a face: v at the corner to_vertex(h)
  std::vector<VertexHandle> cut;   // the cut path, gamma_1 -> gamma_0
  double cut_length = 0;
  std::vector<char> on_cut_high_side;  // per half-edge: corner takes the +2 pi value
  double residual_u = 0, residual_v = 0;  // relative residuals of the two solves
  double flux_error = 0;           // max deviation of loop fluxes from {+2pi, -2pi, 0}
  std::string solver, ordering;
  std::string solver_reason;       // why this method (chooseSolver, or the AMG fallback)
  long unknowns = 0, factor_nonzeros = 0;
  long iterations = 0;             // AMG: PCG iterations over both solves (0 for CHOLMOD)
};

// Computes u and v with one factorization and two solves. Requires mesh to be connected,
// genus 0, and loops to be boundaryLoops(mesh). Throws InputError for bad outer/inner.
SlitMap computeSlitMap(const TriMesh& mesh, const std::vector<BoundaryLoop>& loops,
                       const SlitMapOptions& options, Progress& progress, const std::string& file = "");

// Removes folds left by the discrete solve: the vertices of flipped image triangles are
// moved, Gauss-Seidel, toward the uniform average of their neighbours in the domain (a
// local Tutte step), growing the moved set by one ring every 10 iterations while folds
// persist. A step (or its half or quarter) is kept only if it does not increase the
// flipped faces around the vertex, so folds never spread. Boundary vertices only slide
// along their loop (u fixed), so every level stays exact. Returns the vertices moved.
long untangleFolds(const TriMesh& mesh, const std::vector<BoundaryLoop>& loops, SlitMap& map, int max_iterations = 60);

// Reduces an angle to [0, 2 pi).
double reduceAngle(double a);

// The conformal invariants (3n - 6 numbers): log rho; then per slit in index order
// log rho_k, v_end - v_start, and (v_start - v_start of the first slit) mod 2 pi (omitted
// for the first slit).
std::vector<double> fingerprint(const SlitMap& map);

// Domain coordinates per corner (indexed by half-edge): tau = (u, v) for the parallel map,
// phi = exp(tau) as (Re, Im) for the circular one.
std::vector<Eigen::Vector2d> parallelCoordinates(const TriMesh& mesh, const SlitMap& map);
std::vector<Eigen::Vector2d> circularCoordinates(const TriMesh& mesh, const SlitMap& map);

}  // namespace slitmap
