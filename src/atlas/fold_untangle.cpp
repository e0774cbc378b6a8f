#include "slitmap/atlas/fold_untangle.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <memory>

namespace slitmap {

namespace {

// chi(D, eps) = (D + sqrt(eps^2 + D^2)) / 2, in the cancellation-free form for D < 0.
inline double chi(double d, double eps) {
  const double r = std::sqrt(eps * eps + d * d);
  return d >= 0 ? 0.5 * (d + r) : 0.5 * eps * eps / (r - d);
}
inline double chiDeriv(double d, double eps) { return 0.5 + 0.5 * d / std::sqrt(eps * eps + d * d); }

// The neighbourhood of the folds: variables (vertex, axis) and the faces they touch.
struct Region {
  std::vector<int> faces;
  std::vector<double> scale;  // per region face: 1 / c, c the local size of the map (reference)
  std::vector<double> weight; // per region face: area / total area of the region
  std::vector<int> var_vertex;
  std::vector<char> var_y;
  // per vertex: variable index or -1 (sized nv; shared by the components of one region, whose
  // variables are disjoint, so each holds the index within its own component)
  std::shared_ptr<std::vector<int>> var_x_of, var_y_of;
  std::vector<int> face_comp;  // per region face: its component (faces joined through free vertices)
  int components = 0;
  std::vector<int> free_vertices;
  double typical = 1;  // median map area / surface area
};

std::vector<std::vector<int>> vertexFaces(const FoldMesh& m, int nv) {
  std::vector<std::vector<int>> vf(static_cast<size_t>(nv));
  for (size_t f = 0; f < m.tri.size(); ++f)
    for (int v : m.tri[f]) vf[size_t(v)].push_back(int(f));
  return vf;
}

Region buildRegion(const FoldMesh& m, const std::vector<std::vector<int>>& vf, const std::vector<int>& bad, int rings,
                   const std::vector<double>& X, const std::vector<double>& Y) {
  const int nv = int(vf.size());
  Region R;
  std::vector<int> dist(size_t(nv), -1);
  std::deque<int> queue;
  for (int f : bad)
    for (int v : m.tri[size_t(f)])
      if (dist[size_t(v)] < 0) dist[size_t(v)] = 0, queue.push_back(v);
  while (!queue.empty()) {
    const int v = queue.front();
    queue.pop_front();
    if (dist[size_t(v)] >= rings - 1) continue;
    for (int f : vf[size_t(v)])
      for (int u : m.tri[size_t(f)])
        if (dist[size_t(u)] < 0) dist[size_t(u)] = dist[size_t(v)] + 1, queue.push_back(u);
  }
  R.var_x_of = std::make_shared<std::vector<int>>(size_t(nv), -1);
  R.var_y_of = std::make_shared<std::vector<int>>(size_t(nv), -1);
  std::vector<char> face_in(m.tri.size(), 0);
  for (int v = 0; v < nv; ++v) {
    if (dist[size_t(v)] < 0 || !(m.free_x[size_t(v)] || m.free_y[size_t(v)])) continue;
    R.free_vertices.push_back(v);
    if (m.free_x[size_t(v)]) (*R.var_x_of)[size_t(v)] = int(R.var_vertex.size()), R.var_vertex.push_back(v), R.var_y.push_back(0);
    if (m.free_y[size_t(v)]) (*R.var_y_of)[size_t(v)] = int(R.var_vertex.size()), R.var_vertex.push_back(v), R.var_y.push_back(1);
    for (int f : vf[size_t(v)]) face_in[size_t(f)] = 1;
  }
  for (size_t f = 0; f < m.tri.size(); ++f)
    if (face_in[f]) R.faces.push_back(int(f));
  // Components of the region (faces joined through free vertices): each gets the reference
  // size c^2 = (its signed map area) / (its surface area), the size its fixed ring encloses.
  std::vector<int> comp(m.tri.size(), -1);
  std::vector<double> comp_det, comp_area;
  for (int f0 : R.faces) {
    if (comp[size_t(f0)] >= 0) continue;
    const int id = int(comp_det.size());
    comp_det.push_back(0), comp_area.push_back(0);
    std::vector<int> stack{f0};
    comp[size_t(f0)] = id;
    while (!stack.empty()) {
      const int f = stack.back();
      stack.pop_back();
      comp_det.back() += foldDet(m, f, X, Y);
      comp_area.back() += m.area[size_t(f)];
      for (int v : m.tri[size_t(f)]) {
        if (dist[size_t(v)] < 0 || !(m.free_x[size_t(v)] || m.free_y[size_t(v)])) continue;
        for (int g : vf[size_t(v)])
          if (face_in[size_t(g)] && comp[size_t(g)] < 0) comp[size_t(g)] = id, stack.push_back(g);
      }
    }
  }
  // The map's typical size, for a component that encloses no area (collapsed with its ring).
  std::vector<double> ratio;
  for (size_t f = 0; f < m.tri.size(); f += std::max<size_t>(1, m.tri.size() / 4096)) {
    const double d = foldDet(m, int(f), X, Y);
    if (d > 0) ratio.push_back(0.5 * d / m.area[f]);
  }
  double typical = 1;
  if (!ratio.empty()) {
    std::nth_element(ratio.begin(), ratio.begin() + long(ratio.size() / 2), ratio.end());
    typical = ratio[ratio.size() / 2];
  }
  R.typical = typical;
  double total = 0;
  for (int f : R.faces) total += m.area[size_t(f)];
  for (int f : R.faces) {
    const int id = comp[size_t(f)];
    double c2 = 0.5 * comp_det[size_t(id)] / comp_area[size_t(id)];
    if (!(c2 > 1e-12 * typical)) c2 = typical;
    R.scale.push_back(1 / std::sqrt(c2));
    R.weight.push_back(m.area[size_t(f)] / total);
    R.face_comp.push_back(id);
  }
  R.components = int(comp_det.size());
  return R;
}

// The region's components as regions of their own. They share no free vertex, so the
// functional is a sum over them; solved one by one, each converges in its own few
// iterations instead of all of them waiting for the slowest (measured: 403 scattered folds
// of a prolonged 1M-triangle layout, one region of 14882 faces, 5.6 s as one L-BFGS problem).
// Weights are renormalized per component; variable indices become component-local in the
// shared per-vertex arrays.
std::vector<Region> splitComponents(const FoldMesh& m, const Region& R) {
  std::vector<Region> out(size_t(R.components));
  for (auto& C : out) C.var_x_of = R.var_x_of, C.var_y_of = R.var_y_of, C.typical = R.typical, C.components = 1;
  for (size_t i = 0; i < R.faces.size(); ++i) {
    Region& C = out[size_t(R.face_comp[i])];
    C.faces.push_back(R.faces[i]);
    C.scale.push_back(R.scale[i]);
    C.weight.push_back(R.weight[i]);
    C.face_comp.push_back(0);
  }
  std::vector<int> owner(R.var_vertex.size(), -1);  // per variable of R: its component
  for (size_t i = 0; i < R.faces.size(); ++i)
    for (int v : m.tri[size_t(R.faces[i])])
      for (const int k : {(*R.var_x_of)[size_t(v)], (*R.var_y_of)[size_t(v)]})
        if (k >= 0) owner[size_t(k)] = R.face_comp[i];
  std::vector<int> local(R.var_vertex.size(), -1);
  for (size_t k = 0; k < R.var_vertex.size(); ++k) {
    Region& C = out[size_t(owner[k])];
    local[k] = int(C.var_vertex.size());
    C.var_vertex.push_back(R.var_vertex[k]);
    C.var_y.push_back(R.var_y[k]);
    if (C.free_vertices.empty() || C.free_vertices.back() != R.var_vertex[k]) C.free_vertices.push_back(R.var_vertex[k]);
  }
  for (size_t k = 0; k < R.var_vertex.size(); ++k) (R.var_y[k] ? *R.var_y_of : *R.var_x_of)[size_t(R.var_vertex[k])] = local[k];
  for (auto& C : out) {
    double total = 0;
    for (double w : C.weight) total += w;
    for (double& w : C.weight) w /= total;
  }
  return out;
}

// Jacobian of region face i relative to its reference, and the corner coordinates.
inline void refJacobian(const FoldMesh& m, const Region& R, size_t i, const std::vector<double>& X,
                        const std::vector<double>& Y, double J[4]) {
  const int f = R.faces[i];
  const auto& v = m.tri[size_t(f)];
  const auto& o = m.x_offset[size_t(f)];
  const auto& D = m.grad_op[size_t(f)];
  const double s = R.scale[i];
  double x[3], y[3];
  for (int c = 0; c < 3; ++c) x[c] = X[size_t(v[size_t(c)])] + o[size_t(c)], y[c] = Y[size_t(v[size_t(c)])];
  J[0] = s * (D[0] * x[0] + D[1] * x[1] + D[2] * x[2]);
  J[1] = s * (D[3] * x[0] + D[4] * x[1] + D[5] * x[2]);
  J[2] = s * (D[0] * y[0] + D[1] * y[1] + D[2] * y[2]);
  J[3] = s * (D[3] * y[0] + D[4] * y[1] + D[5] * y[2]);
}

double minRefDet(const FoldMesh& m, const Region& R, const std::vector<double>& X, const std::vector<double>& Y) {
  double md = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < R.faces.size(); ++i) {
    double J[4];
    refJacobian(m, R, i, X, Y, J);
    md = std::min(md, J[0] * J[3] - J[1] * J[2]);
  }
  return md;
}

// F_eps and its gradient with respect to the region's variables.
double winslow(const FoldMesh& m, const Region& R, const std::vector<double>& X, const std::vector<double>& Y,
               double eps, double lambda, std::vector<double>* grad) {
  if (grad) grad->assign(R.var_vertex.size(), 0.0);
  double E = 0;
  for (size_t i = 0; i < R.faces.size(); ++i) {
    double J[4];
    refJacobian(m, R, i, X, Y, J);
    const double det = J[0] * J[3] - J[1] * J[2];
    const double ch = chi(det, eps);
    const double tr = J[0] * J[0] + J[1] * J[1] + J[2] * J[2] + J[3] * J[3];
    const double fJ = tr / ch, gJ = (det * det + 1) / ch;
    const double w = R.weight[i];
    E += w * (fJ + lambda * gJ);
    if (!grad) continue;
    const double chd = chiDeriv(det, eps);
    const double K[4] = {J[3], -J[2], -J[1], J[0]};  // d det / d J
    const double kf = fJ * chd, kg = lambda * (2 * det - gJ * chd);
    double G[4];
    for (int k = 0; k < 4; ++k) G[k] = w * (2 * J[k] - kf * K[k] + kg * K[k]) / ch;
    const int f = R.faces[i];
    const auto& D = m.grad_op[size_t(f)];
    const double s = R.scale[i];
    for (int c = 0; c < 3; ++c) {
      const int v = m.tri[size_t(f)][size_t(c)];
      if (const int k = (*R.var_x_of)[size_t(v)]; k >= 0) (*grad)[size_t(k)] += s * (G[0] * D[size_t(c)] + G[1] * D[size_t(3 + c)]);
      if (const int k = (*R.var_y_of)[size_t(v)]; k >= 0) (*grad)[size_t(k)] += s * (G[2] * D[size_t(c)] + G[3] * D[size_t(3 + c)]);
    }
  }
  return E;
}

void setVars(const Region& R, const std::vector<double>& x, std::vector<double>& X, std::vector<double>& Y) {
  for (size_t k = 0; k < x.size(); ++k) (R.var_y[k] ? Y : X)[size_t(R.var_vertex[k])] = x[k];
}
std::vector<double> getVars(const Region& R, const std::vector<double>& X, const std::vector<double>& Y) {
  std::vector<double> x(R.var_vertex.size());
  for (size_t k = 0; k < x.size(); ++k) x[k] = (R.var_y[k] ? Y : X)[size_t(R.var_vertex[k])];
  return x;
}

inline double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

// L-BFGS (Nocedal & Wright 2006, Alg. 7.4/7.5: two-loop recursion, 7 pairs) with a
// backtracking Armijo line search on F_eps; F_eps is finite everywhere, so any step is
// admissible. Returns the iterations taken.
long lbfgs(const FoldMesh& m, const Region& R, std::vector<double>& X, std::vector<double>& Y, double eps,
           double lambda, int max_iterations) {
  constexpr int kPairs = 7;
  std::vector<double> x = getVars(R, X, Y), g, gn, d(x.size()), xn(x.size());
  double E = winslow(m, R, X, Y, eps, lambda, &g);
  std::deque<std::vector<double>> S, Yd;
  std::deque<double> rho;
  long it = 0;
  for (; it < max_iterations; ++it) {
    // d = -H g
    d = g;
    std::vector<double> alpha(S.size());
    for (size_t j = S.size(); j-- > 0;) {
      alpha[j] = rho[j] * dot(S[j], d);
      for (size_t i = 0; i < d.size(); ++i) d[i] -= alpha[j] * Yd[j][i];
    }
    const double gamma = S.empty() ? 1 / std::max(1e-300, std::sqrt(dot(g, g))) : dot(S.back(), Yd.back()) / dot(Yd.back(), Yd.back());
    for (double& di : d) di *= gamma;
    for (size_t j = 0; j < S.size(); ++j) {
      const double beta = rho[j] * dot(Yd[j], d);
      for (size_t i = 0; i < d.size(); ++i) d[i] += S[j][i] * (alpha[j] - beta);
    }
    for (double& di : d) di = -di;
    double gd = dot(g, d);
    if (!(gd < 0)) {  // not a descent direction: restart from the gradient
      S.clear(), Yd.clear(), rho.clear();
      const double gg = std::sqrt(dot(g, g));
      if (!(gg > 0)) break;
      for (size_t i = 0; i < d.size(); ++i) d[i] = -g[i] / gg;
      gd = dot(g, d);
    }
    double step = 1, En = E;
    bool ok = false;
    for (int tries = 0; tries < 50; ++tries, step *= 0.5) {
      for (size_t i = 0; i < x.size(); ++i) xn[i] = x[i] + step * d[i];
      setVars(R, xn, X, Y);
      En = winslow(m, R, X, Y, eps, lambda, &gn);
      if (std::isfinite(En) && En <= E + 1e-4 * step * gd) {
        ok = true;
        break;
      }
    }
    if (!ok) {
      setVars(R, x, X, Y);
      break;
    }
    std::vector<double> s(x.size()), y(x.size());
    for (size_t i = 0; i < x.size(); ++i) s[i] = xn[i] - x[i], y[i] = gn[i] - g[i];
    const double sy = dot(s, y);
    if (sy > 1e-16 * std::sqrt(dot(s, s) * dot(y, y))) {
      S.push_back(std::move(s)), Yd.push_back(std::move(y)), rho.push_back(1 / sy);
      if (int(S.size()) > kPairs) S.pop_front(), Yd.pop_front(), rho.pop_front();
    }
    const double decrease = E - En;
    x.swap(xn), g.swap(gn), E = En;
    if (decrease <= 1e-13 * std::max(1.0, std::abs(E))) break;
  }
  return it;
}

// Uniform-average (Tutte) positions of the given vertices, the others held (Gauss-Seidel).
void tutte(const FoldMesh& m, const std::vector<std::vector<int>>& vf, const std::vector<int>& verts,
           std::vector<double>& X, std::vector<double>& Y, int sweeps) {
  for (int sweep = 0; sweep < sweeps; ++sweep) {
    double change = 0, extent = 0;
    for (int v : verts) {
      double cx = 0, cy = 0, w = 0;
      for (int f : vf[size_t(v)]) {
        const auto& t = m.tri[size_t(f)];
        const auto& o = m.x_offset[size_t(f)];
        const int c = t[0] == v ? 0 : t[1] == v ? 1 : 2;
        for (int k = 0; k < 3; ++k) {
          if (k == c) continue;
          cx += X[size_t(t[size_t(k)])] + o[size_t(k)] - o[size_t(c)];
          cy += Y[size_t(t[size_t(k)])];
          w += 1;
        }
      }
      if (!(w > 0)) continue;
      if (m.free_x[size_t(v)]) change = std::max(change, std::abs(cx / w - X[size_t(v)])), X[size_t(v)] = cx / w;
      if (m.free_y[size_t(v)]) change = std::max(change, std::abs(cy / w - Y[size_t(v)])), Y[size_t(v)] = cy / w;
      extent = std::max({extent, std::abs(X[size_t(v)]), std::abs(Y[size_t(v)])});
    }
    if (change <= 1e-12 * extent) break;
  }
}

// Folded faces (det <= 0) and slivers: det / area below kSliver of the largest det / area
// within two rings of the face. A smoothly crushed map (a conformal map's tubes) has no
// slivers, its neighbours being about as small; a face (or a cluster of them) collapsed
// against normal faces nearby is one, and it would stop any flip-free descent at once.
constexpr double kSliver = 1e-8;

std::vector<int> badFaces(const FoldMesh& m, const std::vector<std::vector<int>>& vf, const std::vector<double>& X,
                          const std::vector<double>& Y, long* folds) {
  const size_t nf = m.tri.size(), nv = vf.size();
  std::vector<double> ratio(nf);
  for (size_t f = 0; f < nf; ++f) ratio[f] = foldDet(m, int(f), X, Y) / m.area[f];
  std::vector<double> near(nv, 0.0), near2(nv, 0.0);  // largest ratio within one, two rings
  for (size_t v = 0; v < nv; ++v)
    for (int f : vf[v]) near[v] = std::max(near[v], std::abs(ratio[size_t(f)]));
  for (size_t v = 0; v < nv; ++v)
    for (int f : vf[v])
      for (int u : m.tri[size_t(f)]) near2[v] = std::max(near2[v], near[size_t(u)]);
  std::vector<int> bad;
  *folds = 0;
  for (size_t f = 0; f < nf; ++f) {
    if (!(ratio[f] > 0)) {
      bad.push_back(int(f)), ++*folds;
      continue;
    }
    double ring = 0;
    for (int v : m.tri[f]) ring = std::max(ring, near2[size_t(v)]);
    if (ratio[f] < kSliver * ring) bad.push_back(int(f));
  }
  return bad;
}

// Smallest determinant (relative to the reference) at which a neighbourhood counts as done.
constexpr double kWellPositive = 1e-3;

// One neighbourhood: eps schedule of F_eps minimized by L-BFGS until no face is folded.
long solveRegion(const FoldMesh& m, const Region& R, std::vector<double>& X, std::vector<double>& Y,
                 const UntangleOptions& opt) {
  long its = 0;
  double previous = -std::numeric_limits<double>::infinity();
  for (int k = 0; k < opt.outer_iterations; ++k) {
    const double md = minRefDet(m, R, X, Y);
    if (md > kWellPositive && k > 0) break;
    if (k > 1 && md <= 0 && !(md > previous)) break;  // stalled: the fixed ring does not allow it
    previous = md;
    const double eps = std::sqrt(1e-10 + 0.04 * std::min(md, 0.0) * std::min(md, 0.0));
    its += lbfgs(m, R, X, Y, eps, opt.lambda, opt.lbfgs_iterations);
  }
  return its;
}

}  // namespace

double foldDet(const FoldMesh& m, int f, const std::vector<double>& X, const std::vector<double>& Y) {
  const auto& v = m.tri[size_t(f)];
  const auto& o = m.x_offset[size_t(f)];
  const double x0 = X[size_t(v[0])] + o[0], x1 = X[size_t(v[1])] + o[1], x2 = X[size_t(v[2])] + o[2];
  const double y0 = Y[size_t(v[0])], y1 = Y[size_t(v[1])], y2 = Y[size_t(v[2])];
  return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
}

// One region: folds first, then slivers (relative to the reference size); a result with more
// of them than before is undone. Returns the L-BFGS iterations.
long untangleRegion(const FoldMesh& m, const std::vector<std::vector<int>>& vf, const Region& R, std::vector<double>& X,
                    std::vector<double>& Y, const UntangleOptions& opt) {
  long its = 0;
  const std::vector<double> saved = getVars(R, X, Y);
  // folds first, then slivers (relative to the reference size)
  auto folds = [&] {
    long n = 0;
    for (size_t i = 0; i < R.faces.size(); ++i) {
      double J[4];
      refJacobian(m, R, i, X, Y, J);
      const double d = J[0] * J[3] - J[1] * J[2];
      n += d > 0 ? (d < kSliver ? 1 : 0) : long(R.faces.size()) + 1;
    }
    return n;
  };
  const long before = folds();
  // Vertices collapsed onto one point (every face around them of no area) first get the
  // average of their neighbours: at J = 0 the functional has no gradient to follow.
  std::vector<int> collapsed;
  for (int v : R.free_vertices) {
    bool all = true;
    for (int f : vf[size_t(v)]) all = all && std::abs(0.5 * foldDet(m, f, X, Y)) <= 1e-12 * R.typical * m.area[size_t(f)];
    if (all) collapsed.push_back(v);
  }
  if (!collapsed.empty()) tutte(m, vf, collapsed, X, Y, 2000);
  its += solveRegion(m, R, X, Y, opt);
  long after = folds();
  if (after > 0) {  // again from the neighbourhood's Tutte embedding
    const std::vector<double> first = getVars(R, X, Y);
    tutte(m, vf, R.free_vertices, X, Y, 5000);
    its += solveRegion(m, R, X, Y, opt);
    const long second = folds();
    if (second > after) setVars(R, first, X, Y);
    else after = second;
  }
  if (after > before) setVars(R, saved, X, Y);
  return its;
}

UntangleResult untangleFolds2D(const FoldMesh& m, std::vector<double>& X, std::vector<double>& Y,
                               const UntangleOptions& opt) {
  UntangleResult res;
  const auto vf = vertexFaces(m, int(X.size()));
  long folds_now = 0;
  std::vector<int> bad = badFaces(m, vf, X, Y, &folds_now);
  res.folds_before = res.folds_after = folds_now;
  res.slivers_before = res.slivers_after = long(bad.size()) - folds_now;
  if (bad.empty()) return res;
  for (int rings = std::max(1, opt.first_rings); !bad.empty() && rings <= opt.max_rings; rings *= 2) {
    ++res.rounds;
    const Region whole = buildRegion(m, vf, bad, rings, X, Y);
    res.region_faces = long(whole.faces.size());
    for (const Region& R : splitComponents(m, whole)) res.lbfgs_iterations += untangleRegion(m, vf, R, X, Y, opt);
    bad = badFaces(m, vf, X, Y, &folds_now);
  }
  res.folds_after = folds_now;
  res.slivers_after = long(bad.size()) - folds_now;
  return res;
}

}  // namespace slitmap
