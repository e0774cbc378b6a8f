#include "slitmap/atlas/even_layout.h"

#include <algorithm>
#include <chrono>
#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "slitmap/util/error.h"
#include "slitmap/atlas/fold_untangle.h"
#include "slitmap/atlas/layout_coarsen.h"
#include "slitmap/map/sparse_solver.h"
#include "slitmap/atlas/uv_stretch.h"

namespace slitmap {

namespace {

constexpr double kMaxWeight2 = 1e9;  // cap of w^2: keeps the global system's conditioning bounded
constexpr double kPullWeight2 = 10;  // w^2 of the rigid pull on triangles outside the barrier
constexpr double kHomotopyEnergy = 1e9;  // start energies above this are solved along the metric homotopy
constexpr int kStageIterations = 8;      // iterations at most per intermediate stage
constexpr double kStageScale = 3;        // largest change of a face's reference size per stage
constexpr int kMaxStages = 40;
constexpr double kNewtonSwitch = 0.02;   // SLIM hands over to Newton below this relative decrease

// Closed-form singular values of a 2x2 matrix [[a, b], [c, d]]; s2 carries the sign of det.
struct Svd2 {
  double s1, s2;
};
inline Svd2 svd2(double a, double b, double c, double d) {
  const double E = 0.5 * (a + d), F = 0.5 * (a - d), G = 0.5 * (c + b), H = 0.5 * (c - b);
  const double Q = std::hypot(E, H), R = std::hypot(F, G);
  return {Q + R, Q - R};
}

struct Problem {
  const TriMesh& M;
  int nv = 0, nf = 0;
  std::vector<std::array<int, 3>> fv;     // corner vertices
  std::vector<std::array<int, 3>> fh;     // corner half-edges
  std::vector<std::array<double, 3>> off; // corner U offset in periods (0 or 1)
  std::vector<std::array<double, 6>> D;   // gradient operator rows (2 x 3), local frame
  std::vector<double> A;                  // surface areas
  double area = 0;
  std::vector<int> colX, colY;            // unknown per vertex, -1: held
  std::vector<char> slit_vertex;          // on a slit (its V is the slit's one unknown)
  int n = 0;                              // unknowns
  std::vector<std::array<int, 36>> pos;   // value index of local pair (l, m), -1 if none
  std::vector<std::vector<std::pair<int, int>>> vf;  // per vertex: (face, corner) around it
  Eigen::SparseMatrix<double> K;

  explicit Problem(const TriMesh& mesh) : M(mesh) {}
};

// Jacobian of face f for per-vertex X, Y and period a, through the gradient operator Dop
// (rows grad X, grad Y in the face's local frame).
inline void jacobian(const Problem& P, const std::array<double, 6>& D, int f, const std::vector<double>& X,
                     const std::vector<double>& Y, double a, double J[4]) {
  const auto& v = P.fv[size_t(f)];
  const auto& o = P.off[size_t(f)];
  const double x0 = X[size_t(v[0])] + a * o[0], x1 = X[size_t(v[1])] + a * o[1], x2 = X[size_t(v[2])] + a * o[2];
  const double y0 = Y[size_t(v[0])], y1 = Y[size_t(v[1])], y2 = Y[size_t(v[2])];
  J[0] = D[0] * x0 + D[1] * x1 + D[2] * x2;
  J[1] = D[3] * x0 + D[4] * x1 + D[5] * x2;
  J[2] = D[0] * y0 + D[1] * y1 + D[2] * y2;
  J[3] = D[3] * y0 + D[4] * y1 + D[5] * y2;
}

// Symmetric Dirichlet per unit surface area of the Jacobians through the operators Dop (which
// carry the reference scale); faces outside the barrier are pulled toward a rotation instead.
// Infinite if a barrier face is not positive.
double energy(const Problem& P, const std::vector<std::array<double, 6>>& Dop, const std::vector<double>& Aop,
              const std::vector<double>& X, const std::vector<double>& Y, double a, const std::vector<char>& in_barrier) {
  double e = 0;
  for (int f = 0; f < P.nf; ++f) {
    double J[4];
    jacobian(P, Dop[size_t(f)], f, X, Y, a, J);
    const Svd2 s = svd2(J[0], J[1], J[2], J[3]);
    if (in_barrier[size_t(f)]) {
      if (!(s.s2 > 0)) return std::numeric_limits<double>::infinity();
      e += Aop[size_t(f)] * (s.s1 * s.s1 + s.s2 * s.s2 + 1 / (s.s1 * s.s1) + 1 / (s.s2 * s.s2));
    } else {
      e += Aop[size_t(f)] * kPullWeight2 * ((s.s1 - 1) * (s.s1 - 1) + (s.s2 - 1) * (s.s2 - 1));
    }
  }
  double area = 0;
  for (double x : Aop) area += x;
  return e / area;
}

// Largest step s in (0, inf] along (dX, dY) before a barrier face's area reaches zero.
double maxStep(const Problem& P, const std::vector<double>& X, const std::vector<double>& Y,
               const std::vector<double>& dX, const std::vector<double>& dY, double a, const std::vector<char>& in_barrier) {
  double smax = std::numeric_limits<double>::infinity();
  for (int f = 0; f < P.nf; ++f) {
    if (!in_barrier[size_t(f)]) continue;
    const auto& v = P.fv[size_t(f)];
    const auto& o = P.off[size_t(f)];
    double px[3], py[3], qx[3], qy[3];
    for (int c = 0; c < 3; ++c) {
      px[c] = X[size_t(v[c])] + a * o[c];
      py[c] = Y[size_t(v[c])];
      qx[c] = dX[size_t(v[c])];
      qy[c] = dY[size_t(v[c])];
    }
    const double e1x = px[1] - px[0], e1y = py[1] - py[0], e2x = px[2] - px[0], e2y = py[2] - py[0];
    const double f1x = qx[1] - qx[0], f1y = qy[1] - qy[0], f2x = qx[2] - qx[0], f2y = qy[2] - qy[0];
    const double c0 = e1x * e2y - e1y * e2x;
    const double c1 = e1x * f2y - e1y * f2x + f1x * e2y - f1y * e2x;
    const double c2 = f1x * f2y - f1y * f2x;
    // smallest positive root of c0 + c1 s + c2 s^2 (c0 > 0)
    double root = std::numeric_limits<double>::infinity();
    if (std::abs(c2) <= 1e-14 * (std::abs(c1) + std::abs(c0))) {
      if (c1 < 0) root = -c0 / c1;
    } else {
      const double disc = c1 * c1 - 4 * c2 * c0;
      if (disc >= 0) {
        const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
        const double r1 = q / c2, r2 = q != 0 ? c0 / q : std::numeric_limits<double>::infinity();
        if (r1 > 0) root = std::min(root, r1);
        if (r2 > 0) root = std::min(root, r2);
      }
    }
    smax = std::min(smax, root);
  }
  return smax;
}

// Signed area (x2) of face f.
double faceDet(const Problem& P, int f, const std::vector<double>& X, const std::vector<double>& Y, double a) {
  const auto& v = P.fv[size_t(f)];
  const auto& o = P.off[size_t(f)];
  const double x0 = X[size_t(v[0])] + a * o[0], x1 = X[size_t(v[1])] + a * o[1], x2 = X[size_t(v[2])] + a * o[2];
  const double y0 = Y[size_t(v[0])], y1 = Y[size_t(v[1])], y2 = Y[size_t(v[2])];
  return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
}

// One guarded move of free vertex v (untangleLayout): toward the uniform average of its
// neighbours when that helps, else ascent on the smallest signed area of its faces.
void moveVertexToUntangle(const Problem& P, int v, std::vector<double>& X, std::vector<double>& Y, double a) {
  double cx = 0, cy = 0, w = 0;
  long nbad = 0;
  double mindet = std::numeric_limits<double>::infinity();
  for (auto [f, c] : P.vf[size_t(v)]) {
    const double d = faceDet(P, f, X, Y, a);
    nbad += d > 0 ? 0 : 1;
    mindet = std::min(mindet, d);
    const double oc = P.off[size_t(f)][size_t(c)];
    for (int k = 0; k < 3; ++k) {
      if (k == c) continue;
      const int u = P.fv[size_t(f)][size_t(k)];
      cx += X[size_t(u)] + a * (P.off[size_t(f)][size_t(k)] - oc);
      cy += Y[size_t(u)];
      w += 1;
    }
  }
  if (w == 0) return;
  const double x0 = X[size_t(v)], y0 = Y[size_t(v)];
  for (double step : {1.0, 0.5, 0.25}) {
    X[size_t(v)] = x0 + step * (cx / w - x0);
    Y[size_t(v)] = y0 + step * (cy / w - y0);
    long nb = 0;
    double md = std::numeric_limits<double>::infinity();
    for (auto [f, c] : P.vf[size_t(v)]) {
      const double d = faceDet(P, f, X, Y, a);
      nb += d > 0 ? 0 : 1;
      md = std::min(md, d);
    }
    if (nb < nbad || (nb == nbad && nb > 0 && md > mindet)) return;
  }
  X[size_t(v)] = x0, Y[size_t(v)] = y0;
  if (nbad > 0) {
    // Else raise the smallest signed area of its faces directly: each is linear in the
    // vertex's position (gradient perpendicular to the opposite edge), so a few
    // ascent steps on the minimum find the link's kernel when it is not empty.
    auto minDet = [&](int* arg) {
      double md = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < P.vf[size_t(v)].size(); ++i) {
        const double d = faceDet(P, P.vf[size_t(v)][i].first, X, Y, a);
        if (d < md) md = d, *arg = int(i);
      }
      return md;
    };
    int arg = 0;
    double md = minDet(&arg);
    double h = std::sqrt(std::abs(cx / w - x0) * std::abs(cx / w - x0) + std::abs(cy / w - y0) * std::abs(cy / w - y0)) + 1e-12;
    for (int step = 0; step < 40 && md <= 0 && h > 1e-14; ++step) {
      const auto [f, c] = P.vf[size_t(v)][size_t(arg)];
      const int i1 = P.fv[size_t(f)][size_t((c + 1) % 3)], i2 = P.fv[size_t(f)][size_t((c + 2) % 3)];
      const double oc = P.off[size_t(f)][size_t(c)];
      const double bx = X[size_t(i1)] + a * (P.off[size_t(f)][size_t((c + 1) % 3)] - oc), by = Y[size_t(i1)];
      const double qx = X[size_t(i2)] + a * (P.off[size_t(f)][size_t((c + 2) % 3)] - oc), qy = Y[size_t(i2)];
      double gx = by - qy, gy = qx - bx;
      const double gn = std::hypot(gx, gy);
      if (!(gn > 0)) break;
      gx /= gn, gy /= gn;
      const double px = X[size_t(v)], py = Y[size_t(v)];
      X[size_t(v)] = px + h * gx, Y[size_t(v)] = py + h * gy;
      int arg2 = 0;
      const double md2 = minDet(&arg2);
      if (md2 > md) md = md2, arg = arg2, h *= 1.5;
      else X[size_t(v)] = px, Y[size_t(v)] = py, h *= 0.5;
    }
    long nb = 0;
    for (auto [f, c] : P.vf[size_t(v)]) nb += faceDet(P, f, X, Y, a) > 0 ? 0 : 1;
    if (nb > nbad) X[size_t(v)] = x0, Y[size_t(v)] = y0;
  }
}

// Fallback after fold_untangle.h (which removed every start fold on the corpus) and, during
// the iterations, for faces still outside the barrier: guarded one-vertex moves in the
// current layout, as untangleFolds does in the domain: a free interior vertex of a
// non-positive face moves toward the uniform average of its neighbours (the step, or its
// half or quarter) when that lowers the count of non-positive faces around it, or keeps
// the count and raises their smallest signed area; failing that, it climbs the smallest
// signed area of its faces directly. The moved set grows by one ring every 10 sweeps.
// Measured: beetle's 4 folds go to 2, lato000's 8 to 4; folds that need several vertices
// to move together remain. Returns the non-positive faces left.
long untangleLayout(const Problem& P, std::vector<double>& X, std::vector<double>& Y, double a, int sweeps) {
  std::vector<char> active(size_t(P.nv), 0);
  auto bad = [&](int f) { return !(faceDet(P, f, X, Y, a) > 0); };
  auto mark = [&] {
    long n = 0;
    for (int f = 0; f < P.nf; ++f)
      if (bad(f)) {
        ++n;
        for (int c = 0; c < 3; ++c) active[size_t(P.fv[size_t(f)][size_t(c)])] = 1;
      }
    return n;
  };
  long left = mark();
  for (int sweep = 0; sweep < sweeps && left > 0; ++sweep) {
    if (sweep % 10 == 9) {  // grow by one ring
      std::vector<char> grown = active;
      for (int v = 0; v < P.nv; ++v)
        if (active[size_t(v)])
          for (auto [f, c] : P.vf[size_t(v)])
            for (int k = 0; k < 3; ++k) grown[size_t(P.fv[size_t(f)][size_t(k)])] = 1;
      active.swap(grown);
    }
    for (int v = 0; v < P.nv; ++v) {
      if (!active[size_t(v)] || P.colX[size_t(v)] < 0 || P.colY[size_t(v)] < 0 || P.slit_vertex[size_t(v)]) continue;
      moveVertexToUntangle(P, v, X, Y, a);
    }
    left = 0;
    for (int f = 0; f < P.nf; ++f) left += bad(f) ? 1 : 0;
  }
  return left;
}

// setup, 1: per face its vertices, corners, period offsets, surface area and gradient
// operator in a local orthonormal frame.
void setupFaces(Problem& P, const SlitMap& S) {
  const TriMesh& M = P.M;
  P.fv.resize(size_t(P.nf));
  P.fh.resize(size_t(P.nf));
  P.off.resize(size_t(P.nf));
  P.D.resize(size_t(P.nf));
  P.A.resize(size_t(P.nf));
  for (auto f : M.faces()) {
    const size_t fi = size_t(f.idx());
    int k = 0;
    Eigen::Vector3d p[3];
    for (auto h : M.fh_range(f)) {
      P.fh[fi][size_t(k)] = h.idx();
      P.fv[fi][size_t(k)] = M.to_vertex_handle(h).idx();
      P.off[fi][size_t(k)] = S.on_cut_high_side[size_t(h.idx())] ? 1.0 : 0.0;
      p[k] = toEigen(M.point(M.to_vertex_handle(h)));
      ++k;
    }
    const Eigen::Vector3d e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double l1 = e1.norm();
    const Eigen::Vector3d x = e1 / l1;
    const double q2x = e2.dot(x), q2y = x.cross(e2).norm();
    if (!(l1 > 0) || !(q2y > 0)) throw InternalError("even layout: a surface triangle has zero area");
    P.A[fi] = 0.5 * l1 * q2y;
    P.area += P.A[fi];
    // grad f = ((f1 - f0) / l1, (f2 - f0 - q2x (f1 - f0) / l1) / q2y)
    P.D[fi] = {-1 / l1, 1 / l1, 0, (q2x / l1 - 1) / q2y, -q2x / (l1 * q2y), 1 / q2y};
  }
}

// setup, 2: the unknowns: U of every vertex but one of gamma_0 (the period's translation);
// V of every interior vertex and one V per slit; gamma_0 and gamma_1 are held at V = 0 and 1.
void setupUnknowns(Problem& P, const SlitMap& S, const std::vector<BoundaryLoop>& loops) {
  P.colX.assign(size_t(P.nv), 0);
  P.colY.assign(size_t(P.nv), 0);
  P.slit_vertex.assign(size_t(P.nv), 0);
  std::vector<int> loop_of(size_t(P.nv), -1);
  for (size_t k = 0; k < loops.size(); ++k)
    for (auto v : loops[k].vertices) loop_of[size_t(v.idx())] = int(k);
  int n = 0;
  const int pinned = loops[size_t(S.outer)].vertices.front().idx();
  std::vector<int> slit_col(loops.size(), -1);
  for (int v = 0; v < P.nv; ++v) {
    P.colX[size_t(v)] = v == pinned ? -1 : n++;
    const int k = loop_of[size_t(v)];
    if (k < 0) P.colY[size_t(v)] = n++;
    else if (S.role[size_t(k)] != LoopRole::Slit) P.colY[size_t(v)] = -1;
    else {
      P.slit_vertex[size_t(v)] = 1;
      if (slit_col[size_t(k)] < 0) slit_col[size_t(k)] = n++;
      P.colY[size_t(v)] = slit_col[size_t(k)];
    }
  }
  P.n = n;
  P.vf.assign(size_t(P.nv), {});
  for (int f = 0; f < P.nf; ++f)
    for (int c = 0; c < 3; ++c) P.vf[size_t(P.fv[size_t(f)][size_t(c)])].emplace_back(f, c);
}

// setup, 3: the sparsity pattern of K (lower triangle) and, per face, where each local pair
// of unknowns lands in K's values.
void setupPattern(Problem& P) {
  const int n = P.n;
  auto colOf = [&](int f, int l) {
    const int v = P.fv[size_t(f)][size_t(l % 3)];
    return l < 3 ? P.colX[size_t(v)] : P.colY[size_t(v)];
  };
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(size_t(P.nf) * 21);
  for (int f = 0; f < P.nf; ++f)
    for (int l = 0; l < 6; ++l)
      for (int m = 0; m < 6; ++m) {
        const int r = colOf(f, l), c = colOf(f, m);
        if (r >= 0 && c >= 0 && r >= c) trip.emplace_back(r, c, 0.0);
      }
  P.K.resize(n, n);
  P.K.setFromTriplets(trip.begin(), trip.end());
  P.K.makeCompressed();
  trip.clear();
  trip.shrink_to_fit();
  P.pos.resize(size_t(P.nf));
  const int* outer = P.K.outerIndexPtr();
  const int* inner = P.K.innerIndexPtr();
  for (int f = 0; f < P.nf; ++f)
    for (int l = 0; l < 6; ++l)
      for (int m = 0; m < 6; ++m) {
        const int r = colOf(f, l), c = colOf(f, m);
        int& slot = P.pos[size_t(f)][size_t(l * 6 + m)];
        slot = -1;
        if (r >= 0 && c >= 0 && r >= c) slot = int(std::lower_bound(inner + outer[c], inner + outer[c + 1], r) - inner);
      }
}

void setup(Problem& P, const SlitMap& S, const std::vector<BoundaryLoop>& loops) {
  P.nv = int(P.M.n_vertices());
  P.nf = int(P.M.n_faces());
  setupFaces(P, S);
  setupUnknowns(P, S, loops);
  setupPattern(P);
}

}  // namespace

namespace {

// The steps of evenLayout, in order.

// The start's aspect: a = 2 pi / -log rho, the conformal rectangle's (or as fixed).
double startAspect(const EvenLayoutOptions& opt, double log_rho) {
  if (opt.square) return 1;
  if (opt.aspect > 0) return opt.aspect;
  const double a = 2 * M_PI / -log_rho;
  return opt.power_of_two ? std::exp2(std::round(std::log2(a))) : a;
}

// The start: the conformal map in texel-isotropic units (x = v a / 2 pi, y = u / log rho),
// with the levels exactly 0, 1 and each slit's own.
void conformalStart(const Problem& P, const SlitMap& S, const std::vector<BoundaryLoop>& loops, double a,
                    std::vector<double>& X, std::vector<double>& Y) {
  const double sx = a / (2 * M_PI), sy = 1 / S.log_rho;
  std::vector<char> seen(size_t(P.nv), 0);
  for (int f = 0; f < P.nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = P.fv[size_t(f)][size_t(c)];
      if (seen[size_t(v)]) continue;
      seen[size_t(v)] = 1;
      X[size_t(v)] = (S.v[size_t(P.fh[size_t(f)][size_t(c)])] - 2 * M_PI * P.off[size_t(f)][size_t(c)]) * sx;
      Y[size_t(v)] = S.u[size_t(v)] * sy;
    }
  for (size_t k = 0; k < loops.size(); ++k) {  // levels exactly 0, 1 and the slit's own
    const double lv = S.role[k] == LoopRole::Outer ? 0.0 : S.role[k] == LoopRole::Inner ? 1.0 : S.level[k] * sy;
    for (auto v : loops[k].vertices) Y[size_t(v.idx())] = lv;
  }
}

// Faces whose Jacobian became positive join the barrier (the symmetric Dirichlet term);
// returns how many stay outside.
long updateBarrier(const Problem& P, const std::vector<double>& X, const std::vector<double>& Y, double a,
                   std::vector<char>& in_barrier) {
  long excluded = 0;
  for (int f = 0; f < P.nf; ++f) {
    if (in_barrier[size_t(f)]) continue;
    double J[4];
    jacobian(P, P.D[size_t(f)], f, X, Y, a, J);
    const double det = J[0] * J[3] - J[1] * J[2];
    if (det > 0 && std::isfinite(det)) in_barrier[size_t(f)] = 1;
    else ++excluded;
  }
  return excluded;
}

// Folds and slivers of the start (fold_untangle.h), then SLIM's own local untangling of
// what is left.
void untangleStart(Problem& P, double a, std::vector<double>& X, std::vector<double>& Y, EvenLayoutResult& R) {
  FoldMesh fm;
  fm.tri = P.fv;
  fm.x_offset.resize(size_t(P.nf));
  for (int f = 0; f < P.nf; ++f)
    for (int c = 0; c < 3; ++c) fm.x_offset[size_t(f)][size_t(c)] = a * P.off[size_t(f)][size_t(c)];
  fm.grad_op = P.D;
  fm.area = P.A;
  fm.free_x.resize(size_t(P.nv));
  fm.free_y.resize(size_t(P.nv));
  for (int v = 0; v < P.nv; ++v) {
    fm.free_x[size_t(v)] = P.colX[size_t(v)] >= 0;
    fm.free_y[size_t(v)] = P.colY[size_t(v)] >= 0 && !P.slit_vertex[size_t(v)];
  }
  const UntangleResult u = untangleFolds2D(fm, X, Y);
  R.start_folds_untangled = u.folds_before - u.folds_after;
  R.start_slivers_untangled = u.slivers_before - u.slivers_after;
  R.untangle_iterations = u.lbfgs_iterations;
  if (u.folds_after > 0) untangleLayout(P, X, Y, a, 60);
}

// log lambda_T of the start per face: the start's own scale averaged over the face's
// vertices (so neighbouring references agree), relative to its mean.
std::vector<double> startLogScale(const Problem& P, const std::vector<double>& X, const std::vector<double>& Y,
                                  double a) {
  std::vector<double> log_scale(size_t(P.nf), 0.0);
  std::vector<double> lv(size_t(P.nv), 0.0), wv(size_t(P.nv), 0.0);
  for (int f = 0; f < P.nf; ++f) {
    const double d = 0.5 * faceDet(P, f, X, Y, a);
    if (!(d > 0)) continue;
    const double l = 0.5 * std::log(d / P.A[size_t(f)]);
    for (int c = 0; c < 3; ++c) lv[size_t(P.fv[size_t(f)][size_t(c)])] += l, wv[size_t(P.fv[size_t(f)][size_t(c)])] += 1;
  }
  double mean = 0, n = 0;
  for (int v = 0; v < P.nv; ++v)
    if (wv[size_t(v)] > 0) lv[size_t(v)] /= wv[size_t(v)], mean += lv[size_t(v)], n += 1;
  mean = n > 0 ? mean / n : 0;
  for (int f = 0; f < P.nf; ++f) {
    double l = 0, k = 0;
    for (int c = 0; c < 3; ++c) {
      const int v = P.fv[size_t(f)][size_t(c)];
      if (wv[size_t(v)] > 0) l += lv[size_t(v)], k += 1;
    }
    log_scale[size_t(f)] = k > 0 ? l / k - mean : 0.0;
  }
  return log_scale;
}

// The target metric of a homotopy stage: reference triangles scaled by s_T = lambda_T^(1 - beta)
// (header, "crushed starts"), operators Dref = D / (t s_T), weights Aref = A s_T^2, t the
// target scale of that metric.
struct StageMetric {
  const Problem& P;
  const std::vector<double>& log_scale;
  double surface_scale;
  double beta = 1;
  double t = 0;
  std::vector<std::array<double, 6>> Dref;
  std::vector<double> Aref;

  StageMetric(const Problem& p, const std::vector<double>& ls, double scale)
      : P(p), log_scale(ls), surface_scale(scale), Dref(size_t(p.nf)), Aref(p.A) {}
  void update(double a) {
    double area = 0;
    for (int f = 0; f < P.nf; ++f) {
      const double sc = beta < 1 ? std::exp((1 - beta) * log_scale[size_t(f)]) : 1.0;
      Aref[size_t(f)] = P.A[size_t(f)] * sc * sc;
      area += Aref[size_t(f)];
    }
    t = surface_scale * std::sqrt(a / area);
    for (int f = 0; f < P.nf; ++f) {
      const double sc = std::sqrt(Aref[size_t(f)] / P.A[size_t(f)]);
      for (int i = 0; i < 6; ++i) Dref[size_t(f)][size_t(i)] = P.D[size_t(f)][size_t(i)] / (t * sc);
    }
  }
};

// Texture efficiency of the layout, (sum A)^2 / (sum A L2(T)^2 * image area): the energy is
// minimized, but this is what the atlas is judged by, and the two need not peak together.
double layoutEfficiency(const Problem& P, const std::vector<double>& X, const std::vector<double>& Y, double a) {
  double l2 = 0;
  for (int f = 0; f < P.nf; ++f) {
    double J[4];
    jacobian(P, P.D[size_t(f)], f, X, Y, a, J);
    const double det = J[0] * J[3] - J[1] * J[2];
    if (!(det > 0)) return 0.0;
    l2 += P.A[size_t(f)] * 0.5 * (J[0] * J[0] + J[1] * J[1] + J[2] * J[2] + J[3] * J[3]) / (det * det);
  }
  return P.area * P.area / (l2 * a);
}

// The homotopy's stages beta_j: as many as it takes for each to ask at most a factor
// kStageScale of a face's size over the start's whole scale range, at most kMaxStages.
std::vector<double> homotopyStages(bool homotopy, const std::vector<double>& log_scale) {
  std::vector<double> stages{1.0};
  if (!homotopy) return stages;
  const auto [lo, hi] = std::minmax_element(log_scale.begin(), log_scale.end());
  const double range = *hi - *lo;
  const int J = std::clamp(int(std::ceil(range / std::log(kStageScale))), 2, kMaxStages);
  stages.clear();
  for (int j = 1; j <= J; ++j) stages.push_back(j == J ? 1.0 : double(j) / J);
  return stages;
}

// The image aspect in closed form from the L2 stretch (only while every face is in the
// barrier: L2 is finite); X is rescaled with it.
void updateAspect(const Problem& P, const EvenLayoutOptions& opt, std::vector<double>& X, const std::vector<double>& Y,
                  double& a) {
  double Sx = 0, Sy = 0;
  for (int f = 0; f < P.nf; ++f) {
    double J[4];
    jacobian(P, P.D[size_t(f)], f, X, Y, a, J);
    const double det = J[0] * J[3] - J[1] * J[2];
    Sx += P.A[size_t(f)] * (J[0] * J[0] + J[1] * J[1]) / (det * det);
    Sy += P.A[size_t(f)] * (J[2] * J[2] + J[3] * J[3]) / (det * det);
  }
  // at most 2x per update and an aspect within [1/16, 16]: a layout still crushed in
  // places would otherwise swing it by the crushed faces alone
  double alpha = std::clamp(std::sqrt(Sy / Sx), 0.5, 2.0);
  alpha = std::clamp(a * alpha, 1.0 / 16, 16.0) / a;
  if (opt.power_of_two) {
    const double lo = std::exp2(std::floor(std::log2(a * alpha))), hi = 2 * lo;
    auto g = [&](double al) { return al * Sx + Sy / al; };
    alpha = g(lo / a) <= g(hi / a) ? lo / a : hi / a;
  }
  if (std::isfinite(alpha) && std::abs(alpha - 1) > 1e-3) {
    for (double& x : X) x *= alpha;
    a *= alpha;
  }
}

// SLIM's local step for one face of Jacobian J: the closest rotation T (row-major) and the
// proxy's metric M = W^T W (m00, m01, m11), W = U diag(w) U^T with w_i^2 = (1 + s_i)(1 +
// s_i^2) / s_i^3 (header; capped at kMaxWeight2), U the left singular vectors; faces
// outside the barrier get the rigid pull kPullWeight2 instead.
struct LocalStep {
  double T[4];
  double M[3];
};
LocalStep slimLocalStep(const double J[4], bool in_barrier) {
  LocalStep L;
  const double theta = std::atan2(J[2] - J[1], J[0] + J[3]);
  L.T[0] = std::cos(theta), L.T[1] = -std::sin(theta), L.T[2] = std::sin(theta), L.T[3] = std::cos(theta);
  if (in_barrier) {
    const Svd2 s = svd2(J[0], J[1], J[2], J[3]);
    auto w2 = [](double x) { return std::min(kMaxWeight2, (1 + x) * (1 + x * x) / (x * x * x)); };
    const double w1 = w2(s.s1), w2v = w2(s.s2);
    // left singular vectors: eigenvectors of J J^T
    const double p = J[0] * J[0] + J[1] * J[1], q = J[0] * J[2] + J[1] * J[3], r = J[2] * J[2] + J[3] * J[3];
    const double phi = 0.5 * std::atan2(2 * q, p - r);
    const double c = std::cos(phi), sn = std::sin(phi);
    L.M[0] = w1 * c * c + w2v * sn * sn;
    L.M[1] = (w1 - w2v) * c * sn;
    L.M[2] = w1 * sn * sn + w2v * c * c;
  } else {
    L.M[0] = L.M[2] = kPullWeight2;
    L.M[1] = 0;
  }
  return L;
}

// SLIM's local step and the assembly of the proxy's normal equations K z = b (targets:
// rotations, the scale being in the reference operators).
void assembleProxy(Problem& P, const StageMetric& G, const std::vector<double>& X, const std::vector<double>& Y,
                   double a, const std::vector<char>& in_barrier, Eigen::VectorXd& b) {
  const auto& Dref = G.Dref;
  const auto& Aref = G.Aref;
  double* K = P.K.valuePtr();
  std::fill(K, K + P.K.nonZeros(), 0.0);
  b.setZero();
  for (int f = 0; f < P.nf; ++f) {
    const auto& D = Dref[size_t(f)];
    double J[4];
    jacobian(P, D, f, X, Y, a, J);
    const LocalStep L = slimLocalStep(J, in_barrier[size_t(f)]);
    const double* T = L.T;
    const double* Mw = L.M;
    const auto& v = P.fv[size_t(f)];
    const auto& o = P.off[size_t(f)];
    const double Af = Aref[size_t(f)];
    // D^T D (3 x 3) and D^T T_b (per row b of the target).
    double DtD[3][3], DtT[2][3];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) DtD[i][j] = D[size_t(i)] * D[size_t(j)] + D[size_t(3 + i)] * D[size_t(3 + j)];
      DtT[0][i] = D[size_t(i)] * T[0] + D[size_t(3 + i)] * T[1];
      DtT[1][i] = D[size_t(i)] * T[2] + D[size_t(3 + i)] * T[3];
    }
    auto m = [&](int ai, int bi) { return ai == bi ? (ai == 0 ? Mw[0] : Mw[2]) : Mw[1]; };
    // held values and offsets of the six local unknowns (X0..X2, Y0..Y2)
    double held[6];
    int col[6];
    for (int c = 0; c < 3; ++c) {
      const int vi = v[size_t(c)];
      col[c] = P.colX[size_t(vi)];
      col[3 + c] = P.colY[size_t(vi)];
      held[c] = (col[c] < 0 ? X[size_t(vi)] : 0.0) + a * o[size_t(c)];
      held[3 + c] = col[3 + c] < 0 ? Y[size_t(vi)] : 0.0;
    }
    const auto& pf = P.pos[size_t(f)];
    for (int l = 0; l < 6; ++l) {
      const int al = l / 3, cl = l % 3;
      double rhs = Af * (m(al, 0) * DtT[0][cl] + m(al, 1) * DtT[1][cl]);
      for (int mm = 0; mm < 6; ++mm) {
        const int am = mm / 3, cm = mm % 3;
        const double k = Af * m(al, am) * DtD[cl][cm];
        rhs -= k * held[mm];
        const int slot = pf[size_t(l * 6 + mm)];
        if (slot >= 0) K[slot] += k;
      }
      if (col[l] >= 0) b[col[l]] += rhs;
    }
  }
}

// The Hessian of f(J) = s1^2 + s2^2 + s1^-2 + s2^-2 (vec J row-major), its negative
// eigenvalues clamped to zero, from its analytic eigensystem (Smith, De Goes, Kim 2019,
// "Analytic eigensystems for isotropic distortion energies", §4, 2D): with J = U S V^T,
// the eigenvectors are U D1 V^T, U D2 V^T (scaling; eigenvalues f_ii = 2 + 6 s_i^-4),
// U [[0,-1],[1,0]] V^T / sqrt 2 (twist; (f_1 + f_2) / (s1 + s2) = 2 - 2 (s1^-3 + s2^-3) /
// (s1 + s2)) and U [[0,1],[1,0]] V^T / sqrt 2 (flip; (f_1 - f_2) / (s1 - s2) = 2 + 2 (s1^2 +
// s1 s2 + s2^2) / (s1 s2)^3, written without the difference). Checked against Eigen's
// numerical eigen-decomposition of the Hessian written out above assembleNewton: 1.5e-11
// relative on 50000 random Jacobians; it replaced that 4 x 4 iterative solve per face.
Eigen::Matrix4d projectedHessian(const double J[4]) {
  // closed-form SVD J = R(phi) diag(s1, s2) R(theta) (as svd2)
  const double E = 0.5 * (J[0] + J[3]), F = 0.5 * (J[0] - J[3]), G = 0.5 * (J[2] + J[1]), H = 0.5 * (J[2] - J[1]);
  const double s1 = std::hypot(E, H) + std::hypot(F, G), s2 = std::hypot(E, H) - std::hypot(F, G);
  const double a1 = std::atan2(G, F), a2 = std::atan2(H, E);
  const double th = 0.5 * (a2 - a1), ph = 0.5 * (a2 + a1);
  const double cu = std::cos(ph), su = std::sin(ph), cv = std::cos(th), sv = std::sin(th);
  Eigen::Matrix2d U, Vt;
  U << cu, -su, su, cu;
  Vt << cv, -sv, sv, cv;
  const double is1 = 1 / s1, is2 = 1 / s2;
  const double lam[4] = {2 + 6 * std::pow(is1, 4), 2 + 6 * std::pow(is2, 4),
                         2 - 2 * (is1 * is1 * is1 + is2 * is2 * is2) / (s1 + s2),
                         2 + 2 * (s1 * s1 + s1 * s2 + s2 * s2) * std::pow(is1 * is2, 3)};
  Eigen::Matrix2d modes[4];
  modes[0] << 1, 0, 0, 0;
  modes[1] << 0, 0, 0, 1;
  modes[2] << 0, -M_SQRT1_2, M_SQRT1_2, 0;
  modes[3] << 0, M_SQRT1_2, M_SQRT1_2, 0;
  Eigen::Matrix4d Hp = Eigen::Matrix4d::Zero();
  for (int k = 0; k < 4; ++k) {
    if (!(lam[k] > 0)) continue;
    const Eigen::Matrix2d Q = U * modes[k] * Vt;
    const Eigen::Vector4d q(Q(0, 0), Q(0, 1), Q(1, 0), Q(1, 1));
    Hp.noalias() += lam[k] * q * q.transpose();
  }
  return Hp;
}

// Projected Newton (Teran, Sifakis, Irving, Fedkiw 2005, "Robust quasistatic finite
// elements and flesh simulation", §4: each element's Hessian made positive semi-definite
// before assembly), used once every face is in the barrier. Per face, with I = |J|_F^2 and
// d = det J, the symmetric Dirichlet density is f(J) = s1^2 + s2^2 + s1^-2 + s2^-2 =
// I (1 + d^-2) (in 2D |J^-1|_F = |J|_F / |d|), so with c = dd/dJ (the cofactor):
//   grad f = 2 J (1 + d^-2) - 2 I d^-3 c,
//   hess f = 2 (1 + d^-2) Id - 4 d^-3 (J c^T + c J^T) + 6 I d^-4 c c^T - 2 I d^-3 dd^2/dJ^2.
// Its negative eigenvalues are clamped to zero (projectedHessian); the assembled
// system H delta = -g has SLIM's sparsity pattern, so the same symbolic analysis serves
// both. SLIM's proxy converges linearly and slowly near the optimum (measured: the bunny
// res2's efficiency still rises after 2000 iterations); Newton's steps converge faster there.
void assembleNewton(Problem& P, const StageMetric& G, const std::vector<double>& X, const std::vector<double>& Y,
                    double a, Eigen::VectorXd& b) {
  const auto& Dref = G.Dref;
  const auto& Aref = G.Aref;
  double* K = P.K.valuePtr();
  std::fill(K, K + P.K.nonZeros(), 0.0);
  b.setZero();
  for (int f = 0; f < P.nf; ++f) {
    const auto& D = Dref[size_t(f)];
    double J[4];
    jacobian(P, D, f, X, Y, a, J);
    const double I = J[0] * J[0] + J[1] * J[1] + J[2] * J[2] + J[3] * J[3];
    const double d = J[0] * J[3] - J[1] * J[2];
    const double c[4] = {J[3], -J[2], -J[1], J[0]};
    const double id2 = 1 / (d * d), id3 = id2 / d;
    Eigen::Vector4d g;
    for (int i = 0; i < 4; ++i) g[i] = 2 * J[i] * (1 + id2) - 2 * I * id3 * c[i];
    const Eigen::Matrix4d H = projectedHessian(J);
    // local unknowns (X0..X2, Y0..Y2): J = B u, B rows (D0 D1 D2 | 0), (D3 D4 D5 | 0), (0 | D0 D1 D2), (0 | D3 D4 D5)
    double Bc[6][4] = {};
    for (int k = 0; k < 3; ++k) {
      Bc[k][0] = D[size_t(k)], Bc[k][1] = D[size_t(3 + k)];
      Bc[3 + k][2] = D[size_t(k)], Bc[3 + k][3] = D[size_t(3 + k)];
    }
    const auto& v = P.fv[size_t(f)];
    int col[6];
    for (int k = 0; k < 3; ++k) col[k] = P.colX[size_t(v[size_t(k)])], col[3 + k] = P.colY[size_t(v[size_t(k)])];
    const double Af = Aref[size_t(f)];
    const auto& pf = P.pos[size_t(f)];
    double HB[4][6];
    for (int i = 0; i < 4; ++i)
      for (int m = 0; m < 6; ++m) {
        double acc = 0;
        for (int j = 0; j < 4; ++j) acc += H(i, j) * Bc[m][j];
        HB[i][m] = acc;
      }
    for (int l = 0; l < 6; ++l) {
      if (col[l] < 0) continue;
      double gl = 0;
      for (int i = 0; i < 4; ++i) gl += Bc[l][i] * g[i];
      b[col[l]] -= Af * gl;
      for (int m = 0; m < 6; ++m) {
        const int slot = pf[size_t(l * 6 + m)];
        if (slot < 0) continue;
        double k = 0;
        for (int i = 0; i < 4; ++i) k += Bc[l][i] * HB[i][m];
        K[slot] += Af * k;
      }
    }
  }
  // a tiny Tikhonov term: modes every face's clamped Hessian leaves flat stay solvable
  double diag_max = 0;
  for (int c = 0; c < P.n; ++c) diag_max = std::max(diag_max, std::abs(P.K.coeff(c, c)));
  for (int c = 0; c < P.n; ++c) P.K.coeffRef(c, c) += 1e-9 * diag_max;
}

// The global system K z = b, with the symbolic analysis of the first iteration reused for
// every later one (SLIM's proxy and Newton's Hessian share the pattern). A system whose
// weights span too many orders of magnitude can lose positive definiteness in floating
// point: false then.
bool solveSystem(const Problem& P, SpdSolver& solver, bool& factored, const Eigen::VectorXd& b, Eigen::VectorXd& z,
                 EvenLayoutResult& R) {
  double res = 0;
  try {
    if (!factored) solver.factorize(P.K);
    else solver.refactorize(P.K);
    factored = true;
    z = solver.solve(b, &res);
  } catch (const InternalError&) {
    return false;
  }
  if (!z.allFinite() || !(res < 1e-6)) return false;
  R.solve_residual = std::max(R.solve_residual, res);
  return true;
}

// The step (dX, dY) on the free unknowns: z - (X, Y) for SLIM's proxy (z: the positions it
// asks for), z itself for Newton (z: the step).
void stepFromSolution(const Problem& P, const Eigen::VectorXd& z, const std::vector<double>& X,
                      const std::vector<double>& Y, bool z_is_step, std::vector<double>& dX, std::vector<double>& dY) {
  for (int vi = 0; vi < P.nv; ++vi) {
    const int cx = P.colX[size_t(vi)], cy = P.colY[size_t(vi)];
    dX[size_t(vi)] = cx >= 0 ? z[cx] - (z_is_step ? 0.0 : X[size_t(vi)]) : 0.0;
    dY[size_t(vi)] = cy >= 0 ? z[cy] - (z_is_step ? 0.0 : Y[size_t(vi)]) : 0.0;
  }
}

// The solver state shared by the iterations: one symbolic analysis, right-hand side, solution.
struct GlobalSystem {
  SpdSolver solver{Ordering::Amd};
  bool factored = false;
  Eigen::VectorXd b, z;
  explicit GlobalSystem(int n) : b(n), z(n) {}
};

// One step direction (dX, dY): Newton's when asked and not failed before, else SLIM's (a
// failed Newton solve switches to SLIM for good). False: SLIM's system could not be solved.
bool stepDirection(Problem& P, const StageMetric& G, const std::vector<double>& X, const std::vector<double>& Y,
                   double a, const std::vector<char>& in_barrier, bool want_newton, bool& newton_failed,
                   GlobalSystem& S, std::vector<double>& dX, std::vector<double>& dY, EvenLayoutResult& R) {
  bool newton = want_newton && !newton_failed;
  if (newton) {
    assembleNewton(P, G, X, Y, a, S.b);
    if (solveSystem(P, S.solver, S.factored, S.b, S.z, R)) ++R.newton_iterations;
    else newton = false, newton_failed = true;
  }
  if (!newton) {
    assembleProxy(P, G, X, Y, a, in_barrier, S.b);
    if (!solveSystem(P, S.solver, S.factored, S.b, S.z, R)) return false;
  }
  stepFromSolution(P, S.z, X, Y, newton, dX, dY);
  return true;
}

// Line search: below 0.8 of the first inversion, then halve until the energy decreases
// below Eit; the accepted iterate is left in (Xt, Yt).
bool lineSearch(const Problem& P, const StageMetric& G, const std::vector<double>& X, const std::vector<double>& Y,
                const std::vector<double>& dX, const std::vector<double>& dY, double a,
                const std::vector<char>& in_barrier, double Eit, std::vector<double>& Xt, std::vector<double>& Yt) {
  const auto& Dref = G.Dref;
  const auto& Aref = G.Aref;
  double s = std::min(1.0, 0.8 * maxStep(P, X, Y, dX, dY, a, in_barrier));
  double Enew = Eit;
  bool moved = false;
  for (int tries = 0; tries < 40 && s > 0; ++tries, s *= 0.5) {
    for (int vi = 0; vi < P.nv; ++vi) {
      Xt[size_t(vi)] = X[size_t(vi)] + s * dX[size_t(vi)];
      Yt[size_t(vi)] = Y[size_t(vi)] + s * dY[size_t(vi)];
    }
    Enew = energy(P, Dref, Aref, Xt, Yt, a, in_barrier);
    if (Enew < Eit) {
      moved = true;
      break;
    }
  }
  return moved;
}

// The result: per-corner UVs (U = x / a + the corner's period offset, V = y), levels, flips.
void writeLayout(const TriMesh& M, const std::vector<BoundaryLoop>& loops, const Problem& P,
                 const std::vector<double>& X, const std::vector<double>& Y, double a, EvenLayoutResult& R) {
  R.uv.assign(M.n_halfedges(), Eigen::Vector2d::Zero());
  for (int f = 0; f < P.nf; ++f)
    for (int c = 0; c < 3; ++c) {
      const int v = P.fv[size_t(f)][size_t(c)];
      R.uv[size_t(P.fh[size_t(f)][size_t(c)])] = Eigen::Vector2d(X[size_t(v)] / a + P.off[size_t(f)][size_t(c)], Y[size_t(v)]);
    }
  R.level.assign(loops.size(), 0);
  for (size_t k = 0; k < loops.size(); ++k) R.level[k] = Y[size_t(loops[k].vertices.front().idx())];
  for (int f = 0; f < P.nf; ++f) {
    double J[4];
    jacobian(P, P.D[size_t(f)], f, X, Y, a, J);
    if (!(J[0] * J[3] - J[1] * J[2] > 0)) ++R.flipped;
  }
}

// Symmetric Dirichlet of one barrier face in the stage metric G (infinite if not positive).
double faceEnergy(const Problem& P, const StageMetric& G, int f, const std::vector<double>& X,
                  const std::vector<double>& Y, double a) {
  double J[4];
  jacobian(P, G.Dref[size_t(f)], f, X, Y, a, J);
  const Svd2 s = svd2(J[0], J[1], J[2], J[3]);
  if (!(s.s2 > 0)) return std::numeric_limits<double>::infinity();
  return G.Aref[size_t(f)] * (s.s1 * s.s1 + s.s2 * s.s2 + 1 / (s.s1 * s.s1) + 1 / (s.s2 * s.s2));
}

// One vertex's step of local relaxation: SLIM's proxy restricted to the vertex (its free
// coordinates; a 2 x 2 solve), then halving until its ring's energy decreases and no face of
// the ring flips. The smoother after prolongation: the coarse level's error is local
// (faces that straddle coarse triangles of very different Jacobians, next to slit ends).
void relaxVertex(const Problem& P, const StageMetric& G, int v, std::vector<double>& X, std::vector<double>& Y,
                 double a) {
  const bool fx = P.colX[size_t(v)] >= 0, fy = P.colY[size_t(v)] >= 0 && !P.slit_vertex[size_t(v)];
  if (!fx && !fy) return;
  double H[3] = {0, 0, 0}, g[2] = {0, 0}, E0 = 0;
  for (const auto& [f, c] : P.vf[size_t(v)]) {
    const auto& D = G.Dref[size_t(f)];
    double J[4];
    jacobian(P, D, f, X, Y, a, J);
    const Svd2 s = svd2(J[0], J[1], J[2], J[3]);
    if (!(s.s2 > 0)) return;  // flipped rings are the untangler's
    E0 += G.Aref[size_t(f)] * (s.s1 * s.s1 + s.s2 * s.s2 + 1 / (s.s1 * s.s1) + 1 / (s.s2 * s.s2));
    const LocalStep L = slimLocalStep(J, true);
    const double* T = L.T;
    const double m00 = L.M[0], m01 = L.M[1], m11 = L.M[2];
    const double gx0 = D[size_t(c)], gx1 = D[size_t(3 + c)], Af = G.Aref[size_t(f)];
    const double rx0 = J[0] - T[0], rx1 = J[1] - T[1], ry0 = J[2] - T[2], ry1 = J[3] - T[3];
    g[0] += Af * (gx0 * (m00 * rx0 + m01 * ry0) + gx1 * (m00 * rx1 + m01 * ry1));
    g[1] += Af * (gx0 * (m01 * rx0 + m11 * ry0) + gx1 * (m01 * rx1 + m11 * ry1));
    const double gg = Af * (gx0 * gx0 + gx1 * gx1);
    H[0] += gg * m00, H[1] += gg * m01, H[2] += gg * m11;
  }
  double dx = 0, dy = 0;
  if (fx && fy) {
    const double det = H[0] * H[2] - H[1] * H[1];
    if (!(det > 0)) return;
    dx = -(H[2] * g[0] - H[1] * g[1]) / det;
    dy = -(H[0] * g[1] - H[1] * g[0]) / det;
  } else if (fx) {
    dx = -g[0] / H[0];
  } else {
    dy = -g[1] / H[2];
  }
  if (!std::isfinite(dx) || !std::isfinite(dy)) return;
  const double x0 = X[size_t(v)], y0 = Y[size_t(v)];
  for (double st = 1; st > 1e-3; st *= 0.5) {
    X[size_t(v)] = x0 + st * dx, Y[size_t(v)] = y0 + st * dy;
    double E1 = 0;
    for (const auto& fc : P.vf[size_t(v)]) E1 += faceEnergy(P, G, fc.first, X, Y, a);
    if (E1 < E0) return;
  }
  X[size_t(v)] = x0, Y[size_t(v)] = y0;
}

// Local relaxation after prolongation: the vertices of faces whose texel-to-surface area
// ratio is far from the median (below 1/kRelaxRatio or above kRelaxRatio of it) and their
// rings, kRelaxSweeps Gauss-Seidel sweeps in index order (deterministic).
constexpr double kRelaxRatio = 8;
constexpr int kRelaxSweeps = 8;
long relaxOutliers(const Problem& P, const EvenLayoutOptions& opt, std::vector<double>& X, std::vector<double>& Y,
                   double a) {
  std::vector<double> ratio(size_t(P.nf));
  for (int f = 0; f < P.nf; ++f) ratio[size_t(f)] = faceDet(P, f, X, Y, a) / P.A[size_t(f)];
  std::vector<double> sorted = ratio;
  std::nth_element(sorted.begin(), sorted.begin() + P.nf / 2, sorted.end());
  const double med = sorted[size_t(P.nf / 2)];
  std::vector<char> pick(size_t(P.nv), 0);
  for (int f = 0; f < P.nf; ++f) {
    const double r = ratio[size_t(f)] / med;
    if (r > 1 / kRelaxRatio && r < kRelaxRatio) continue;
    for (int c = 0; c < 3; ++c)
      for (const auto& fc : P.vf[size_t(P.fv[size_t(f)][size_t(c)])])
        for (int k = 0; k < 3; ++k) pick[size_t(P.fv[size_t(fc.first)][size_t(k)])] = 1;
  }
  std::vector<int> verts;
  for (int v = 0; v < P.nv; ++v)
    if (pick[size_t(v)]) verts.push_back(v);
  const std::vector<double> no_scale(size_t(P.nf), 0.0);
  StageMetric G(P, no_scale, opt.surface_scale);
  G.update(a);
  for (int sweep = 0; sweep < kRelaxSweeps; ++sweep)
    for (int v : verts) relaxVertex(P, G, v, X, Y, a);
  return long(verts.size());
}

// Coarse to fine (layout_coarsen.h): the layout of the coarse domain, read off at the fine
// vertices, its few flips untangled, the faces far from the median texel density relaxed.
// False if the coarse level cannot be built or does not improve on its start, or the result
// keeps a flipped triangle (the caller then solves the mesh itself).
bool coarseToFine(const TriMesh& M, const SlitMap& S, const std::vector<BoundaryLoop>& loops,
                  const EvenLayoutOptions& opt, EvenLayoutResult& R) {
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  EvenLayoutResult::CoarseTiming T;
  auto t = Clock::now();
  CoarseDomain C;
  if (!coarsenDomain(M, S, loops, opt.coarse_faces, C)) return false;
  T.coarsen = since(t);
  t = Clock::now();
  EvenLayoutOptions co = opt;
  co.coarse_faces = 0;
  EvenLayoutResult RC = evenLayout(C.mesh, C.map, C.loops, co);
  T.coarse_layout = since(t);
  t = Clock::now();
  // a coarse level that flipped or never improved on its start (its solver gave up: crushed
  // beyond what it resolves) is no guide; the mesh itself is then solved
  if (RC.flipped > 0 || RC.best_iteration == 0) return false;
  std::vector<double> U, Y;
  prolongLayout(M, S, loops, C, RC.uv, U, Y);
  Problem P(M);
  P.nv = int(M.n_vertices());
  P.nf = int(M.n_faces());
  setupFaces(P, S);
  setupUnknowns(P, S, loops);
  const double a = RC.aspect;
  std::vector<double> X(U.size());
  for (size_t i = 0; i < U.size(); ++i) X[i] = a * U[i];
  R = EvenLayoutResult{};
  R.coarse_faces = long(C.mesh.n_faces());
  R.coarse_efficiency = measureUvStretch(C.mesh, RC.uv, a, 1.0).efficiency;
  R.iterations = RC.iterations;
  R.newton_iterations = RC.newton_iterations;
  R.best_iteration = RC.best_iteration;
  R.energy_start = RC.energy_start;
  R.energy = RC.energy;
  R.barrier_excluded_start = RC.barrier_excluded_start;
  R.start_folds_untangled = RC.start_folds_untangled;
  R.start_slivers_untangled = RC.start_slivers_untangled;
  R.untangle_iterations = RC.untangle_iterations;
  R.solve_residual = RC.solve_residual;
  R.stopped_by_solver = RC.stopped_by_solver;
  T.prolong = since(t);
  t = Clock::now();
  std::vector<char> in_barrier(size_t(P.nf), 0);
  if (updateBarrier(P, X, Y, a, in_barrier) > 0) {  // local untangling first, the fold untangler if need be
    untangleLayout(P, X, Y, a, 60);
    if (updateBarrier(P, X, Y, a, in_barrier) > 0) {
      EvenLayoutResult scratch;
      untangleStart(P, a, X, Y, scratch);
      updateBarrier(P, X, Y, a, in_barrier);
    }
  }
  T.untangle = since(t);
  t = Clock::now();
  R.relaxed_vertices = relaxOutliers(P, opt, X, Y, a);
  T.relax = since(t);
  R.coarse_timing = T;
  R.aspect = a;
  writeLayout(M, loops, P, X, Y, a, R);
  return R.flipped == 0;
}

}  // namespace

// An iterate of the layout: positions, aspect, faces in the barrier.
struct LayoutState {
  std::vector<double> X, Y;
  double a = 1;
  std::vector<char> in_barrier;
};

// The outcome of one solve: the iterate with the best efficiency.
struct SolveOutcome {
  LayoutState best;
  double efficiency = 0, energy = 0;
  int best_iteration = 0;
  bool hit_cap = false;  // the final stage used every iteration it had
};

// The iterations from `start`, along the homotopy's stages or on the final metric alone
// (header: SLIM, then Newton once SLIM slows down; aspect re-chosen during the first third).
SolveOutcome solveLayout(Problem& P, StageMetric& G, const EvenLayoutOptions& opt, bool homotopy,
                         const std::vector<double>& log_scale, LayoutState st, int& total_iterations,
                         EvenLayoutResult& R) {
  auto& X = st.X;
  auto& Y = st.Y;
  auto& in_barrier = st.in_barrier;
  double& a = st.a;
  auto energy_of_stage = [&] {
    G.update(a);
    return energy(P, G.Dref, G.Aref, X, Y, a, in_barrier);
  };
  const bool aspect_free = !opt.square && !(opt.aspect > 0);
  GlobalSystem S_(P.n);
  std::vector<double> dX(size_t(P.nv)), dY(size_t(P.nv)), Xt(size_t(P.nv)), Yt(size_t(P.nv));
  SolveOutcome out;
  out.best = st;
  out.efficiency = layoutEfficiency(P, X, Y, a);
  const int aspect_iterations = std::max(1, opt.max_iterations / 3);
  bool newton_failed = false;
  for (double stage_beta : homotopyStages(homotopy, log_scale)) {
    G.beta = stage_beta;
    const bool final_stage = G.beta == 1.0;
    const int stage_iterations = final_stage ? opt.max_iterations : kStageIterations;
    double E = energy_of_stage();
    int small_steps = 0, it = 0;
    bool newton_phase = false;  // SLIM first (fast far from the optimum), Newton once it slows down
    for (; it < stage_iterations; ++it) {
      const bool all_in_barrier = std::count(in_barrier.begin(), in_barrier.end(), 0) == 0;
      if (aspect_free && final_stage && it < aspect_iterations && all_in_barrier) updateAspect(P, opt, X, Y, a);
      G.update(a);
      const double Eit = energy(P, G.Dref, G.Aref, X, Y, a, in_barrier);
      if (!stepDirection(P, G, X, Y, a, in_barrier, opt.newton && all_in_barrier && newton_phase, newton_failed, S_, dX,
                         dY, R)) {
        R.stopped_by_solver = true;
        break;
      }
      const bool moved = lineSearch(P, G, X, Y, dX, dY, a, in_barrier, Eit, Xt, Yt);
      R.iterations = ++total_iterations;
      if (!moved) break;
      X.swap(Xt);
      Y.swap(Yt);
      if (std::count(in_barrier.begin(), in_barrier.end(), 0) > 0) {
        // faces that became positive join; the others get local untangling in the better layout
        untangleLayout(P, X, Y, a, 30);
        updateBarrier(P, X, Y, a, in_barrier);
      }
      const double Estage = energy_of_stage();
      const double decrease = (E - Estage) / E;
      E = Estage;
      if (decrease < kNewtonSwitch) newton_phase = true;
      if (const double eff = layoutEfficiency(P, X, Y, a); eff > out.efficiency) {
        out.efficiency = eff, out.energy = E, out.best_iteration = total_iterations;
        out.best = st;
      }
      if ((!final_stage || it >= aspect_iterations) && decrease < opt.tolerance) {
        if (++small_steps >= 2) break;
      } else {
        small_steps = 0;
      }
    }
    if (final_stage) out.hit_cap = it == stage_iterations;
  }
  return out;
}

EvenLayoutResult evenLayout(const TriMesh& M, const SlitMap& S, const std::vector<BoundaryLoop>& loops,
                            const EvenLayoutOptions& opt) {
  if (!(opt.surface_scale > 0)) throw InputError("even layout: surface scale must be positive");
  EvenLayoutResult R;
  if (opt.coarse_faces > 0 && long(M.n_faces()) > 3 * opt.coarse_faces && coarseToFine(M, S, loops, opt, R)) return R;
  R = EvenLayoutResult{};
  Problem P(M);
  setup(P, S, loops);

  LayoutState st;
  st.a = startAspect(opt, S.log_rho);
  st.X.assign(size_t(P.nv), 0), st.Y.assign(size_t(P.nv), 0);
  conformalStart(P, S, loops, st.a, st.X, st.Y);
  st.in_barrier.assign(size_t(P.nf), 0);
  R.barrier_excluded_start = updateBarrier(P, st.X, st.Y, st.a, st.in_barrier);
  untangleStart(P, st.a, st.X, st.Y, R);
  updateBarrier(P, st.X, st.Y, st.a, st.in_barrier);
  const std::vector<double> log_scale = startLogScale(P, st.X, st.Y, st.a);
  StageMetric G(P, log_scale, opt.surface_scale);
  G.update(st.a);
  R.energy_start = energy(P, G.Dref, G.Aref, st.X, st.Y, st.a, st.in_barrier);

  // Crushed starts go along the homotopy. A start below the threshold that still uses every
  // iteration of the final metric was crushed too (measured: ogre with two arm seams, start
  // energy 3.8e8, efficiency 0.09 after 60 iterations): it is solved again along the
  // homotopy, and the better of the two kept.
  const bool homotopy = R.energy_start > kHomotopyEnergy || R.barrier_excluded_start > 0;
  int total_iterations = 0;
  SolveOutcome out = solveLayout(P, G, opt, homotopy, log_scale, st, total_iterations, R);
  if (!homotopy && out.hit_cap && !R.stopped_by_solver) {
    SolveOutcome again = solveLayout(P, G, opt, true, log_scale, st, total_iterations, R);
    if (again.efficiency > out.efficiency) out = std::move(again);
  }
  R.best_iteration = out.best_iteration;
  R.energy = out.best_iteration > 0 ? out.energy : R.energy_start;
  R.aspect = out.best.a;
  writeLayout(M, loops, P, out.best.X, out.best.Y, out.best.a, R);
  return R;
}

}  // namespace slitmap
