#include "slitmap/map/cotan_laplacian.h"

#include <algorithm>
#include <cmath>

namespace slitmap {

std::vector<double> halfedgeCotanWeights(const TriMesh& M) {
  std::vector<double> w(M.n_halfedges(), 0.0);
  for (auto f : M.faces()) {
    auto h0 = M.halfedge_handle(f);
    auto h1 = M.next_halfedge_handle(h0);
    auto h2 = M.next_halfedge_handle(h1);
    const TriMesh::Point& a = M.point(M.to_vertex_handle(h2));  // from(h0)
    const TriMesh::Point& b = M.point(M.to_vertex_handle(h0));
    const TriMesh::Point& c = M.point(M.to_vertex_handle(h1));
    // Twice the area, shared by the three cotangents: cot(angle) = dot / |cross|.
    const double cross = ((b - a) % (c - a)).norm();
    const double inv = cross > 0 ? 1.0 / cross : 0.0;
    // h0 = a->b is opposite c; h1 = b->c opposite a; h2 = c->a opposite b.
    w[size_t(h0.idx())] = 0.5 * ((a - c) | (b - c)) * inv;
    w[size_t(h1.idx())] = 0.5 * ((b - a) | (c - a)) * inv;
    w[size_t(h2.idx())] = 0.5 * ((c - b) | (a - b)) * inv;
  }
  return w;
}

std::vector<double> edgeCotanWeights(const TriMesh& M, const std::vector<double>& hw) {
  std::vector<double> w(M.n_edges(), 0.0);
  for (auto e : M.edges())
    w[size_t(e.idx())] = hw[size_t(M.halfedge_handle(e, 0).idx())] + hw[size_t(M.halfedge_handle(e, 1).idx())];
  return w;
}

Eigen::SparseMatrix<double> assembleReducedLaplacian(const TriMesh& M, const std::vector<double>& ew,
                                                     const std::vector<int>& col, int n) {
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(M.n_edges() * 3);
  for (auto e : M.edges()) {
    auto h = M.halfedge_handle(e, 0);
    const int ci = col[size_t(M.from_vertex_handle(h).idx())], cj = col[size_t(M.to_vertex_handle(h).idx())];
    if (ci == cj && ci >= 0) continue;
    const double w = ew[size_t(e.idx())];
    if (ci >= 0) trip.emplace_back(ci, ci, w);
    if (cj >= 0) trip.emplace_back(cj, cj, w);
    if (ci >= 0 && cj >= 0) trip.emplace_back(std::max(ci, cj), std::min(ci, cj), -w);
  }
  Eigen::SparseMatrix<double> A(n, n);
  A.setFromTriplets(trip.begin(), trip.end());
  return A;
}

std::vector<double> applyLaplacian(const TriMesh& M, const std::vector<double>& ew, const std::vector<double>& f) {
  std::vector<double> out(M.n_vertices(), 0.0);
  for (auto e : M.edges()) {
    auto h = M.halfedge_handle(e, 0);
    const int i = M.from_vertex_handle(h).idx(), j = M.to_vertex_handle(h).idx();
    const double d = ew[size_t(e.idx())] * (f[size_t(i)] - f[size_t(j)]);
    out[size_t(i)] += d;
    out[size_t(j)] -= d;
  }
  return out;
}

}  // namespace slitmap
