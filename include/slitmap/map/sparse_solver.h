// Sparse symmetric positive definite solves, by one of two methods:
//  - direct: CHOLMOD's supernodal Cholesky through Eigen's CholmodSupport (Eigen's
//    SimplicialLDLT when slitmap is built without CHOLMOD). One factorization serves every
//    right-hand side.
//  - amg: hypre BoomerAMG-preconditioned CG (amg_pcg.h), one AMG setup for every
//    right-hand side; O(nnz) memory, for meshes whose Cholesky factor is slow or too big.
// Each solve is checked by its own relative residual ||Ax - b|| / ||b|| computed here (not
// the method's estimate) and improved by iterative refinement x += solve(b - Ax) until it
// is at most 1e-12 (AMG: 1e-11; or stops improving); the residual is reported, never
// assumed. An AMG setup that fails (MPI cannot start, hypre refuses the matrix) or an AMG
// solve that cannot reach 1e-10 falls back to CHOLMOD when the method was chosen
// automatically, and is an error when it was asked for.
#pragma once

#include <Eigen/Sparse>
#include <memory>
#include <string>

namespace slitmap {

enum class Ordering { Amd, Metis, Auto };  // Auto: CHOLMOD's own choice (AMD, then METIS)

Ordering parseOrdering(const std::string& name);  // "amd", "metis", "auto"; throws InputError
std::string orderingName(Ordering o);

// --solver: auto picks by size and available memory (chooseSolver).
enum class SolverKind { Auto, Cholmod, Amg };
SolverKind parseSolverKind(const std::string& name);  // "auto", "cholmod", "amg"; throws InputError
std::string solverKindName(SolverKind k);

// The method a request resolves to, and why (the report's solver_details.reason).
// Auto: AMG from kAmgUnknowns unknowns on (measured crossover, docs/measurements.md), or
// when the Cholesky factor's estimated size exceeds half the memory available now;
// CHOLMOD otherwise, or when slitmap was built without hypre. Asking for amg without hypre
// throws InputError.
struct SolverChoice {
  SolverKind kind = SolverKind::Cholmod;  // Cholmod or Amg
  bool automatic = true;                  // false when the user asked for this method
  std::string reason;
  int max_iterations = 200;               // AMG: per PCG run
};
constexpr long kAmgUnknowns = 700000;  // ~1.4M triangles: AMG 8% slower at 0.5M unknowns, 19% faster at 2M
constexpr double kAmgAcceptResidual = 1e-10;   // after refinement, or the AMG result is not used
// PCG's tolerance and the refinement target: 1e-11 took 43 iterations on the 1M sheet, where
// 1e-12 took 48 and 1e-10 needed a refinement step (88); the fingerprint agreed with CHOLMOD's
// to 5e-10.
constexpr double kAmgTargetResidual = 1e-11;
SolverChoice chooseSolver(SolverKind requested, long unknowns);

class SpdSolver {
 public:
  explicit SpdSolver(Ordering ordering = Ordering::Amd, SolverChoice method = {});
  ~SpdSolver();
  SpdSolver(const SpdSolver&) = delete;
  SpdSolver& operator=(const SpdSolver&) = delete;

  // Analyzes and factorizes A (lower triangle used). Throws InternalError if A is not
  // positive definite.
  void factorize(const Eigen::SparseMatrix<double>& A);
  // Factorizes a matrix with the sparsity pattern of the last factorize() call, reusing its
  // symbolic analysis (ordering and supernodes): iterative methods that change only the
  // values pay the numeric factorization alone. Throws InternalError if A is not positive
  // definite (the previous factor is then unusable).
  void refactorize(const Eigen::SparseMatrix<double>& A);
  // Solves A x = b; residual receives the final relative residual. May switch an
  // automatic AMG choice to CHOLMOD (see above); choice() then says so.
  Eigen::VectorXd solve(const Eigen::VectorXd& b, double* residual = nullptr);

  std::string name() const;          // "cholmod-supernodal", "eigen-simplicial-ldlt" or "hypre-boomeramg-pcg"
  std::string ordering() const;      // what ran ("none" for AMG)
  const SolverChoice& choice() const { return choice_; }
  long iterations() const { return iterations_; }  // AMG: PCG iterations over all solves
  double analyzeSeconds() const { return analyze_s_; }
  double factorSeconds() const { return factor_s_; }
  long factorNonzeros() const { return factor_nnz_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Ordering ordering_;
  SolverChoice choice_;
  long iterations_ = 0;
  void directFactorize(const Eigen::SparseMatrix<double>& A);
  Eigen::VectorXd inverse(const Eigen::VectorXd& r);
  const Eigen::SparseMatrix<double>* A_ = nullptr;
  double analyze_s_ = 0, factor_s_ = 0;
  long factor_nnz_ = 0;
};

}  // namespace slitmap
