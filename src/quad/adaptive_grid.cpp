#include "slitmap/quad/adaptive_grid.h"

#include <algorithm>
#include <limits>
#include <map>
#include <set>
#include <tuple>

#include "slitmap/util/error.h"

namespace slitmap {

namespace {

enum Side { kShared = 0, kAbove = 1, kBelow = 2 };
enum EdgeId { kTop = 0, kRight = 1, kBottom = 2, kLeft = 3 };

struct Face {
  long x0, y0, x1, y1;  // x1 may equal the period
  int level;            // split-in-four steps since the base cell
  bool alive = true;
  int corner = -1;      // corner template: the corner its lines meet at (0 (x0,y0), 1 (x1,y0), 2 (x1,y1), 3 (x0,y1))
  long cx = 0, cy = 0;  // the template's centre
};

struct Tees {
  std::vector<long> e[4];  // hanging points on top, right, bottom, left (x on top/bottom, y on left/right)
  size_t vertical() const { return e[kTop].size() + e[kBottom].size(); }
  size_t horizontal() const { return e[kLeft].size() + e[kRight].size(); }
};

class Refiner {
 public:
  Refiner(const LatticeGrid& g, long max_faces)
      : g_(g), S_(g.scale()), P_(g.period()), Y_(long(g.rows) * g.scale()), max_faces_(max_faces),
        above_(size_t(Y_) + 1), below_(size_t(Y_) + 1), vertical_(size_t(P_)),
        cells_(size_t(g.rows) * size_t(g.columns)) {
    for (long r = 0; r <= g.rows; ++r)
      for (long j = 0; j < g.columns; ++j) addPoint(j * S_, r * S_, kShared);
    for (long r = 0; r < g.rows; ++r)
      for (long j = 0; j < g.columns; ++j) newFace(j * S_, r * S_, (j + 1) * S_, (r + 1) * S_, 0);
  }

  void refineRound(const LatticeFaceSize& size, double target) {
    std::vector<size_t> pick;
    for (size_t i = 0; i < faces_.size(); ++i) {
      const Face& f = faces_[i];
      if (!f.alive || f.corner >= 0 || (f.x1 - f.x0 < 2 && f.y1 - f.y0 < 2) || !refinable(f)) continue;
      if (size(f.x0, f.y0, f.x1, f.y1) > target) pick.push_back(i);
    }
    // Faces under 2:1 split in four; longer faces (2:1 and more) across their long side only,
    // which makes them squarer.
    for (size_t i : pick) {
      const Face f = faces_[i];
      const long w = f.x1 - f.x0, h = f.y1 - f.y0;
      std::vector<long> xs, ys;
      if (w >= 2 && 2 * w > h) xs.push_back((f.x0 + f.x1) / 2);
      if (h >= 2 && 2 * h > w) ys.push_back((f.y0 + f.y1) / 2);
      if (xs.empty() && ys.empty()) (w >= h ? xs : ys).push_back(w >= h ? (f.x0 + f.x1) / 2 : (f.y0 + f.y1) / 2);
      splitGrid(i, xs, ys, f.level + 1, false);
      ++out_.refined;
      out_.levels_used = std::max(out_.levels_used, f.level + 1);
    }
    resolveAll();
  }

  AdaptiveGrid finish();

 private:
  bool needsCopies(long x, long y) const {
    if (y % S_ != 0) return false;
    const long r = y / S_;
    if (r <= 0 || r >= g_.rows) return false;
    const long j = x / S_;
    if (x % S_ != 0) return g_.edge(r, j) == LatticeGrid::Free;
    return g_.edge(r, j - 1) == LatticeGrid::Free && g_.edge(r, j) == LatticeGrid::Free;
  }
  // A point added by a face: on its top edge it is the copy of the faces below the row.
  void addPoint(long x, long y, Side made_by) {
    x %= P_;
    const bool copies = needsCopies(x, y);
    if (!copies || made_by != kAbove) below_[size_t(y)].insert(x);
    if (!copies || made_by != kBelow) above_[size_t(y)].insert(x);
    vertical_[size_t(x)].insert(y);
  }
  static void inRange(const std::set<long>& s, long lo, long hi, std::vector<long>& out) {
    for (auto it = s.upper_bound(lo); it != s.end() && *it < hi; ++it) out.push_back(*it);
  }
  Tees tees(const Face& f) const {
    Tees t;
    inRange(below_[size_t(f.y0)], f.x0, f.x1, t.e[kTop]);
    inRange(above_[size_t(f.y1)], f.x0, f.x1, t.e[kBottom]);
    inRange(vertical_[size_t(f.x0 % P_)], f.y0, f.y1, t.e[kLeft]);
    inRange(vertical_[size_t(f.x1 % P_)], f.y0, f.y1, t.e[kRight]);
    return t;
  }
  LatticeGrid::Edge kind(const Face& f, int e) const {
    const long y = e == kTop ? f.y0 : f.y1;
    if ((e != kTop && e != kBottom) || y % S_ != 0) return LatticeGrid::Interior;
    return g_.edge(y / S_, f.x0 / S_);
  }
  bool refinable(const Face& f) const {  // not within two rows of a cap row
    const long r = f.y0 / S_, j = f.x0 / S_;
    for (long rr = std::max(0L, r - 2); rr <= std::min(long(g_.rows), r + 3); ++rr)
      if (g_.edge(rr, j) == LatticeGrid::Fixed) return false;
    return true;
  }
  // Base cells a column line starting at face f crosses before it ends on a Free edge (up or
  // down); "infinite" when it would reach a Fixed one.
  long runLength(const Face& f, bool up) const {
    const long j = f.x0 / S_;
    long r = f.y0 / S_, k = 0;
    for (;; ++k, r += up ? -1 : 1) {
      const LatticeGrid::Edge e = g_.edge(up ? r : r + 1, j);
      if (e == LatticeGrid::Free) return k;
      if (e == LatticeGrid::Fixed) return std::numeric_limits<long>::max();
    }
  }
  // Does the face across edge e of f (top or bottom) span f's columns and hold exactly one
  // hanging point, on side `he`, so the two row lines can join in a U?
  bool rowLinePartner(const Face& f, int e, int he) const {
    if (kind(f, e) != LatticeGrid::Interior) return false;
    for (size_t i : cells_[e == kTop ? cellOf(f.x0, f.y0 - 1) : cellOf(f.x0, f.y1)]) {
      const Face& g = faces_[i];
      if (!g.alive || g.corner >= 0 || g.x0 != f.x0 || g.x1 != f.x1 || (e == kTop ? g.y1 != f.y0 : g.y0 != f.y1)) continue;
      const Tees t = tees(g);
      return t.vertical() == 0 && t.horizontal() == 1 && t.e[he].size() == 1 && 2 * (g.y1 - g.y0) >= (f.y1 - f.y0) &&
             (g.y1 - g.y0) <= 2 * (f.y1 - f.y0);
    }
    return false;
  }
  size_t cellOf(long x, long y) const { return size_t(y / S_) * size_t(g_.columns) + size_t((x % P_) / S_); }
  void newFace(long x0, long y0, long x1, long y1, int level) {
    if (alive_ >= max_faces_) throw LatticeRefinementStopped("adaptive grid: more than " + std::to_string(max_faces_) + " faces", true);
    faces_.push_back({x0, y0, x1, y1, level});
    ++alive_;
    cells_[cellOf(x0, y0)].push_back(faces_.size() - 1);
  }
  void enqueue(size_t cell, long lo, long hi, bool along_x, long edge_at, bool want_high) {
    for (size_t i : cells_[cell]) {
      const Face& f = faces_[i];
      if (!f.alive) continue;
      if (along_x) {
        if ((want_high ? f.y1 : f.y0) != edge_at || f.x1 < lo || f.x0 > hi) continue;
      } else {
        if (((want_high ? f.x1 : f.x0) % P_) != edge_at || f.y1 < lo || f.y0 > hi) continue;
      }
      pending_.insert(i);
    }
  }
  // The faces across edge e of f that touch the point at `at` (x on top/bottom, y on left/right).
  void enqueueAcross(const Face& f, int e, long at) {
    if (kind(f, e) != LatticeGrid::Interior) return;
    if (e == kTop) enqueue(cellOf(f.x0, f.y0 - 1), at, at, true, f.y0, true);
    if (e == kBottom) enqueue(cellOf(f.x0, f.y1), at, at, true, f.y1, false);
    if (e == kLeft) enqueue(cellOf(f.x0 + P_ - 1, f.y0), at, at, false, f.x0 % P_, true);
    if (e == kRight) enqueue(cellOf(f.x1, f.y0), at, at, false, f.x1 % P_, false);
  }
  // pass: a line carried through (counted as a pass split), else a refinement step.
  void splitGrid(size_t i, std::vector<long> xs, std::vector<long> ys, int child_level, bool pass);
  void makeCorner(size_t i, int vertical_edge, long xp, int horizontal_edge, long yq) {
    Face& f = faces_[i];
    f.corner = vertical_edge == kTop ? (horizontal_edge == kLeft ? 0 : 1) : (horizontal_edge == kRight ? 2 : 3);
    f.cx = xp;
    f.cy = yq;
    ++out_.turns;
  }
  void resolve(size_t i);
  void resolveAll() {
    while (!pending_.empty()) {
      const size_t i = *pending_.begin();
      pending_.erase(pending_.begin());
      resolve(i);
    }
  }

  const LatticeGrid& g_;
  const long S_, P_, Y_, max_faces_;
  long alive_ = 0;                             // live faces (the limit counts these)
  std::vector<std::set<long>> above_, below_;  // per row line y: points seen by the faces above / below it
  std::vector<std::set<long>> vertical_;       // per column line x: the points on it
  std::vector<Face> faces_;
  std::vector<std::vector<size_t>> cells_;     // the faces inside each base cell
  std::set<size_t> pending_;                   // faces that may have hanging points
  AdaptiveGrid out_;
};

void Refiner::splitGrid(size_t i, std::vector<long> xs, std::vector<long> ys, int child_level, bool pass) {
  const Face f = faces_[i];
  faces_[i].alive = false;
  --alive_;
  if (f.corner >= 0) --out_.turns;
  std::vector<long> X{f.x0}, Y{f.y0};
  X.insert(X.end(), xs.begin(), xs.end());
  Y.insert(Y.end(), ys.begin(), ys.end());
  X.push_back(f.x1);
  Y.push_back(f.y1);
  for (size_t b = 0; b < Y.size(); ++b)
    for (size_t a = 0; a < X.size(); ++a) {
      if ((a == 0 || a + 1 == X.size()) && (b == 0 || b + 1 == Y.size())) continue;
      addPoint(X[a], Y[b], b == 0 ? kBelow : b + 1 == Y.size() ? kAbove : kShared);
    }
  for (long x : xs) {
    enqueueAcross(f, kTop, x);
    enqueueAcross(f, kBottom, x);
  }
  for (long y : ys) {
    enqueueAcross(f, kLeft, y);
    enqueueAcross(f, kRight, y);
  }
  // The new faces are checked too: a neighbour may have put points on their edges already
  // (two faces split in the same round, or a pass beside an earlier one).
  for (size_t b = 0; b + 1 < Y.size(); ++b)
    for (size_t a = 0; a + 1 < X.size(); ++a) {
      newFace(X[a], Y[b], X[a + 1], Y[b + 1], child_level);
      pending_.insert(faces_.size() - 1);
    }
  if (pass && xs.size() + ys.size() == 1) ++out_.passes;
}

void Refiner::resolve(size_t i) {
  if (!faces_[i].alive) return;
  const Face f = faces_[i];
  const Tees t = tees(f);
  const size_t nv = t.vertical(), nh = t.horizontal();
  if (f.corner >= 0) {
    const int ve = f.corner <= 1 ? kTop : kBottom, he = (f.corner == 0 || f.corner == 3) ? kLeft : kRight;
    if (nv == 1 && nh == 1 && t.e[ve].size() == 1 && t.e[ve][0] == f.cx && t.e[he].size() == 1 && t.e[he][0] == f.cy) return;
    // It received another point: the template goes, every line passes (below).
  }
  if (nv + nh == 0) return;
  const long w = f.x1 - f.x0, h = f.y1 - f.y0;
  const bool squarish = w <= 2 * h && h <= 2 * w;  // corner templates only there: no sliver quads
  if (f.corner < 0 && nv == 1 && nh == 1 && squarish) {
    const int ve = t.e[kTop].empty() ? kBottom : kTop, he = t.e[kLeft].empty() ? kRight : kLeft;
    const long xp = t.e[ve][0], yq = t.e[he][0];
    if (4 * (xp - f.x0) >= w && 4 * (f.x1 - xp) >= w && 4 * (yq - f.y0) >= h && 4 * (f.y1 - yq) >= h) {
      makeCorner(i, ve, xp, he, yq);
      return;
    }
  }
  auto middle = [](long p, long lo, long hi) { return 4 * (p - lo) >= hi - lo && 4 * (hi - p) >= hi - lo; };
  if (f.corner < 0 && nv == 0 && nh == 1 && w >= 2 && squarish &&
      middle(t.e[t.e[kLeft].empty() ? kRight : kLeft][0], f.y0, f.y1)) {
    // A row line turns into a column line, towards the nearer boundary it can end on.
    const int he = t.e[kLeft].empty() ? kRight : kLeft;
    const long up = runLength(f, true), down = runLength(f, false);
    // Two row lines leaving side by side make a U: the face above or below with the same
    // single hanging point turns to meet this one, so no column line is left over.
    int ve = -1;
    for (int e : {kTop, kBottom})
      if (ve < 0 && rowLinePartner(f, e, he)) ve = e;
    if (ve >= 0 || up != std::numeric_limits<long>::max() || down != std::numeric_limits<long>::max()) {
      if (ve < 0) ve = up < down ? kTop : kBottom;
      const long xm = (f.x0 + f.x1) / 2;
      addPoint(xm, ve == kTop ? f.y0 : f.y1, ve == kTop ? kBelow : kAbove);
      enqueueAcross(f, ve, xm);
      makeCorner(i, ve, xm, he, t.e[he][0]);
      return;
    }
  }
  if (f.corner < 0 && nv == 1 && nh == 0) {
    const int ve = t.e[kTop].empty() ? kBottom : kTop, opposite = ve == kTop ? kBottom : kTop;
    if (kind(f, opposite) == LatticeGrid::Fixed && h >= 2 && squarish && middle(t.e[ve][0], f.x0, f.x1)) {
      // A column line about to reach a cap row turns into a row line instead.
      const long ym = (f.y0 + f.y1) / 2;
      addPoint(f.x1, ym, kShared);
      enqueueAcross(f, kRight, ym);
      makeCorner(i, ve, t.e[ve][0], kRight, ym);
      return;
    }
  }
  std::vector<long> xs(t.e[kTop]), ys(t.e[kLeft]);
  xs.insert(xs.end(), t.e[kBottom].begin(), t.e[kBottom].end());
  ys.insert(ys.end(), t.e[kRight].begin(), t.e[kRight].end());
  std::sort(xs.begin(), xs.end());
  std::sort(ys.begin(), ys.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  ys.erase(std::unique(ys.begin(), ys.end()), ys.end());
  for (int e : {kTop, kBottom})
    if (kind(f, e) == LatticeGrid::Fixed && !xs.empty()) throw LatticeRefinementStopped("adaptive grid: a line reaches a cap's row", false);
  splitGrid(i, xs, ys, f.level, true);
}

AdaptiveGrid Refiner::finish() {
  // Corners of the final quads, each with its side: a point on a slit row is the copy of the
  // face it belongs to.
  using Key = std::tuple<long, long, int>;  // (y, x, side)
  std::vector<std::array<Key, 4>> quads;
  auto key = [&](const Face& f, long x, long y) {
    x %= P_;
    const int side = needsCopies(x, y) ? (y == f.y0 ? kBelow : kAbove) : kShared;
    return Key{y, x, side};
  };
  for (const auto& cell : cells_) {
    std::vector<size_t> order;
    for (size_t i : cell)
      if (faces_[i].alive) order.push_back(i);
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      return std::tie(faces_[a].y0, faces_[a].x0) < std::tie(faces_[b].y0, faces_[b].x0);
    });
    for (size_t i : order) {
      const Face& f = faces_[i];
      const Tees t = tees(f);
      const Key c[4] = {key(f, f.x0, f.y0), key(f, f.x1, f.y0), key(f, f.x1, f.y1), key(f, f.x0, f.y1)};
      if (f.corner < 0) {
        if (t.vertical() + t.horizontal() != 0) throw InternalError("adaptive grid: a hanging point was left");
        quads.push_back({c[0], c[1], c[2], c[3]});
        continue;
      }
      const int k = f.corner;
      // The points on edge k (from corner k to k + 1) and on edge k - 1 (into corner k).
      auto onEdge = [&](int e) {
        switch (e) {
          case kTop: return key(f, f.cx, f.y0);
          case kRight: return key(f, f.x1, f.cy);
          case kBottom: return key(f, f.cx, f.y1);
          default: return key(f, f.x0, f.cy);
        }
      };
      const Key p = onEdge(k), q = onEdge((k + 3) % 4), ctr{f.cy, f.cx % P_, kShared};
      quads.push_back({c[k], p, ctr, q});
      quads.push_back({p, c[(k + 1) % 4], c[(k + 2) % 4], ctr});
      quads.push_back({ctr, c[(k + 2) % 4], c[(k + 3) % 4], q});
    }
  }
  std::map<Key, int> index;
  for (const auto& q : quads)
    for (const Key& k : q) index.emplace(k, 0);
  for (auto& [k, id] : index) {
    id = int(out_.points.size());
    out_.points.push_back({std::get<1>(k), std::get<0>(k), std::get<2>(k)});
  }
  for (const auto& q : quads) out_.quads.push_back({index[q[0]], index[q[1]], index[q[2]], index[q[3]]});
  return out_;
}

}  // namespace

AdaptiveGrid refineLatticeGrid(const LatticeGrid& grid, const LatticeFaceSize& size, double target, long max_faces) {
  if (grid.columns < 4 || grid.rows < 1 || grid.levels < 0 || grid.levels > 8 ||
      grid.hedge.size() != size_t(grid.rows + 1) * size_t(grid.columns))
    throw InternalError("refineLatticeGrid: bad grid");
  for (long j = 0; j < grid.columns; ++j)  // lines must end: rows 0 and `rows` are boundaries
    if (grid.edge(0, j) == LatticeGrid::Interior || grid.edge(grid.rows, j) == LatticeGrid::Interior)
      throw InternalError("refineLatticeGrid: the first and last rows must be Free or Fixed");
  Refiner R(grid, max_faces);
  for (int round = 1; round <= 2 * grid.levels; ++round) R.refineRound(size, target);
  return R.finish();
}

}  // namespace slitmap
