// Algebraic-multigrid-preconditioned conjugate gradients for the SPD Laplacian systems of
// the map: hypre's BoomerAMG (classical Ruge-Stueben coarsening, HMIS, with extended+i
// interpolation truncated to 4 entries per row, one hybrid symmetric Gauss-Seidel sweep
// before and after each coarse-grid correction: a symmetric V-cycle, so a valid PCG
// preconditioner) inside hypre's PCG. One setup serves every right-hand side. It costs
// O(nnz) memory and O(nnz) time per iteration where a Cholesky factor of a surface mesh
// Laplacian costs O(n log n) memory and O(n^1.5) time, which is what lets the map run at
// tens of millions of triangles (issue 11).
//
// hypre is an MPI library: the first setup initializes MPI as a singleton (no mpirun),
// on MPI_COMM_SELF, and finalizes it at exit; hypre calls from several threads are
// serialized by one lock. Single rank, no OpenMP: the iterates, and
// so the output, do not depend on the machine's core count.
#pragma once

#include <Eigen/Sparse>
#include <memory>

namespace slitmap {

class AmgPcg {
 public:
  // Whether slitmap was built with hypre.
  static bool available();

  AmgPcg();
  ~AmgPcg();
  AmgPcg(const AmgPcg&) = delete;
  AmgPcg& operator=(const AmgPcg&) = delete;

  // Builds the AMG hierarchy of A (lower triangle given; the full symmetric matrix is
  // handed to hypre). Throws InternalError without hypre or if hypre reports an error.
  void setup(const Eigen::SparseMatrix<double>& A_lower);
  // PCG from x = 0 until ||b - Ax|| <= tolerance ||b|| or max_iterations; returns x and
  // the iterations run. hypre's own residual estimate is not trusted by the caller.
  Eigen::VectorXd solve(const Eigen::VectorXd& b, double tolerance, int max_iterations, int* iterations) const;

  // Frees the hierarchy and the matrix (before a fallback to the direct solver).
  void release();

  double setupSeconds() const { return setup_s_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double setup_s_ = 0;
};

}  // namespace slitmap
