// Accuracy against closed-form moduli and conformal invariance, with convergence under
// refinement (edge length halved twice), with the direct solver (Accuracy.*) and with the
// AMG-PCG path (AccuracyAmg.*: the same bounds).
#include <cmath>

#include "map_fixture.h"
#include "test_util.h"

using namespace slitmap;
using slitmap::test::mapMesh;

namespace {

// Unit disk minus the disk |z - c| <= r: a Moebius map z -> (z - a) / (1 - a z) with a the
// common symmetric point makes it concentric; the image radius of c + r is rho.
double eccentricLogRho(double c, double r) {
  const double B = 1 + c * c - r * r;
  const double a = (B - std::sqrt(B * B - 4 * c * c)) / (2 * c);
  const double x = c + r;
  return std::log(std::abs((x - a) / (1 - a * x)));
}

struct Case {
  const char* name;
  std::function<SourceMesh(double)> make;
  double exact;
  double h0;
};

void checkConvergence(const Case& c, SolverKind solver = SolverKind::Cholmod) {
  double err[3];
  size_t verts[3];
  for (int l = 0; l < 3; ++l) {
    const double h = c.h0 / std::pow(2.0, l);
    auto m = mapMesh(c.make(h), 0, 1, solver);
    EXPECT_EQ(m.map.solver, solver == SolverKind::Amg ? "hypre-boomeramg-pcg" : "cholmod-supernodal");
    EXPECT_LE(std::max(m.map.residual_u, m.map.residual_v), 1e-10);
    err[l] = std::abs(m.map.log_rho - c.exact);
    verts[l] = m.mesh.n_vertices();
    EXPECT_EQ(measureMapQuality(m.mesh, parallelCoordinates(m.mesh, m.map)).flipped_triangles, 0);
  }
  std::printf("%-10s exact %.9f  errors %.3e (%zu v)  %.3e (%zu v)  %.3e (%zu v)\n", c.name, c.exact, err[0], verts[0],
              err[1], verts[1], err[2], verts[2]);
  EXPECT_GT(err[0] / err[1], 3.0) << c.name;
  EXPECT_GT(err[1] / err[2], 3.0) << c.name;
  EXPECT_LT(err[2], 2e-4) << c.name << " at " << verts[2] << " vertices";
}

}  // namespace

TEST(Accuracy, ConcentricAnnulus) {
  checkConvergence({"annulus",
                    [](double h) { return meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0, 0}, 0.4)}, h); },
                    std::log(0.4), 0.07});
}

TEST(Accuracy, EccentricAnnulus) {
  checkConvergence({"eccentric",
                    [](double h) { return meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0.3, 0}, 0.3)}, h); },
                    eccentricLogRho(0.3, 0.3), 0.07});
}

TEST(Accuracy, Cylinder) {
  // Radius 1, height 2: the conformal annulus has log rho = -H / r.
  checkConvergence({"cylinder", [](double h) { return meshCylinder(1.0, 2.0, h); }, -2.0, 0.16});
}

// The AMG-PCG path: hypre is part of the build (tools/setup.sh), so these never skip.
TEST(AccuracyAmg, ConcentricAnnulus) {
  checkConvergence({"annulus",
                    [](double h) { return meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0, 0}, 0.4)}, h); },
                    std::log(0.4), 0.07}, SolverKind::Amg);
}

TEST(AccuracyAmg, EccentricAnnulus) {
  checkConvergence({"eccentric",
                    [](double h) { return meshPlanarDomain(circleCurve({0, 0}, 1.0), {circleCurve({0.3, 0}, 0.3)}, h); },
                    eccentricLogRho(0.3, 0.3), 0.07}, SolverKind::Amg);
}

TEST(AccuracyAmg, Cylinder) {
  // Radius 1, height 2: the conformal annulus has log rho = -H / r.
  checkConvergence({"cylinder", [](double h) { return meshCylinder(1.0, 2.0, h); }, -2.0, 0.16}, SolverKind::Amg);
}

TEST(Accuracy, MoebiusSanity) {
  // Concentric case of the formula: c -> 0 gives log r.
  EXPECT_NEAR(eccentricLogRho(1e-7, 0.4), std::log(0.4), 1e-6);
}

namespace {

struct Invariants {
  double log_rho;
  std::vector<double> level, length, offset;  // per hole in planar order
};

// Maps a planar circle domain or its stereographic image; loops are matched to the planar
// holes by centroid so the invariants are compared hole by hole.
Invariants invariants(double h, bool sphere, SolverKind solver = SolverKind::Cholmod) {
  const std::vector<Eigen::Vector2d> centers = {{0.4, 0.1}, {-0.35, 0.3}, {-0.1, -0.45}};
  SourceMesh s = makePlanarThreeHoles(h);
  if (sphere) stereographicToSphere(s);
  TriMesh M = cleanMesh(s).mesh;
  auto topo = prepareTopology(M, {}, "x");
  auto project = [&](const Eigen::Vector2d& p) -> Eigen::Vector3d {
    if (!sphere) return {p.x(), p.y(), 0};
    const double q = 1 + p.squaredNorm();
    return {2 * p.x() / q, 2 * p.y() / q, (p.squaredNorm() - 1) / q};
  };
  std::vector<int> hole_loop;
  for (const auto& c : centers) {
    int best = -1;
    double bd = 1e9;
    for (size_t k = 0; k < topo.loops.size(); ++k) {
      const double d = (topo.loops[k].centroid - project(c)).norm();
      if (d < bd) { bd = d; best = int(k); }
    }
    hole_loop.push_back(best);
  }
  int outer = -1;
  for (int k = 0; k < 4; ++k)
    if (std::find(hole_loop.begin(), hole_loop.end(), k) == hole_loop.end()) outer = k;
  Progress p(true);
  SlitMapOptions o;
  o.outer = outer;
  o.inner = hole_loop[0];
  o.solver = solver;
  SlitMap S = computeSlitMap(M, topo.loops, o, p, "x");
  Invariants inv;
  inv.log_rho = S.log_rho;
  for (int i = 1; i < 3; ++i) {
    const int k = hole_loop[size_t(i)];
    inv.level.push_back(S.level[size_t(k)]);
    inv.length.push_back(S.v_max[size_t(k)] - S.v_min[size_t(k)]);
    inv.offset.push_back(reduceAngle(S.v_min[size_t(k)] - S.v_min[size_t(hole_loop[1])]));
  }
  return inv;
}

double maxDiff(const Invariants& a, const Invariants& b) {
  double d = std::abs(a.log_rho - b.log_rho);
  for (size_t i = 0; i < a.level.size(); ++i) {
    d = std::max(d, std::abs(a.level[i] - b.level[i]));
    d = std::max(d, std::abs(a.length[i] - b.length[i]));
    const double o = std::abs(a.offset[i] - b.offset[i]);
    d = std::max(d, std::min(o, 2 * M_PI - o));
  }
  return d;
}

}  // namespace

namespace {
void checkInvariance(SolverKind solver) {
  double diff[3];
  for (int l = 0; l < 3; ++l) {
    const double h = 0.08 / std::pow(2.0, l);
    diff[l] = maxDiff(invariants(h, false, solver), invariants(h, true, solver));
  }
  std::printf("plane vs sphere fingerprint difference: %.3e %.3e %.3e\n", diff[0], diff[1], diff[2]);
  EXPECT_LT(diff[2], 5e-3);
  EXPECT_LT(diff[2], diff[0] / 3);
}
}  // namespace

TEST(Accuracy, ConformalInvarianceUnderStereographicProjection) { checkInvariance(SolverKind::Cholmod); }

TEST(AccuracyAmg, ConformalInvarianceUnderStereographicProjection) { checkInvariance(SolverKind::Amg); }

// The two paths solve the same system: on the finest planar mesh the invariants agree to
// far below the discretization error.
TEST(AccuracyAmg, InvariantsAgreeWithTheDirectSolver) {
  EXPECT_LT(maxDiff(invariants(0.02, false, SolverKind::Cholmod), invariants(0.02, false, SolverKind::Amg)), 1e-8);
}
