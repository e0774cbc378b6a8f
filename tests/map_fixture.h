// Runs clean -> topology -> slit map on a generated mesh, in memory.
#pragma once

#include "slitmap/io/generate.h"
#include "slitmap/map/map_quality.h"
#include "slitmap/repair/mesh_clean.h"
#include "slitmap/map/slit_map.h"
#include "slitmap/repair/topology.h"

namespace slitmap::test {

struct Mapped {
  TriMesh mesh;
  TopologyResult topo;
  SlitMap map;
};

inline Mapped mapMesh(const SourceMesh& s, int outer = 0, int inner = 1, SolverKind solver = SolverKind::Auto) {
  Mapped m;
  m.mesh = cleanMesh(s).mesh;
  m.topo = prepareTopology(m.mesh, {}, "test");
  Progress p(true);
  SlitMapOptions o;
  o.outer = outer;
  o.inner = inner;
  o.solver = solver;
  m.map = computeSlitMap(m.mesh, m.topo.loops, o, p, "test");
  return m;
}

}  // namespace slitmap::test
