// The two solver paths (sparse_solver.h): the automatic choice and its reasons, AMG-PCG
// against CHOLMOD on the same reduced Laplacian, the fallback of an automatic AMG choice
// that cannot reach its residual, and the compressed-column assembly against a triplet
// reference.
#include <gtest/gtest.h>

#include "map_fixture.h"
#include "slitmap/map/cotan_laplacian.h"
#include "slitmap/map/sparse_solver.h"
#include "slitmap/util/error.h"

using namespace slitmap;

namespace {

// The reduced Dirichlet Laplacian of a planar domain with three holes, each hole one
// unknown (as the slit map numbers them): interior vertices, then one column per loop
// except loop 0.
struct System {
  TriMesh mesh;
  std::vector<int> col;
  int n = 0;
  std::vector<double> ew;
};

System reducedSystem(double h) {
  System S;
  S.mesh = cleanMesh(makePlanarThreeHoles(h)).mesh;
  const auto topo = prepareTopology(S.mesh, {}, "test");
  std::vector<int> loop_of(S.mesh.n_vertices(), -1);
  for (size_t k = 0; k < topo.loops.size(); ++k)
    for (auto v : topo.loops[k].vertices) loop_of[size_t(v.idx())] = int(k);
  S.col.assign(S.mesh.n_vertices(), -1);
  for (size_t i = 0; i < loop_of.size(); ++i)
    if (loop_of[i] < 0) S.col[i] = S.n++;
  const int first_loop = S.n;
  S.n += int(topo.loops.size()) - 1;
  for (size_t i = 0; i < loop_of.size(); ++i)
    if (loop_of[i] > 0) S.col[i] = first_loop + loop_of[i] - 1;
  S.ew = edgeCotanWeights(S.mesh, halfedgeCotanWeights(S.mesh));
  return S;
}

}  // namespace

TEST(SolverChoice, AutoPicksByUnknownsAndSaysWhy) {
  const SolverChoice small = chooseSolver(SolverKind::Auto, 1000);
  EXPECT_EQ(small.kind, SolverKind::Cholmod);
  EXPECT_TRUE(small.automatic);
  EXPECT_NE(small.reason.find("1000 unknowns < "), std::string::npos) << small.reason;
  const SolverChoice large = chooseSolver(SolverKind::Auto, kAmgUnknowns);
  EXPECT_EQ(large.kind, SolverKind::Amg);
  EXPECT_NE(large.reason.find("AMG-PCG is faster"), std::string::npos) << large.reason;
  const SolverChoice asked = chooseSolver(SolverKind::Cholmod, 10 * kAmgUnknowns);
  EXPECT_EQ(asked.kind, SolverKind::Cholmod);
  EXPECT_FALSE(asked.automatic);
  EXPECT_EQ(chooseSolver(SolverKind::Amg, 10).kind, SolverKind::Amg);
  EXPECT_THROW(parseSolverKind("lu"), InputError);
  EXPECT_EQ(parseSolverKind("amg"), SolverKind::Amg);
}

TEST(SparseAssembly, CompressedColumnsEqualTheTripletSum) {
  const System S = reducedSystem(0.06);
  const Eigen::SparseMatrix<double> A = assembleReducedLaplacian(S.mesh, S.ew, S.col, S.n);
  std::vector<Eigen::Triplet<double>> t;
  for (auto e : S.mesh.edges()) {
    auto h = S.mesh.halfedge_handle(e, 0);
    const int i = S.col[size_t(S.mesh.from_vertex_handle(h).idx())], j = S.col[size_t(S.mesh.to_vertex_handle(h).idx())];
    if (i == j) continue;
    const double w = S.ew[size_t(e.idx())];
    if (i >= 0) t.emplace_back(i, i, w);
    if (j >= 0) t.emplace_back(j, j, w);
    if (i >= 0 && j >= 0) t.emplace_back(std::max(i, j), std::min(i, j), -w);
  }
  Eigen::SparseMatrix<double> R(S.n, S.n);
  R.setFromTriplets(t.begin(), t.end());
  ASSERT_EQ(A.rows(), R.rows());
  EXPECT_EQ(A.nonZeros(), R.nonZeros());
  // Bitwise: repeats are summed in the same (edge) order.
  EXPECT_EQ((Eigen::MatrixXd(A) - Eigen::MatrixXd(R)).cwiseAbs().maxCoeff(), 0.0);
  // Lower triangle only, rows sorted within each column, diagonal first.
  for (int c = 0; c < A.outerSize(); ++c) {
    int prev = -1;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, c); it; ++it) {
      EXPECT_GE(it.row(), c);
      EXPECT_GT(it.row(), prev);
      prev = it.row();
    }
  }
}

TEST(SparseSolver, AmgAgreesWithCholmodOnTheReducedLaplacian) {
  const System S = reducedSystem(0.03);
  const Eigen::SparseMatrix<double> A = assembleReducedLaplacian(S.mesh, S.ew, S.col, S.n);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(S.n);
  b[S.n - 2] = -2 * M_PI;  // the inner loop's flux, as for u
  SpdSolver direct(Ordering::Amd, chooseSolver(SolverKind::Cholmod, S.n));
  SpdSolver amg(Ordering::Amd, chooseSolver(SolverKind::Amg, S.n));
  direct.factorize(A);
  amg.factorize(A);
  double rd = 1, ra = 1;
  const Eigen::VectorXd xd = direct.solve(b, &rd), xa = amg.solve(b, &ra);
  EXPECT_EQ(amg.name(), "hypre-boomeramg-pcg");
  EXPECT_LE(rd, 1e-12);
  EXPECT_LE(ra, kAmgAcceptResidual);
  EXPECT_GT(amg.iterations(), 0);
  EXPECT_LT(amg.iterations(), 60);
  EXPECT_LE((xa - xd).lpNorm<Eigen::Infinity>() / xd.lpNorm<Eigen::Infinity>(), 1e-8);
}

TEST(SparseSolver, AutomaticAmgThatStallsFallsBackToCholmodAndAskedAmgFails) {
  const System S = reducedSystem(0.03);
  const Eigen::SparseMatrix<double> A = assembleReducedLaplacian(S.mesh, S.ew, S.col, S.n);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(S.n);
  SolverChoice starved = chooseSolver(SolverKind::Amg, S.n);
  starved.automatic = true;
  starved.max_iterations = 1;  // cannot reach 1e-10 with refinement's three more
  SpdSolver s(Ordering::Amd, starved);
  s.factorize(A);
  double r = 1;
  s.solve(b, &r);
  EXPECT_EQ(s.choice().kind, SolverKind::Cholmod);
  EXPECT_NE(s.choice().reason.find("so CHOLMOD was used"), std::string::npos) << s.choice().reason;
  EXPECT_LE(r, 1e-12);
  starved.automatic = false;
  SpdSolver asked(Ordering::Amd, starved);
  asked.factorize(A);
  EXPECT_THROW(asked.solve(b, &r), InternalError);
}
