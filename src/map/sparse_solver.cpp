#include "slitmap/map/sparse_solver.h"

#include <dlfcn.h>

#include <chrono>
#include <cstdlib>

#include "slitmap/util/error.h"

#ifdef SLITMAP_HAVE_CHOLMOD
#include <Eigen/CholmodSupport>
#else
#include <Eigen/SparseCholesky>
#endif

namespace slitmap {

namespace {
double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}
}  // namespace

Ordering parseOrdering(const std::string& name) {
  if (name == "amd") return Ordering::Amd;
  if (name == "metis") return Ordering::Metis;
  if (name == "auto") return Ordering::Auto;
  throw InputError("--ordering: unknown ordering '" + name + "' (expected amd, metis or auto)");
}

std::string orderingName(Ordering o) {
  switch (o) {
    case Ordering::Amd: return "amd";
    case Ordering::Metis: return "metis";
    case Ordering::Auto: return "auto";
  }
  return "?";
}

struct SpdSolver::Impl {
#ifdef SLITMAP_HAVE_CHOLMOD
  Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower> llt;
#else
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt;
#endif
};

namespace {
// OpenBLAS on one thread unless the user chose (the CLI's single_thread_env.h says why:
// speed on two cores, and products whose rounding does not depend on the core count).
// Looked up at run time: the BLAS behind CHOLMOD is whichever the system's alternative is.
void pinBlasThreads() {
  static const bool done = [] {
    if (!std::getenv("OPENBLAS_NUM_THREADS"))
      if (void* f = dlsym(RTLD_DEFAULT, "openblas_set_num_threads")) reinterpret_cast<void (*)(int)>(f)(1);
    return true;
  }();
  (void)done;
}
}  // namespace

SpdSolver::SpdSolver(Ordering ordering) : impl_(new Impl), ordering_(ordering) { pinBlasThreads(); }
SpdSolver::~SpdSolver() = default;

std::string SpdSolver::name() const {
#ifdef SLITMAP_HAVE_CHOLMOD
  return "cholmod-supernodal";
#else
  return "eigen-simplicial-ldlt";
#endif
}

std::string SpdSolver::ordering() const {
#ifdef SLITMAP_HAVE_CHOLMOD
  return orderingName(ordering_);
#else
  return "amd";  // Eigen's AMD
#endif
}

void SpdSolver::factorize(const Eigen::SparseMatrix<double>& A) {
  A_ = &A;
  auto t0 = std::chrono::steady_clock::now();
#ifdef SLITMAP_HAVE_CHOLMOD
  auto& c = impl_->llt.cholmod();
  c.print = 0;  // failures are reported by the exceptions below, not on stderr
  if (ordering_ == Ordering::Amd) { c.nmethods = 1; c.method[0].ordering = CHOLMOD_AMD; c.postorder = 1; }
  else if (ordering_ == Ordering::Metis) { c.nmethods = 1; c.method[0].ordering = CHOLMOD_METIS; c.postorder = 1; }
  impl_->llt.analyzePattern(A);
  analyze_s_ = seconds(t0);
  t0 = std::chrono::steady_clock::now();
  impl_->llt.factorize(A);
  factor_s_ = seconds(t0);
  if (impl_->llt.info() != Eigen::Success)
    throw InternalError("sparse Cholesky factorization failed: the Laplacian system is not positive definite");
  factor_nnz_ = long(c.lnz);
#else
  impl_->ldlt.analyzePattern(A);
  analyze_s_ = seconds(t0);
  t0 = std::chrono::steady_clock::now();
  impl_->ldlt.factorize(A);
  factor_s_ = seconds(t0);
  if (impl_->ldlt.info() != Eigen::Success)
    throw InternalError("sparse LDLT factorization failed: the Laplacian system is singular");
  factor_nnz_ = long(impl_->ldlt.matrixL().nestedExpression().nonZeros());
#endif
}

void SpdSolver::refactorize(const Eigen::SparseMatrix<double>& A) {
  if (!A_) {
    factorize(A);
    return;
  }
  A_ = &A;
  const auto t0 = std::chrono::steady_clock::now();
#ifdef SLITMAP_HAVE_CHOLMOD
  impl_->llt.factorize(A);
  const bool ok = impl_->llt.info() == Eigen::Success;
#else
  impl_->ldlt.factorize(A);
  const bool ok = impl_->ldlt.info() == Eigen::Success;
#endif
  factor_s_ += seconds(t0);
  if (!ok) throw InternalError("sparse Cholesky refactorization failed: the system is not positive definite");
}

Eigen::VectorXd SpdSolver::solve(const Eigen::VectorXd& b, double* residual) const {
  if (!A_) throw InternalError("SpdSolver::solve before factorize");
  const Eigen::SparseMatrix<double>& A = *A_;
  auto apply = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    // A holds the lower triangle only.
    return A.selfadjointView<Eigen::Lower>() * x;
  };
  auto inv = [&](const Eigen::VectorXd& r) -> Eigen::VectorXd {
#ifdef SLITMAP_HAVE_CHOLMOD
    return impl_->llt.solve(r);
#else
    return impl_->ldlt.solve(r);
#endif
  };
  const double bn = b.norm();
  Eigen::VectorXd x = inv(b);
  if (!x.allFinite()) throw InternalError("sparse solve produced NaN or infinite values");
  double rel = bn > 0 ? (b - apply(x)).norm() / bn : 0;
  for (int it = 0; it < 3 && rel > 1e-12; ++it) {
    Eigen::VectorXd x2 = x + inv(b - apply(x));
    const double rel2 = (b - apply(x2)).norm() / bn;
    if (!(rel2 < rel)) break;
    x.swap(x2);
    rel = rel2;
  }
  if (residual) *residual = rel;
  return x;
}

}  // namespace slitmap
