// Slit map computation (see slit_map.h).
//
// One SPD system for both functions. Unknowns: the value at every interior vertex plus one
// value c_k per boundary loop other than gamma_0 (the loop is a single unknown, so u and v
// are exactly constant / exactly shifted on it). With P the map from unknowns to vertex
// values, the matrix is A = P^T L P, L the cotan Laplacian, gamma_0 eliminated.
//
// u: minimizes 1/2 u^T L u - sum_k Phi_k c_k, whose optimality conditions are
//    (Lu)_i = 0 at interior vertices and sum_{i in loop k} (Lu)_i = Phi_k: the discrete
//    flux of u through loop k. Phi_inner = -2 pi, Phi_slit = 0. Then u = 0 on gamma_0 and
//    the levels log rho, log rho_k come out of the solve (paper §3.1, eq. for f_k).
//
// v: the discrete conjugate. Along a boundary traversed with the surface on the left,
//    dv/ds = du/dn (Cauchy-Riemann), and the discrete flux (Lu)_i of boundary vertex i is
//    exactly the increment of the Crouzeix-Raviart conjugate of u (Polthier 2005) between
//    the midpoints of the two boundary edges at i. So the boundary values of v are
//    cumulative sums of (Lu)_i (vertex value = mean of its two edge-midpoint values),
//    known on gamma_0 and known up to a constant c_k on every other loop. Inside, v is
//    cotan-harmonic; the c_k follow from zero flux of v through each loop (du/dt = 0 on a
//    loop). The 2 pi jump across the cut enters as corner offsets k_{T,a} in {0, 1} on the
//    faces right of the cut: E(v) = 1/2 sum_T sum_ab w^T_ab (v_a + 2 pi k_a - v_b - 2 pi k_b)^2.
//    This is the same matrix A: v costs one more solve, no second factorization, and
//    needs no Hodge-star/wedge construction (paper §3.2-3.3).
#include "slitmap/map/slit_map.h"

#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>

#include "slitmap/map/cotan_laplacian.h"
#include "slitmap/util/error.h"

namespace slitmap {

namespace {

// A slit's two sides are told apart by u: the face on the left of boundary edge
// (q_j, q_j+1) has its third vertex below the slit level (u < level, the side where v must
// increase along the loop) or above it (v must decrease). The cumulative-flux data may
// disagree with that near the slit's ends, where the flux changes sign, and the edge's face
// would fold. When the sides form exactly two runs (the two sides of a segment), each
// disagreeing increment is replaced by a small one of the right sign and both runs are
// rescaled to a common total, so the slit closes; edges that agree keep their ratios.
void alignSlitWithSides(const TriMesh& M, const std::vector<double>& u, double level, const std::vector<VertexHandle>& q,
                        std::vector<double>& g) {
  const size_t L = q.size();
  std::vector<int> side(L);
  std::vector<double> delta(L);
  bool disagree = false;
  double mean_abs = 0;
  for (size_t j = 0; j < L; ++j) {
    auto h = M.find_halfedge(q[j], q[(j + 1) % L]);
    const double apex = u[size_t(M.to_vertex_handle(M.next_halfedge_handle(h)).idx())];
    side[j] = apex < level ? 1 : -1;
    delta[j] = (j + 1 < L ? g[j + 1] : g[0]) - g[j];
    mean_abs += std::abs(delta[j]) / double(L);
    disagree |= side[j] * delta[j] <= 0;
  }
  if (!disagree) return;
  int runs = 0;
  for (size_t j = 0; j < L; ++j) runs += side[j] != side[(j + 1) % L] ? 1 : 0;
  if (runs != 2) return;  // u itself is not two-sided here: nothing consistent to restore
  const double eps = 0.05 * mean_abs;
  double up = 0, down = 0;
  for (size_t j = 0; j < L; ++j) {
    if (side[j] * delta[j] < eps) delta[j] = side[j] * eps;
    (side[j] > 0 ? up : down) += std::abs(delta[j]);
  }
  const double target = 0.5 * (up + down);
  for (size_t j = 0; j < L; ++j) delta[j] *= target / (side[j] > 0 ? up : down);
  for (size_t j = 1; j < L; ++j) g[j] = g[j - 1] + delta[j - 1];
}

}  // namespace

double reduceAngle(double a) {
  const double two_pi = 2 * M_PI;
  double r = std::fmod(a, two_pi);
  if (r < 0) r += two_pi;
  if (r >= two_pi) r -= two_pi;
  return r;
}

namespace {

constexpr double kTwoPi = 2 * M_PI;

// The steps of computeSlitMap (Yin, Dai, Gu et al., section 4), in order.

// The loop choice: two different loops among at least two.
void checkLoopChoice(int n, const SlitMapOptions& opt, const std::string& file) {
  if (n < 2) throw InputError(fileMessage(file, "the slit map needs at least two boundary loops"));
  if (opt.outer < 0 || opt.outer >= n)
    throw InputError(fileMessage(file, "--outer " + std::to_string(opt.outer) + " is out of range (mesh has " +
                                           std::to_string(n) + " boundary loops, 0.." + std::to_string(n - 1) + ")"));
  if (opt.inner < 0 || opt.inner >= n)
    throw InputError(fileMessage(file, "--inner " + std::to_string(opt.inner) + " is out of range (mesh has " +
                                           std::to_string(n) + " boundary loops, 0.." + std::to_string(n - 1) + ")"));
  if (opt.outer == opt.inner)
    throw InputError(fileMessage(file, "--outer and --inner must name different boundary loops (both are " +
                                           std::to_string(opt.outer) + ")"));
}

// The unknowns of the reduced Laplacian: one per interior vertex, then one per loop other
// than gamma_outer (each loop is held at one level: Dirichlet on gamma_outer, the levels of
// the others are unknowns with zero or 2 pi flux).
struct Columns {
  std::vector<int> loop_of;   // per vertex: its loop, or -1
  std::vector<int> col;       // per vertex: its unknown, or -1 on gamma_outer
  std::vector<int> loop_col;  // per loop: its level's unknown, or -1 for gamma_outer
  int nc = 0;
};
Columns numberUnknowns(const TriMesh& M, const std::vector<BoundaryLoop>& loops, int outer) {
  const int n = int(loops.size());
  const size_t nv = M.n_vertices();
  Columns C;
  std::vector<int> loop_of(nv, -1);
  for (int k = 0; k < n; ++k)
    for (auto v : loops[size_t(k)].vertices) loop_of[size_t(v.idx())] = k;
  // Column of every vertex: interior vertices first, then one per non-outer loop.
  std::vector<int> col(nv, -1);
  int ni = 0;
  for (size_t i = 0; i < nv; ++i)
    if (loop_of[i] < 0) col[i] = ni++;
  std::vector<int> loop_col(size_t(n), -1);
  int nc = ni;
  for (int k = 0; k < n; ++k)
    if (k != outer) loop_col[size_t(k)] = nc++;
  for (size_t i = 0; i < nv; ++i)
    if (loop_of[i] >= 0) col[i] = loop_col[size_t(loop_of[i])];
  C.nc = nc;
  C.loop_of = std::move(loop_of);
  C.col = std::move(col);
  C.loop_col = std::move(loop_col);
  return C;
}

// u: harmonic, 0 on gamma_outer, flux 2 pi out of gamma_outer and into gamma_inner, zero
// flux through each slit. Returns the Laplacian of u per vertex (the flux density).
std::vector<double> solveU(const TriMesh& M, const std::vector<BoundaryLoop>& loops, const SlitMapOptions& opt,
                           const Columns& C, const std::vector<double>& ew, SpdSolver& solver, SlitMap& S) {
  const int n = int(loops.size());
  const size_t nv = M.n_vertices();
  const double two_pi = kTwoPi;
  Eigen::VectorXd b = Eigen::VectorXd::Zero(C.nc);
  b[C.loop_col[size_t(opt.inner)]] = -two_pi;
  Eigen::VectorXd xu = solver.solve(b, &S.residual_u);
  S.u.assign(nv, 0.0);
  for (size_t i = 0; i < nv; ++i)
    if (C.col[i] >= 0) S.u[i] = xu[C.col[i]];
  S.level.assign(size_t(n), 0.0);
  for (int k = 0; k < n; ++k)
    if (k != opt.outer) S.level[size_t(k)] = xu[C.loop_col[size_t(k)]];
  S.log_rho = S.level[size_t(opt.inner)];
  const std::vector<double> F = applyLaplacian(M, ew, S.u);
  S.flux.assign(size_t(n), 0.0);
  for (int k = 0; k < n; ++k)
    for (auto v : loops[size_t(k)].vertices) S.flux[size_t(k)] += F[size_t(v.idx())];
  for (int k = 0; k < n; ++k) {
    const double want = k == opt.outer ? two_pi : k == opt.inner ? -two_pi : 0.0;
    S.flux_error = std::max(S.flux_error, std::abs(S.flux[size_t(k)] - want));
  }
  return F;
}

// The cut path gamma_inner -> gamma_outer through interior vertices, and the corners on its
// high side (where v jumps by 2 pi).
void findCut(const TriMesh& M, const std::vector<BoundaryLoop>& loops, const SlitMapOptions& opt, const Columns& C,
             const std::string& file, SlitMap& S) {
  const size_t nv = M.n_vertices();
  {
    std::vector<char> is_target(nv, 0), passable(nv, 0);
    for (auto v : loops[size_t(opt.outer)].vertices) is_target[size_t(v.idx())] = 1;
    for (size_t i = 0; i < nv; ++i) passable[i] = C.loop_of[i] < 0;
    S.cut = shortestPath(M, loops[size_t(opt.inner)].vertices, is_target, passable);
    if (S.cut.empty())
      throw InputError(fileMessage(file, "no path through the interior joins the inner and the outer boundary loop"));
    for (size_t i = 0; i + 1 < S.cut.size(); ++i) S.cut_length += (M.point(S.cut[i + 1]) - M.point(S.cut[i])).norm();
  }
  S.on_cut_high_side.assign(M.n_halfedges(), 0);
  for (const auto& corners : cornersRightOfPath(M, S.cut))
    for (auto h : corners) S.on_cut_high_side[size_t(h.idx())] = 1;

  S.on_cut_high_side.assign(M.n_halfedges(), 0);
  for (const auto& corners : cornersRightOfPath(M, S.cut))
    for (auto h : corners) S.on_cut_high_side[size_t(h.idx())] = 1;
}

// v's boundary data d: along each loop, the integral of u's flux (the conjugate's
// boundary values), low-side values on the cut; slits aligned with their two sides.
std::vector<double> boundaryDataOfV(const TriMesh& M, const std::vector<BoundaryLoop>& loops,
                                    const SlitMapOptions& opt, const std::vector<double>& F, const SlitMap& S) {
  const int n = int(loops.size());
  const size_t nv = M.n_vertices();
  const double two_pi = kTwoPi;
  std::vector<double> d(nv, 0.0);
  for (int k = 0; k < n; ++k) {
    std::vector<VertexHandle> q = loops[size_t(k)].vertices;
    VertexHandle start = k == opt.inner ? S.cut.front() : k == opt.outer ? S.cut.back() : q.front();
    std::rotate(q.begin(), std::find(q.begin(), q.end(), start), q.end());
    double m_prev = 0;  // value at the midpoint of the edge entering q_j
    std::vector<double> g(q.size());
    for (size_t j = 0; j < q.size(); ++j) {
      const double f = F[size_t(q[j].idx())];
      g[j] = m_prev + 0.5 * f;
      m_prev += f;
    }
    const size_t L = g.size();
    if (S.role[size_t(k)] == LoopRole::Slit && L >= 3) alignSlitWithSides(M, S.u, S.level[size_t(k)], q, g);
    for (size_t j = 0; j < L; ++j) d[size_t(q[j].idx())] = g[j];
    const double f0 = F[size_t(q[0].idx())];
    if (k == opt.outer) {
      for (auto v : q) d[size_t(v.idx())] -= 0.5 * f0;  // v = 0 at the outer cut vertex
    } else if (k == opt.inner) {
      d[size_t(q[0].idx())] -= two_pi;  // low side of the cut at its inner end
    }
  }
  return d;
}

// v = d + the harmonic correction with the 2 pi corner jumps across the cut, one solve with
// the same factor; per corner (halfedge) values.
void solveV(const TriMesh& M, const std::vector<double>& hw, const std::vector<double>& ew, const Columns& C,
            const std::vector<double>& d, SpdSolver& solver, SlitMap& S, std::vector<double>& vt) {
  const size_t nv = M.n_vertices();
  const double two_pi = kTwoPi;
  std::vector<double> y = applyLaplacian(M, ew, d);
  for (auto f : M.faces()) {
    for (auto h : M.fh_range(f)) {
      if (!S.on_cut_high_side[size_t(h.idx())]) continue;
      // h: c -> a, next: a -> b, next(next): b -> c.
      auto hn = M.next_halfedge_handle(h);
      auto hnn = M.next_halfedge_handle(hn);
      const int a = M.to_vertex_handle(h).idx();
      const int bv = M.to_vertex_handle(hn).idx();
      const int c = M.to_vertex_handle(hnn).idx();
      if (!S.on_cut_high_side[size_t(hn.idx())]) {  // corner b is low
        const double w = hw[size_t(hn.idx())];
        y[size_t(a)] += two_pi * w;
        y[size_t(bv)] -= two_pi * w;
      }
      if (!S.on_cut_high_side[size_t(hnn.idx())]) {  // corner c is low
        const double w = hw[size_t(h.idx())];
        y[size_t(a)] += two_pi * w;
        y[size_t(c)] -= two_pi * w;
      }
    }
  }
  Eigen::VectorXd bv = Eigen::VectorXd::Zero(C.nc);
  for (size_t i = 0; i < nv; ++i)
    if (C.col[i] >= 0) bv[C.col[i]] -= y[i];
  Eigen::VectorXd xv = solver.solve(bv, &S.residual_v);
  for (size_t i = 0; i < nv; ++i) vt[i] = d[i] + (C.col[i] >= 0 ? xv[C.col[i]] : 0.0);
  S.v.assign(M.n_halfedges(), 0.0);
  for (auto h : M.halfedges())
    if (!M.is_boundary(h)) S.v[size_t(h.idx())] = vt[size_t(M.to_vertex_handle(h).idx())] + (S.on_cut_high_side[size_t(h.idx())] ? two_pi : 0.0);
}

// The range of v over each loop ([0, 2 pi] for gamma_outer and gamma_inner).
void loopRangesOfV(const std::vector<BoundaryLoop>& loops, const std::vector<double>& vt, SlitMap& S) {
  const int n = int(loops.size());
  const double two_pi = kTwoPi;
  S.v_min.assign(size_t(n), 0.0);
  S.v_max.assign(size_t(n), 0.0);
  for (int k = 0; k < n; ++k) {
    double lo = 1e300, hi = -1e300;
    for (auto v : loops[size_t(k)].vertices) {
      lo = std::min(lo, vt[size_t(v.idx())]);
      hi = std::max(hi, vt[size_t(v.idx())]);
    }
    if (S.role[size_t(k)] != LoopRole::Slit) { lo = 0; hi = two_pi; }
    S.v_min[size_t(k)] = lo;
    S.v_max[size_t(k)] = hi;
  }
}

}  // namespace

SlitMap computeSlitMap(const TriMesh& M, const std::vector<BoundaryLoop>& loops, const SlitMapOptions& opt,
                       Progress& progress, const std::string& file) {
  const int n = int(loops.size());
  checkLoopChoice(n, opt, file);
  SlitMap S;
  S.outer = opt.outer;
  S.inner = opt.inner;
  S.role.assign(size_t(n), LoopRole::Slit);
  S.role[size_t(opt.outer)] = LoopRole::Outer;
  S.role[size_t(opt.inner)] = LoopRole::Inner;

  progress.begin("assemble");
  const Columns C = numberUnknowns(M, loops, opt.outer);
  S.unknowns = C.nc;
  const std::vector<double> hw = halfedgeCotanWeights(M);
  const std::vector<double> ew = edgeCotanWeights(M, hw);
  const Eigen::SparseMatrix<double> A = assembleReducedLaplacian(M, ew, C.col, C.nc);

  progress.begin("factorize");
  SpdSolver solver(opt.ordering, chooseSolver(opt.solver, C.nc));
  solver.factorize(A);

  progress.begin("solve_u");
  const std::vector<double> F = solveU(M, loops, opt, C, ew, solver, S);
  if (!(S.log_rho < 0)) throw InternalError(fileMessage(file, "harmonic solve gave log rho >= 0"));
  progress.begin("cut");
  findCut(M, loops, opt, C, file, S);
  progress.begin("solve_v");
  const std::vector<double> d = boundaryDataOfV(M, loops, opt, F, S);
  std::vector<double> vt(M.n_vertices());
  solveV(M, hw, ew, C, d, solver, S, vt);
  loopRangesOfV(loops, vt, S);
  // What ran (an automatic AMG choice may have fallen back to CHOLMOD in a solve).
  S.solver = solver.name();
  S.ordering = solver.ordering();
  S.solver_reason = solver.choice().reason;
  S.factor_nonzeros = solver.factorNonzeros();
  S.iterations = solver.iterations();
  progress.end();
  return S;
}

namespace {

// The signed area of face f in the (u, v) domain, read per corner (the cut's jump included).
double domainDet(const TriMesh& M, const SlitMap& S, FaceHandle f) {
  Eigen::Vector2d q[3];
  int k = 0;
  for (auto h : M.fh_range(f)) q[k++] = Eigen::Vector2d(S.u[size_t(M.to_vertex_handle(h).idx())], S.v[size_t(h.idx())]);
  return (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[1] - q[0]).y() * (q[2] - q[0]).x();
}

// One guarded move of vertex p toward the average of its neighbours (untangleFolds);
// returns whether it moved.
bool moveTowardNeighbours(const TriMesh& M, const std::vector<char>& fixed, VertexHandle p, SlitMap& S) {
  auto det = [&](FaceHandle f) { return domainDet(M, S, f); };
  // Neighbour offsets relative to p, read face by face so the cut's 2 pi jump cancels.
  double du = 0, dv = 0;
  int n = 0;
  for (auto h : M.voh_range(p)) {
    if (M.is_boundary(h)) continue;
    const auto hp = M.prev_halfedge_handle(h);  // corner of p in face(h)
    du += S.u[size_t(M.to_vertex_handle(h).idx())] - S.u[size_t(p.idx())];
    dv += S.v[size_t(h.idx())] - S.v[size_t(hp.idx())];
    ++n;
  }
  if (n == 0) return false;
  du = fixed[size_t(p.idx())] ? 0.0 : du / n;  // boundary vertices slide along their level
  dv /= n;
  // Accept the step (or a half, quarter) only if the star does not get worse: the
  // number of flipped faces around p never grows, so folds never spread.
  auto star_flips = [&]() {
    int c = 0;
    for (auto f : M.vf_range(p)) c += det(f) < 0 ? 1 : 0;
    return c;
  };
  const int before = star_flips();
  double applied = 0;
  for (double t : {1.0, 0.5, 0.25}) {
    const double step = t - applied;
    S.u[size_t(p.idx())] += step * du;
    for (auto h : M.vih_range(p))
      if (!M.is_boundary(h)) S.v[size_t(h.idx())] += step * dv;
    applied = t;
    if (star_flips() <= before) break;
    if (t == 0.25) applied = -1;  // mark: revert
  }
  if (applied < 0) {
    S.u[size_t(p.idx())] -= 0.25 * du;
    for (auto h : M.vih_range(p))
      if (!M.is_boundary(h)) S.v[size_t(h.idx())] -= 0.25 * dv;
    return false;
  }
  return true;
}

}  // namespace

long untangleFolds(const TriMesh& M, const std::vector<BoundaryLoop>& loops, SlitMap& S, int max_iterations) {
  std::vector<char> fixed(M.n_vertices(), 0), moved(M.n_vertices(), 0), active(M.n_vertices(), 0);
  for (const auto& L : loops)
    for (auto v : L.vertices) fixed[size_t(v.idx())] = 1;
  auto det = [&](FaceHandle f) { return domainDet(M, S, f); };
  std::vector<VertexHandle> set;
  std::vector<FaceHandle> flipped;
  for (auto f : M.faces())
    if (det(f) < 0) flipped.push_back(f);
  std::vector<int> stamp(M.n_faces(), -1);
  for (int it = 0; it < max_iterations; ++it) {
    if (it > 0) {
      // Only faces around the moved set can have changed: rescan those.
      flipped.clear();
      for (auto p : set)
        for (auto f : M.vf_range(p))
          if (stamp[size_t(f.idx())] != it) {
            stamp[size_t(f.idx())] = it;
            if (det(f) < 0) flipped.push_back(f);
          }
    }
    if (flipped.empty()) break;
    for (auto f : flipped)
      for (auto v : M.fv_range(f))
        if (!active[size_t(v.idx())]) { active[size_t(v.idx())] = 1; set.push_back(v); }
    if (it > 0 && it % 10 == 0) {  // grow by one ring
      const size_t n = set.size();
      for (size_t i = 0; i < n; ++i)
        for (auto w : M.vv_range(set[i]))
          if (!fixed[size_t(w.idx())] && !active[size_t(w.idx())]) { active[size_t(w.idx())] = 1; set.push_back(w); }
    }
    for (int sweep = 0; sweep < 5; ++sweep)
      for (auto p : set) {
        if (moveTowardNeighbours(M, fixed, p, S)) moved[size_t(p.idx())] = 1;
      }
  }
  // Slit extents may have moved with their vertices.
  for (size_t k = 0; k < loops.size(); ++k) {
    if (S.role[k] != LoopRole::Slit) continue;
    double lo = 1e300, hi = -1e300;
    for (auto v : loops[k].vertices)
      for (auto h : M.vih_range(v))
        if (!M.is_boundary(h)) { lo = std::min(lo, S.v[size_t(h.idx())]); hi = std::max(hi, S.v[size_t(h.idx())]); }
    S.v_min[k] = lo;
    S.v_max[k] = hi;
  }
  long count = 0;
  for (char m : moved) count += m;
  return count;
}

std::vector<double> fingerprint(const SlitMap& S) {
  std::vector<double> fp{S.log_rho};
  bool first = true;
  double first_start = 0;
  for (size_t k = 0; k < S.role.size(); ++k) {
    if (S.role[k] != LoopRole::Slit) continue;
    fp.push_back(S.level[k]);
    fp.push_back(S.v_max[k] - S.v_min[k]);
    if (first) { first_start = S.v_min[k]; first = false; }
    else fp.push_back(reduceAngle(S.v_min[k] - first_start));
  }
  return fp;
}

std::vector<Eigen::Vector2d> parallelCoordinates(const TriMesh& M, const SlitMap& S) {
  std::vector<Eigen::Vector2d> out(M.n_halfedges(), Eigen::Vector2d::Zero());
  for (auto h : M.halfedges())
    if (!M.is_boundary(h)) out[size_t(h.idx())] = Eigen::Vector2d(S.u[size_t(M.to_vertex_handle(h).idx())], S.v[size_t(h.idx())]);
  return out;
}

std::vector<Eigen::Vector2d> circularCoordinates(const TriMesh& M, const SlitMap& S) {
  std::vector<Eigen::Vector2d> out = parallelCoordinates(M, S);
  for (auto& t : out) {
    const double r = std::exp(t.x());
    t = Eigen::Vector2d(r * std::cos(t.y()), r * std::sin(t.y()));
  }
  return out;
}

}  // namespace slitmap
