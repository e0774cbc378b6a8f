#include "slitmap/atlas/input_faces.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>


namespace slitmap {

namespace {

bool inGroup(const std::vector<int>& group, int f) { return std::find(group.begin(), group.end(), f) != group.end(); }

// The corners of a group of faces made from one input face: walk the boundary of their union
// (counter-clockwise, as the faces are), keep the vertices that come from the input, and
// carry the chart of the periodic layout from face to face at the vertices they share.
void findCorners(const TriMesh& M, const OriginProperties& o, const std::vector<Eigen::Vector2d>& uv, InputFace& F) {
  std::vector<HalfedgeHandle> boundary;
  for (int f : F.faces)
    for (auto h : M.fh_range(FaceHandle(f))) {
      const auto opp = M.opposite_halfedge_handle(h);
      if (M.is_boundary(opp) || !inGroup(F.faces, M.face_handle(opp).idx())) boundary.push_back(h);
    }
  if (boundary.size() < 3) return;
  std::vector<std::pair<int, double>> shift{{M.face_handle(boundary[0]).idx(), 0.0}};  // face -> whole periods
  auto shiftOf = [&](int f) -> double* {
    for (auto& s : shift)
      if (s.first == f) return &s.second;
    return nullptr;
  };
  int found = 0;
  HalfedgeHandle h = boundary[0];
  for (size_t step = 0; step < boundary.size(); ++step) {
    const VertexHandle v = M.to_vertex_handle(h);
    const double sh = *shiftOf(M.face_handle(h).idx());
    if (M.property(o.vertex, v) >= 0) {
      if (found == 3) return;  // more than three input corners: not a split triangle
      F.corner[size_t(found)] = h;
      F.u_shift[size_t(found)] = sh;
      ++found;
    }
    HalfedgeHandle next;
    for (auto b : boundary)
      if (M.from_vertex_handle(b) == v) next = b;
    if (!next.is_valid()) return;
    const int nf = M.face_handle(next).idx();
    if (!shiftOf(nf))  // v's corner in the next face, in the chart of this one
      shift.emplace_back(nf, sh + std::round(uv[size_t(h.idx())].x() - uv[size_t(M.prev_halfedge_handle(next).idx())].x()));
    h = next;
    if (h == boundary[0]) break;
  }
  F.whole = found == 3 && h == boundary[0];
}

// Signed area (x2) of three points.
double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// The corner UVs of an input face in one chart.
std::array<Eigen::Vector2d, 3> faceUV(const InputFace& F, const std::vector<Eigen::Vector2d>& uv) {
  std::array<Eigen::Vector2d, 3> q;
  for (size_t k = 0; k < 3; ++k) q[k] = uv[size_t(F.corner[k].idx())] + Eigen::Vector2d(F.u_shift[k], 0);
  return q;
}

// Split vertices onto the middle of their edges, in the order made. The position of each
// end is reached from the split vertex along the edge's current pieces (the halves may have
// been split again), summing differences of corners of one face at a time, so the result is
// in the split vertex's own chart whatever the cut does.
long snapSplitVertices(const TriMesh& M, const std::vector<SplitVertex>& splits, std::vector<Eigen::Vector2d>& uv) {
  std::map<std::pair<int, int>, int> split_of;
  for (const auto& s : splits) split_of[{std::min(s.a, s.b), std::max(s.a, s.b)}] = s.vertex;
  auto toward = [&](int x, int target) {
    while (!M.find_halfedge(VertexHandle(x), VertexHandle(target)).is_valid()) {
      const auto it = split_of.find({std::min(x, target), std::max(x, target)});
      if (it == split_of.end()) return -1;
      target = it->second;
    }
    return target;
  };
  // From x to its neighbour y: the difference of their corners in a face holding the edge.
  auto step = [&](int x, int y) {
    HalfedgeHandle h = M.find_halfedge(VertexHandle(x), VertexHandle(y));  // x -> y
    if (M.is_boundary(h)) {
      const HalfedgeHandle g = M.opposite_halfedge_handle(h);  // y -> x
      return Eigen::Vector2d(uv[size_t(M.prev_halfedge_handle(g).idx())] - uv[size_t(g.idx())]);
    }
    return Eigen::Vector2d(uv[size_t(h.idx())] - uv[size_t(M.prev_halfedge_handle(h).idx())]);
  };
  long snapped = 0;
  for (const auto& s : splits) {
    const VertexHandle m(s.vertex);
    HalfedgeHandle ref;
    for (auto h : M.vih_range(m))
      if (!M.is_boundary(h)) { ref = h; break; }
    if (!ref.is_valid()) continue;
    Eigen::Vector2d end[2];
    bool ok = true;
    for (int k = 0; k < 2 && ok; ++k) {
      const int target = k == 0 ? s.a : s.b;
      Eigen::Vector2d p = uv[size_t(ref.idx())];
      int x = s.vertex;
      for (int guard = 0; x != target && ok; ++guard) {
        const int y = toward(x, target);
        if (y < 0 || guard > 64) { ok = false; break; }
        p += step(x, y);
        x = y;
      }
      end[k] = p;
    }
    if (!ok) continue;
    const Eigen::Vector2d mid = 0.5 * (end[0] + end[1]);
    const double base = uv[size_t(ref.idx())].x();
    for (auto h : M.vih_range(m))
      if (!M.is_boundary(h)) uv[size_t(h.idx())] = Eigen::Vector2d(mid.x() + std::round(uv[size_t(h.idx())].x() - base), mid.y());
    ++snapped;
  }
  return snapped;
}

}  // namespace

std::vector<InputFace> splitInputFaces(const TriMesh& M, const std::vector<Eigen::Vector2d>& uv) {
  std::vector<InputFace> out;
  OriginProperties o;
  if (!findOrigins(M, o)) return out;
  // Faces per origin by counting (linear in the faces; only origins with two or more faces,
  // the split ones, become groups).
  int top = -1;
  for (auto f : M.faces()) top = std::max(top, M.property(o.face, f));
  if (top < 0) return out;
  std::vector<int> count(size_t(top) + 2, 0);
  for (auto f : M.faces())
    if (const int t = M.property(o.face, f); t >= 0) ++count[size_t(t) + 1];
  bool any = false;
  for (size_t t = 1; t < count.size() && !any; ++t) any = count[t] > 1;
  if (!any) return out;
  std::vector<int> start(count.size(), 0);
  for (size_t t = 1; t < count.size(); ++t) start[t] = start[t - 1] + count[t];
  std::vector<int> faces(size_t(start.back()));
  std::vector<int> fill(start.begin(), start.end() - 1);
  for (auto f : M.faces())
    if (const int t = M.property(o.face, f); t >= 0) faces[size_t(fill[size_t(t)]++)] = f.idx();
  for (size_t t = 0; t + 1 < start.size(); ++t) {
    if (start[t + 1] - start[t] < 2) continue;
    InputFace F;
    F.origin = int(t);
    F.faces.assign(faces.begin() + start[t], faces.begin() + start[t + 1]);
    findCorners(M, o, uv, F);
    out.push_back(std::move(F));
  }
  return out;
}

namespace {

double faceArea2(const TriMesh& M, FaceHandle f, const std::vector<Eigen::Vector2d>& uv) {
  Eigen::Vector2d c[3];
  int k = 0;
  for (auto h : M.fh_range(f)) c[k++] = uv[size_t(h.idx())];
  return cross2(c[0], c[1], c[2]);
}

// A face around v that the snap folded or crushed: its area not above a hundredth of what the
// layout gave it (an ear's halves pushed flat onto their loop keep a rounding-sized area).
bool foldsAround(const TriMesh& M, VertexHandle v, const std::vector<Eigen::Vector2d>& uv,
                 const std::vector<Eigen::Vector2d>& original) {
  for (auto f : M.vf_range(v))
    if (!(faceArea2(M, f, uv) > 0.01 * faceArea2(M, f, original))) return true;
  return false;
}

long foldedFaces(const TriMesh& M, const std::vector<Eigen::Vector2d>& uv) {
  long n = 0;
  for (auto f : M.faces()) {
    Eigen::Vector2d c[3];
    int k = 0;
    for (auto h : M.fh_range(f)) c[k++] = uv[size_t(h.idx())];
    n += !(cross2(c[0], c[1], c[2]) > 0);
  }
  return n;
}

}  // namespace

UnsplitResult unsplitLayout(const TriMesh& M, const std::vector<SplitVertex>& splits, std::vector<Eigen::Vector2d>& uv) {
  UnsplitResult R;
  if (splits.empty()) return R;
  const std::vector<Eigen::Vector2d> original = uv;
  const long folded_start = foldedFaces(M, uv);
  // A split vertex whose snap folds a face around it (its input face is flipped: a chord of
  // an ear, whose halves would lie flat on the loop, or a face its midpoint held up) goes back
  // where the layout had it, and that input face keeps its halves.
  std::vector<char> is_split(M.n_vertices(), 0);
  for (const auto& sp : splits) is_split[size_t(sp.vertex)] = 1;
  auto restoreFolds = [&](std::vector<Eigen::Vector2d>& q) {
    // A worklist: a restored vertex can fold a face of a neighbour that was snapped, and each
    // vertex is restored at most once, so this ends (at worst with the layout as it was).
    std::vector<int> work;
    for (auto it = splits.rbegin(); it != splits.rend(); ++it) work.push_back(it->vertex);
    while (!work.empty()) {
      const VertexHandle m(work.back());
      work.pop_back();
      if (!foldsAround(M, m, q, original)) continue;
      bool moved = false;
      for (auto h : M.vih_range(m))
        if (!M.is_boundary(h) && q[size_t(h.idx())] != original[size_t(h.idx())]) q[size_t(h.idx())] = original[size_t(h.idx())], moved = true;
      if (!moved) continue;
      for (auto w : M.vv_range(m))
        if (is_split[size_t(w.idx())]) work.push_back(w.idx());
    }
  };
  auto flippedInputFaces = [&](const std::vector<Eigen::Vector2d>& q) {
    long n = 0;
    for (const auto& F : splitInputFaces(M, q))
      if (F.whole) {
        const auto c = faceUV(F, q);
        n += !(cross2(c[0], c[1], c[2]) > 0);
      }
    return n;
  };
  snapSplitVertices(M, splits, uv);
  R.flipped_before = flippedInputFaces(uv);
  restoreFolds(uv);
  if (foldedFaces(M, uv) > folded_start) {  // never a fold the layout had not
    uv = original;
    R.reverted = true;
  }
  R.flipped_after = flippedInputFaces(uv);
  for (const auto& sp : splits)
    for (auto h : M.vih_range(VertexHandle(sp.vertex)))
      if (!M.is_boundary(h)) {
        R.snapped += uv[size_t(h.idx())] != original[size_t(h.idx())];
        break;
      }
  return R;
}

}  // namespace slitmap
