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

// Built straight into compressed columns (two passes over the edges, then each column's few
// entries sorted and merged) rather than through triplets: setFromTriplets sorts a
// transposed copy and held three times the final memory; at 20M triangles it took 9.6 s.
Eigen::SparseMatrix<double> assembleReducedLaplacian(const TriMesh& M, const std::vector<double>& ew,
                                                     const std::vector<int>& col, int n) {
  const size_t nn = size_t(n);
  std::vector<int> start(nn + 1, 0);
  for (size_t c = 0; c < nn; ++c) start[c + 1] = 1;  // the diagonal
  auto ends = [&](EdgeHandle e, int& ci, int& cj) {
    auto h = M.halfedge_handle(e, 0);
    ci = col[size_t(M.from_vertex_handle(h).idx())];
    cj = col[size_t(M.to_vertex_handle(h).idx())];
  };
  for (auto e : M.edges()) {
    int ci, cj;
    ends(e, ci, cj);
    if (ci >= 0 && cj >= 0 && ci != cj) ++start[size_t(std::min(ci, cj)) + 1];
  }
  for (size_t c = 0; c < nn; ++c) start[c + 1] += start[c];
  std::vector<int> row(static_cast<size_t>(start[nn]));
  std::vector<double> val(size_t(start[nn]), 0.0);
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (size_t c = 0; c < nn; ++c) row[size_t(fill[c]++)] = int(c);  // the diagonal first
  for (auto e : M.edges()) {
    int ci, cj;
    ends(e, ci, cj);
    if (ci == cj) continue;
    const double w = ew[size_t(e.idx())];
    if (ci >= 0) val[size_t(start[size_t(ci)])] += w;
    if (cj >= 0) val[size_t(start[size_t(cj)])] += w;
    if (ci >= 0 && cj >= 0) {
      const int k = fill[size_t(std::min(ci, cj))]++;
      row[size_t(k)] = std::max(ci, cj);
      val[size_t(k)] = -w;
    }
  }
  // Sort each column's off-diagonal entries by row and merge repeats (several edges into
  // one loop's unknown), compacting in place.
  Eigen::SparseMatrix<double> A(n, n);
  std::vector<std::pair<int, double>> buf;
  int w = 0;
  std::vector<int> outer(nn + 1, 0);
  for (size_t c = 0; c < nn; ++c) {
    buf.clear();
    for (int k = start[c] + 1; k < start[c + 1]; ++k) buf.emplace_back(row[size_t(k)], val[size_t(k)]);
    // Insertion sort (a column holds a vertex's valence at most), stable: repeats are summed
    // in edge order, as setFromTriplets summed them, so the matrix is bitwise the same.
    for (size_t i = 1; i < buf.size(); ++i)
      for (size_t j = i; j > 0 && buf[j - 1].first > buf[j].first; --j) std::swap(buf[j - 1], buf[j]);
    const double diag = val[size_t(start[c])];
    outer[c] = w;
    row[size_t(w)] = int(c);
    val[size_t(w++)] = diag;
    for (size_t i = 0; i < buf.size(); ++i) {
      if (i > 0 && buf[i].first == buf[i - 1].first) { val[size_t(w - 1)] += buf[i].second; continue; }
      row[size_t(w)] = buf[i].first;
      val[size_t(w++)] = buf[i].second;
    }
  }
  outer[nn] = w;
  A.resizeNonZeros(w);
  std::copy(outer.begin(), outer.end(), A.outerIndexPtr());
  std::copy(row.begin(), row.begin() + w, A.innerIndexPtr());
  std::copy(val.begin(), val.begin() + w, A.valuePtr());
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
