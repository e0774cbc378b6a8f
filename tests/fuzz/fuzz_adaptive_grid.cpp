// libFuzzer target for the lattice refinement (adaptive_grid.h), slitmap's own conforming
// 2:1 refinement: the input bytes give the grid (columns, rows, levels), which interior row
// edges are slits (Free), whether gamma_0 / gamma_1 are cap rows (Fixed), a size field and
// the target. The result must be all-quad, manifold, consistently oriented and convex in the
// lattice plane, with boundary edges only on Free row edges or on the untouched cap rows and
// one valence-3 vertex per corner template; the only allowed failure is the refinement giving
// up (LatticeRefinementStopped) with a cap row present or past the face limit. A violation aborts.
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <vector>

#include "adaptive_grid_properties.h"
#include "slitmap/util/error.h"

namespace {

using namespace slitmap;

void require(bool ok, const char* what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz_adaptive_grid: property violated: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 6) return 0;
  size_t at = 0;
  auto next = [&]() -> uint8_t { return at < size ? data[at++] : 0; };
  LatticeGrid g;
  g.columns = 4 + next() % 21;  // the remesh uses at least 4 columns
  g.rows = 1 + next() % 12;
  g.levels = next() % 4;
  const uint8_t caps = next(), target_byte = next();
  g.hedge.assign(size_t(g.rows + 1) * size_t(g.columns), LatticeGrid::Interior);
  for (int j = 0; j < g.columns; ++j) {
    g.hedge[size_t(j)] = caps & 1 ? LatticeGrid::Fixed : LatticeGrid::Free;
    g.hedge[size_t(g.rows) * size_t(g.columns) + size_t(j)] = caps & 2 ? LatticeGrid::Fixed : LatticeGrid::Free;
  }
  for (size_t e = size_t(g.columns); e < size_t(g.rows) * size_t(g.columns); ++e)
    if (next() % 5 == 0) g.hedge[e] = LatticeGrid::Free;
  // A slit spans at least two edges (as in the remesh): lone Free edges go.
  for (long r = 1; r < g.rows; ++r)
    for (long j = 0; j < g.columns; ++j)
      if (g.edge(r, j) == LatticeGrid::Free && g.edge(r, j - 1) != LatticeGrid::Free && g.edge(r, j + 1) != LatticeGrid::Free)
        g.hedge[size_t(r) * size_t(g.columns) + size_t(j)] = LatticeGrid::Interior;
  std::vector<uint8_t> field;
  while (at < size) field.push_back(next());
  if (field.empty()) field.push_back(0);
  const long S = g.scale(), P = g.period();
  auto sizeOf = [&](long x0, long y0, long x1, long y1) {
    const size_t i = size_t(((x0 + x1) / 2 % P) * 7 + (y0 + y1) / 2 * 13);
    return double(field[i % field.size()]) / 255.0 * double(std::max(x1 - x0, y1 - y0)) / double(S);
  };
  const double target = 0.02 + double(target_byte) / 255.0;
  const long max_faces = 200000;
  AdaptiveGrid A;
  try {
    A = refineLatticeGrid(g, sizeOf, target, max_faces);
  } catch (const LatticeRefinementStopped& e) {
    // Giving up is allowed past the face limit or at a cap row; any other exception (an
    // InternalError: a hanging point left) is a finding.
    require(e.face_limit || caps != 0, "gave up at a cap row without one");
    return 0;
  }
  const test::Checked c = test::check(g, A);
  const test::Checked base = test::check(g, refineLatticeGrid(g, sizeOf, INFINITY, max_faces));
  require(c.euler == base.euler, "the topology changed (a slit stitched or torn)");
  require(c.bad_edges == 0, "a directed edge used twice");
  require(c.concave == 0, "a concave or degenerate quad");
  long fixed_edges = 0;
  for (const auto e : g.hedge) fixed_edges += e == LatticeGrid::Fixed;
  require(c.stray_boundary == fixed_edges, "a boundary edge off the slits, gamma rows or cap rows");
  require(c.valence3 == A.turns, "a valence-3 vertex that is no corner template's centre");
  long on_fixed_rows = 0;
  for (const auto& p : A.points) on_fixed_rows += ((caps & 1) && p.y == 0) || ((caps & 2) && p.y == long(g.rows) * S);
  require(on_fixed_rows == ((caps & 1) ? g.columns : 0) + ((caps & 2) ? g.columns : 0), "a point added on a cap row");
  return 0;
}
