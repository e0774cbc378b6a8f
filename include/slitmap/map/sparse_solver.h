// Sparse symmetric positive definite solves: CHOLMOD's supernodal Cholesky through Eigen's
// CholmodSupport (Eigen's SimplicialLDLT when slitmap is built without CHOLMOD). One
// factorization serves every right-hand side; each solve is checked by its relative
// residual ||Ax - b|| / ||b|| and improved by iterative refinement until it is at most
// 1e-12 (or stops improving), and the residual is reported, never assumed.
#pragma once

#include <Eigen/Sparse>
#include <memory>
#include <string>

namespace slitmap {

enum class Ordering { Amd, Metis, Auto };  // Auto: CHOLMOD's own choice (AMD, then METIS)

Ordering parseOrdering(const std::string& name);  // "amd", "metis", "auto"; throws InputError
std::string orderingName(Ordering o);

class SpdSolver {
 public:
  explicit SpdSolver(Ordering ordering = Ordering::Amd);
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
  // Solves A x = b; residual receives the final relative residual.
  Eigen::VectorXd solve(const Eigen::VectorXd& b, double* residual = nullptr) const;

  std::string name() const;          // "cholmod-supernodal" or "eigen-simplicial-ldlt"
  std::string ordering() const;      // what ran
  double analyzeSeconds() const { return analyze_s_; }
  double factorSeconds() const { return factor_s_; }
  long factorNonzeros() const { return factor_nnz_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  Ordering ordering_;
  const Eigen::SparseMatrix<double>* A_ = nullptr;
  double analyze_s_ = 0, factor_s_ = 0;
  long factor_nnz_ = 0;
};

}  // namespace slitmap
