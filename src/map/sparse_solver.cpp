#include "slitmap/map/sparse_solver.h"

#include <dlfcn.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "slitmap/map/amg_pcg.h"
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

SolverKind parseSolverKind(const std::string& name) {
  if (name == "auto") return SolverKind::Auto;
  if (name == "cholmod") return SolverKind::Cholmod;
  if (name == "amg") return SolverKind::Amg;
  throw InputError("--solver: unknown solver '" + name + "' (expected auto, cholmod or amg)");
}

std::string solverKindName(SolverKind k) {
  switch (k) {
    case SolverKind::Auto: return "auto";
    case SolverKind::Cholmod: return "cholmod";
    case SolverKind::Amg: return "amg";
  }
  return "?";
}

namespace {
// MemTotal from /proc/meminfo in bytes (0 when unknown). The machine's memory, not what
// is free right now: the choice, and so the output, must not depend on the machine's load.
double availableMemoryBytes() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemTotal:") return kb * 1024.0;
  return 0;
}

// Bytes of an AMD-ordered supernodal Cholesky factor of a surface-mesh Laplacian with n
// unknowns: nnz(L) ~ 3.6 n log2 n (CHOLMOD's lnz on the 1M-triangle benchmark sheet: 33.4M
// for 495k unknowns; nested dissection's bound for planar graphs is O(n log n)), 8 bytes
// per value plus a quarter for CHOLMOD's workspace and indices.
double choleskyBytesEstimate(long n) { return n > 1 ? 1.25 * 8.0 * 3.6 * double(n) * std::log2(double(n)) : 0; }
}  // namespace

SolverChoice chooseSolver(SolverKind requested, long unknowns) {
  SolverChoice c;
  char buf[256];
  if (requested == SolverKind::Cholmod) {
    c.kind = SolverKind::Cholmod;
    c.automatic = false;
    c.reason = "asked for (--solver cholmod)";
    return c;
  }
  if (requested == SolverKind::Amg) {
    if (!AmgPcg::available())
      throw InputError("--solver amg: this slitmap was built without hypre (install libhypre-dev and rebuild)");
    c.kind = SolverKind::Amg;
    c.automatic = false;
    c.reason = "asked for (--solver amg)";
    return c;
  }
  c.automatic = true;
  if (!AmgPcg::available()) {
    c.kind = SolverKind::Cholmod;
    c.reason = "built without hypre: the direct solver is the only one";
    return c;
  }
  if (unknowns >= kAmgUnknowns) {
    std::snprintf(buf, sizeof buf, "%ld unknowns >= %ld, where AMG-PCG is faster than the factorization", unknowns,
                  kAmgUnknowns);
    c.kind = SolverKind::Amg;
    c.reason = buf;
    return c;
  }
  const double need = choleskyBytesEstimate(unknowns), have = availableMemoryBytes();
  if (have > 0 && need > 0.5 * have) {
    std::snprintf(buf, sizeof buf, "the Cholesky factor (~%.0f MB) would take over half the machine's memory (%.0f MB)",
                  need / 1048576.0, have / 1048576.0);
    c.kind = SolverKind::Amg;
    c.reason = buf;
    return c;
  }
  std::snprintf(buf, sizeof buf, "%ld unknowns < %ld, where the factorization is faster", unknowns, kAmgUnknowns);
  c.kind = SolverKind::Cholmod;
  c.reason = buf;
  return c;
}

struct SpdSolver::Impl {
  AmgPcg amg;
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

SpdSolver::SpdSolver(Ordering ordering, SolverChoice method)
    : impl_(new Impl), ordering_(ordering), choice_(std::move(method)) {
  if (choice_.kind == SolverKind::Auto) choice_.kind = SolverKind::Cholmod;
  pinBlasThreads();
}
SpdSolver::~SpdSolver() = default;

std::string SpdSolver::name() const {
  if (choice_.kind == SolverKind::Amg) return "hypre-boomeramg-pcg";
#ifdef SLITMAP_HAVE_CHOLMOD
  return "cholmod-supernodal";
#else
  return "eigen-simplicial-ldlt";
#endif
}

std::string SpdSolver::ordering() const {
  if (choice_.kind == SolverKind::Amg) return "none";
#ifdef SLITMAP_HAVE_CHOLMOD
  return orderingName(ordering_);
#else
  return "amd";  // Eigen's AMD
#endif
}

void SpdSolver::factorize(const Eigen::SparseMatrix<double>& A) {
  A_ = &A;
  if (choice_.kind == SolverKind::Amg) {
    try {
      impl_->amg.setup(A);
      factor_s_ = impl_->amg.setupSeconds();
      factor_nnz_ = 0;
      return;
    } catch (const InternalError& e) {
      // MPI that cannot start here, or hypre refusing the matrix: an automatic choice goes
      // on with the direct solver and says so.
      if (!choice_.automatic) throw;
      impl_->amg.release();
      choice_.kind = SolverKind::Cholmod;
      choice_.reason += std::string("; the AMG setup failed (") + e.what() + "), so CHOLMOD was used";
    }
  }
  directFactorize(A);
}

void SpdSolver::directFactorize(const Eigen::SparseMatrix<double>& A) {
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
  if (choice_.kind == SolverKind::Amg) {
    const double before = factor_s_;
    impl_->amg.setup(A);
    factor_s_ = before + impl_->amg.setupSeconds();
    return;
  }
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

// One application of the method's inverse: the factor, or PCG to kAmgTargetResidual from zero.
Eigen::VectorXd SpdSolver::inverse(const Eigen::VectorXd& r) {
  if (choice_.kind == SolverKind::Amg) {
    int it = 0;
    Eigen::VectorXd x = impl_->amg.solve(r, kAmgTargetResidual, choice_.max_iterations, &it);
    iterations_ += it;
    return x;
  }
#ifdef SLITMAP_HAVE_CHOLMOD
  return impl_->llt.solve(r);
#else
  return impl_->ldlt.solve(r);
#endif
}

Eigen::VectorXd SpdSolver::solve(const Eigen::VectorXd& b, double* residual) {
  if (!A_) throw InternalError("SpdSolver::solve before factorize");
  const Eigen::SparseMatrix<double>& A = *A_;
  auto apply = [&](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    // A holds the lower triangle only.
    return A.selfadjointView<Eigen::Lower>() * x;
  };
  const double bn = b.norm();
  const long iterations_before = iterations_;
  Eigen::VectorXd x;
  double rel = 0;
  std::string failure;
  try {
    x = inverse(b);
    if (!x.allFinite()) throw InternalError("sparse solve produced NaN or infinite values");
    rel = bn > 0 ? (b - apply(x)).norm() / bn : 0;
    const double target = choice_.kind == SolverKind::Amg ? kAmgTargetResidual : 1e-12;
    for (int it = 0; it < 3 && rel > target; ++it) {
      Eigen::VectorXd x2 = x + inverse(b - apply(x));
      const double rel2 = (b - apply(x2)).norm() / bn;
      if (!(rel2 < rel)) break;
      x.swap(x2);
      rel = rel2;
    }
  } catch (const InternalError& e) {
    if (choice_.kind != SolverKind::Amg) throw;
    failure = e.what();
  }
  if (choice_.kind == SolverKind::Amg && (!failure.empty() || !(rel <= kAmgAcceptResidual))) {
    char buf[200];
    if (failure.empty())
      std::snprintf(buf, sizeof buf, "AMG-PCG reached only %.1e relative residual (%ld iterations)", rel,
                    iterations_ - iterations_before);
    else
      std::snprintf(buf, sizeof buf, "AMG-PCG failed: %s", failure.c_str());
    if (!choice_.automatic) throw InternalError(std::string(buf) + "; --solver cholmod solves this system directly");
    // Automatic choice: the direct method instead, reported as such. The AMG hierarchy is
    // released first: memory may be why AMG was chosen.
    choice_.kind = SolverKind::Cholmod;
    choice_.reason += std::string("; ") + buf + ", so CHOLMOD was used";
    iterations_ = 0;
    impl_->amg.release();
    const double amg_seconds = factor_s_;
    directFactorize(A);
    factor_s_ += amg_seconds;
    return solve(b, residual);
  }
  if (residual) *residual = rel;
  return x;
}

}  // namespace slitmap
