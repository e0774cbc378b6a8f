// hypre BoomerAMG + PCG behind AmgPcg (see amg_pcg.h for what and why).
//
// Settings, measured on the benchmark sheets' cotan Laplacians (0.5M and 2M unknowns, this
// VM, issue 11): HMIS coarsening (10) with extended+i interpolation (6) truncated to 4
// entries, strong threshold 0.25 (the 2-D value), aggressive coarsening on the first level,
// one hybrid symmetric Gauss-Seidel sweep (6) down and up. At 2M unknowns: setup 3.5 s and
// 2 x 25 iterations (3.6 s a solve) to 1e-12 (the code stops at 1e-11, kAmgTargetResidual:
// 2 x ~22); without aggressive coarsening the setup took
// 6.0 s for 2 x 14 iterations of the same total; PMIS, Chebyshev smoothing and 2-entry
// truncation were no better.
#include "slitmap/map/amg_pcg.h"

#include <chrono>
#include <mutex>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "slitmap/util/error.h"

#ifdef SLITMAP_HAVE_HYPRE
#include <HYPRE.h>
#include <HYPRE_krylov.h>
#include <HYPRE_parcsr_ls.h>
#include <HYPRE_utilities.h>
#include <_hypre_parcsr_mv.h>  // hypre_ParCSRMatrix, filled directly (fullSymmetricParCsr)
#include <mpi.h>
#endif

namespace slitmap {

#ifdef SLITMAP_HAVE_HYPRE

namespace {

// MPI as a singleton, once per process; finalized at exit unless the host program
// (an MPI application embedding slitmap) initialized it itself.
void ensureMpi() {
  // Run once; a failure is remembered (MPI_Init may not be called twice).
  static const std::string failure = []() -> std::string {
    int initialized = 0;
    MPI_Initialized(&initialized);
    if (!initialized) {
      // One rank talks only to itself: the "self" transport and the ob1 messaging layer
      // start in 0.12 s where Open MPI's default probing takes 0.33 s (measured here).
      setenv("OMPI_MCA_pml", "ob1", 0);
      setenv("OMPI_MCA_btl", "self", 0);
      int provided = 0;
      if (MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided) != MPI_SUCCESS)
        return "the AMG solver could not start MPI (hypre needs it, even on one process)";
      std::atexit([] {
        int finalized = 0;
        MPI_Finalized(&finalized);
        if (!finalized) MPI_Finalize();
      });
      if (provided < MPI_THREAD_SERIALIZED) return "this MPI cannot be called from more than one thread";
    } else {
      int provided = 0;
      MPI_Query_thread(&provided);
      if (provided < MPI_THREAD_SERIALIZED)
        return "the host program's MPI was started without MPI_THREAD_SERIALIZED support";
    }
    HYPRE_Init();
    return "";
  }();
  if (!failure.empty()) throw InternalError(failure);
}

void check(HYPRE_Int err, const char* what) {
  if (err != 0 && !HYPRE_CheckError(err, HYPRE_ERROR_CONV)) {
    char msg[256] = {0};
    HYPRE_DescribeError(err, msg);
    HYPRE_ClearAllErrors();
    throw InternalError(std::string("hypre ") + what + " failed: " + msg);
  }
  HYPRE_ClearAllErrors();
}

// hypre calls from any thread, one at a time (MPI_THREAD_SERIALIZED): the Python module
// may map on several threads at once.
std::mutex& hypreMutex() {
  static std::mutex m;
  return m;
}

double seconds(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
}

}  // namespace

struct AmgPcg::Impl {
  hypre_ParCSRMatrix* A = nullptr;
  HYPRE_Solver amg = nullptr, pcg = nullptr;
  HYPRE_Int n = 0;
  void release() {
    if (pcg) HYPRE_ParCSRPCGDestroy(pcg);
    if (amg) HYPRE_BoomerAMGDestroy(amg);
    if (A) hypre_ParCSRMatrixDestroy(A);
    pcg = amg = nullptr;
    A = nullptr;
  }
  ~Impl() {
    std::lock_guard<std::mutex> lock(hypreMutex());
    release();
  }
};

bool AmgPcg::available() { return true; }

void AmgPcg::release() {
  std::lock_guard<std::mutex> lock(hypreMutex());
  impl_->release();
}

AmgPcg::AmgPcg() : impl_(new Impl) {}
AmgPcg::~AmgPcg() = default;

namespace {
// An IJ vector of length n holding x (or zeros).
HYPRE_IJVector makeVector(HYPRE_Int n, const double* x, const std::vector<HYPRE_BigInt>& rows) {
  HYPRE_IJVector v = nullptr;
  check(HYPRE_IJVectorCreate(MPI_COMM_SELF, 0, n - 1, &v), "vector create");
  HYPRE_IJVectorSetObjectType(v, HYPRE_PARCSR);
  HYPRE_IJVectorInitialize(v);
  if (x) {
    HYPRE_IJVectorSetValues(v, n, rows.data(), x);
  } else {
    const std::vector<double> zero(size_t(n), 0.0);
    HYPRE_IJVectorSetValues(v, n, rows.data(), zero.data());
  }
  const HYPRE_Int err = HYPRE_IJVectorAssemble(v);
  if (err) HYPRE_IJVectorDestroy(v);
  check(err, "vector assembly");
  return v;
}
}  // namespace

namespace {
// hypre's matrix, filled directly from the lower triangle: every row in full, its diagonal
// first (BoomerAMG's smoothers read it there), on one rank (no off-processor part). Through
// the IJ interface the matrix was copied twice (a full symmetric Eigen copy, then hypre's
// assembly): 7.3 s of the setup at 20M triangles.
hypre_ParCSRMatrix* fullSymmetricParCsr(const Eigen::SparseMatrix<double>& L) {
  if (!L.isCompressed()) {
    Eigen::SparseMatrix<double> C = L;
    C.makeCompressed();
    return fullSymmetricParCsr(C);
  }
  const int n = int(L.rows());
  const int* op = L.outerIndexPtr();
  const int* ip = L.innerIndexPtr();
  const double* vp = L.valuePtr();
  std::vector<int> count(static_cast<size_t>(n), 1);  // the diagonal
  for (int c = 0; c < n; ++c)
    for (int k = op[c]; k < op[c + 1]; ++k)
      if (ip[k] != c) { ++count[size_t(c)]; ++count[size_t(ip[k])]; }
  long nnz = 0;
  for (int c : count) nnz += c;
  if (nnz > 2147483647L) throw InternalError("the AMG solver takes at most 2^31 matrix entries");
  HYPRE_BigInt starts[2] = {0, n};
  hypre_ParCSRMatrix* A = hypre_ParCSRMatrixCreate(MPI_COMM_SELF, n, n, starts, starts, 0, HYPRE_Int(nnz), 0);
  hypre_ParCSRMatrixInitialize(A);
  hypre_CSRMatrix* D = hypre_ParCSRMatrixDiag(A);
  HYPRE_Int* I = hypre_CSRMatrixI(D);
  HYPRE_Int* J = hypre_CSRMatrixJ(D);
  double* V = hypre_CSRMatrixData(D);
  I[0] = 0;
  for (int i = 0; i < n; ++i) I[i + 1] = I[i] + count[size_t(i)];
  std::vector<int> next(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    J[I[i]] = i;
    V[I[i]] = 0.0;
    next[size_t(i)] = I[i] + 1;
  }
  for (int c = 0; c < n; ++c)
    for (int k = op[c]; k < op[c + 1]; ++k) {
      const int r = ip[k];
      if (r == c) { V[I[c]] += vp[k]; continue; }
      J[next[size_t(c)]] = r;
      V[next[size_t(c)]++] = vp[k];
      J[next[size_t(r)]] = c;
      V[next[size_t(r)]++] = vp[k];
    }
  hypre_CSRMatrixSetRownnz(D);
  hypre_ParCSRMatrixSetNumNonzeros(A);
  hypre_ParCSRMatrixSetDNumNonzeros(A);
  hypre_MatvecCommPkgCreate(A);
  return A;
}
}  // namespace

void AmgPcg::setup(const Eigen::SparseMatrix<double>& A_lower) {
  static_assert(sizeof(HYPRE_BigInt) == sizeof(int) && sizeof(HYPRE_Int) == sizeof(int), "hypre built with 64-bit indices");
  std::lock_guard<std::mutex> lock(hypreMutex());
  ensureMpi();
  const auto t0 = std::chrono::steady_clock::now();
  impl_->release();
  const HYPRE_Int n = HYPRE_Int(A_lower.rows());
  impl_->n = n;
  impl_->A = fullSymmetricParCsr(A_lower);
  HYPRE_BoomerAMGCreate(&impl_->amg);
  HYPRE_BoomerAMGSetPrintLevel(impl_->amg, 0);
  HYPRE_BoomerAMGSetCoarsenType(impl_->amg, 10);  // HMIS
  HYPRE_BoomerAMGSetInterpType(impl_->amg, 6);    // extended+i
  HYPRE_BoomerAMGSetPMaxElmts(impl_->amg, 4);
  HYPRE_BoomerAMGSetStrongThreshold(impl_->amg, 0.25);
  HYPRE_BoomerAMGSetAggNumLevels(impl_->amg, 1);  // aggressive coarsening on the finest level
  HYPRE_BoomerAMGSetRelaxType(impl_->amg, 6);     // hybrid symmetric Gauss-Seidel
  HYPRE_BoomerAMGSetNumSweeps(impl_->amg, 1);
  HYPRE_BoomerAMGSetMaxIter(impl_->amg, 1);  // one V-cycle per preconditioner application
  HYPRE_BoomerAMGSetTol(impl_->amg, 0.0);
  HYPRE_ParCSRPCGCreate(MPI_COMM_SELF, &impl_->pcg);
  HYPRE_PCGSetTwoNorm(impl_->pcg, 1);
  HYPRE_PCGSetPrintLevel(impl_->pcg, 0);
  HYPRE_PCGSetPrecond(impl_->pcg, reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSolve),
                      reinterpret_cast<HYPRE_PtrToSolverFcn>(HYPRE_BoomerAMGSetup), impl_->amg);
  std::vector<HYPRE_BigInt> rows(static_cast<size_t>(n));
  for (HYPRE_Int i = 0; i < n; ++i) rows[size_t(i)] = i;
  HYPRE_IJVector b = makeVector(n, nullptr, rows), x = makeVector(n, nullptr, rows);
  HYPRE_ParVector pb = nullptr, px = nullptr;
  HYPRE_IJVectorGetObject(b, reinterpret_cast<void**>(&pb));
  HYPRE_IJVectorGetObject(x, reinterpret_cast<void**>(&px));
  const HYPRE_Int err = HYPRE_ParCSRPCGSetup(impl_->pcg, reinterpret_cast<HYPRE_ParCSRMatrix>(impl_->A), pb, px);
  HYPRE_IJVectorDestroy(b);
  HYPRE_IJVectorDestroy(x);
  check(err, "BoomerAMG setup");
  setup_s_ = seconds(t0);
}

Eigen::VectorXd AmgPcg::solve(const Eigen::VectorXd& b, double tolerance, int max_iterations, int* iterations) const {
  if (!impl_->pcg) throw InternalError("AmgPcg::solve before setup");
  std::lock_guard<std::mutex> lock(hypreMutex());
  const HYPRE_Int n = impl_->n;
  if (b.size() != n) throw InternalError("AmgPcg::solve: right-hand side of the wrong size");
  std::vector<HYPRE_BigInt> rows(static_cast<size_t>(n));
  for (HYPRE_Int i = 0; i < n; ++i) rows[size_t(i)] = i;
  HYPRE_IJVector hb = makeVector(n, b.data(), rows), hx = makeVector(n, nullptr, rows);
  HYPRE_ParVector pb = nullptr, px = nullptr;
  HYPRE_IJVectorGetObject(hb, reinterpret_cast<void**>(&pb));
  HYPRE_IJVectorGetObject(hx, reinterpret_cast<void**>(&px));
  HYPRE_PCGSetTol(impl_->pcg, tolerance);
  HYPRE_PCGSetMaxIter(impl_->pcg, max_iterations);
  const HYPRE_Int err = HYPRE_ParCSRPCGSolve(impl_->pcg, reinterpret_cast<HYPRE_ParCSRMatrix>(impl_->A), pb, px);
  Eigen::VectorXd x(n);
  HYPRE_IJVectorGetValues(hx, n, rows.data(), x.data());
  HYPRE_IJVectorDestroy(hb);
  HYPRE_IJVectorDestroy(hx);
  check(err, "PCG solve");  // not converging is not an error here: the caller checks the residual
  HYPRE_Int it = 0;
  HYPRE_PCGGetNumIterations(impl_->pcg, &it);
  if (iterations) *iterations = int(it);
  return x;
}

#else  // without hypre

struct AmgPcg::Impl {};
bool AmgPcg::available() { return false; }
AmgPcg::AmgPcg() : impl_(new Impl) {}
AmgPcg::~AmgPcg() = default;
void AmgPcg::setup(const Eigen::SparseMatrix<double>&) {
  throw InternalError("slitmap was built without hypre: the AMG solver is not available (use --solver cholmod)");
}
Eigen::VectorXd AmgPcg::solve(const Eigen::VectorXd&, double, int, int*) const {
  throw InternalError("slitmap was built without hypre");
}
void AmgPcg::release() {}

#endif

}  // namespace slitmap
