#include "slitmap/cage/cage.h"

#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/ptexIndices.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/far/topologyRefinerFactory.h>

#include <Eigen/Geometry>
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/repair/mesh_clean.h"
#include "slitmap/map/sparse_solver.h"

using namespace OpenSubdiv;

namespace slitmap {

namespace {

std::unique_ptr<Far::TopologyRefiner> makeRefiner(const QuadMesh& Q) {
  std::vector<int> verts_per_face(Q.quads.size(), 4), indices;
  indices.reserve(Q.quads.size() * 4);
  for (const auto& q : Q.quads) indices.insert(indices.end(), q.begin(), q.end());
  Far::TopologyDescriptor desc;
  desc.numVertices = int(Q.points.size());
  desc.numFaces = int(Q.quads.size());
  desc.numVertsPerFace = verts_per_face.data();
  desc.vertIndicesPerFace = indices.data();
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
  Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Options opts(Sdc::SCHEME_CATMARK, sdc);
  std::unique_ptr<Far::TopologyRefiner> r(Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Create(desc, opts));
  if (!r) throw InternalError("OpenSubdiv rejected the cage topology");
  r->RefineAdaptive(Far::TopologyRefiner::AdaptiveOptions(3));
  return r;
}

// OpenSubdiv's LimitStencilTableFactory::Create static_casts the LimitStencilTableReal<float>
// it builds to the derived LimitStencilTable, which that object is not (undefined behaviour,
// reported by UBSan); the Real<float> factory and table are the same code without the cast.
using LimitFactory = Far::LimitStencilTableFactoryReal<float>;
using LimitTable = Far::LimitStencilTableReal<float>;

struct Samples {
  std::vector<LimitFactory::LocationArray> arrays;
  std::vector<std::vector<float>> s, t;
  std::vector<Eigen::Vector2d> tau;  // per sample, in stencil order
  std::vector<int> face;             // per sample
};

// Samples for fitting and deviation (Targets: only where the surface point with the
// same slit coordinates exists, i.e. not inside a cap's removed one-ring) or for
// tessellation (All: every grid point, slit coordinates as far as they exist).
enum class SampleFaces { All, Targets };

Samples gridSamples(const QuadMesh& Q, int n, bool include_corners, SampleFaces which) {
  Samples S;
  S.s.resize(Q.quads.size());
  S.t.resize(Q.quads.size());
  for (size_t f = 0; f < Q.quads.size(); ++f) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const float s = include_corners ? float(i) / float(n - 1) : (float(i) + 0.5f) / float(n);
        const float t = include_corners ? float(j) / float(n - 1) : (float(j) + 0.5f) / float(n);
        // The target is looked up a hair inside the face: on a slit row both sides of the
        // hole share (u, v), and only the face knows which side it is on.
        const double e = 1e-6;
        Eigen::Vector2d tau;
        if (!quadPointTau(Q, f, std::clamp(double(s), e, 1 - e), std::clamp(double(t), e, 1 - e), tau)) {
          if (which == SampleFaces::Targets) continue;
          tau = quadBilinearTau(Q, f, s, t);
        }
        S.s[f].push_back(s);
        S.t[f].push_back(t);
        S.tau.push_back(tau);
        S.face.push_back(int(f));
      }
  }
  for (size_t f = 0; f < Q.quads.size(); ++f) {
    if (S.s[f].empty()) continue;
    LimitFactory::LocationArray a;
    a.ptexIdx = int(f);  // a pure quad mesh: one ptex face per face
    a.numLocations = int(S.s[f].size());
    a.s = S.s[f].data();
    a.t = S.t[f].data();
    S.arrays.push_back(a);
  }
  return S;
}

// The input point sample k should pass through: the surface at the same slit coordinates.
Eigen::Vector3d targetOf(const Samples& S, size_t k, const DomainLocator& loc) {
  return loc.position(S.tau[k].x(), S.tau[k].y());
}

double diagonal(const QuadMesh& Q) {
  Eigen::Vector3d lo = Q.points[0], hi = lo;
  for (const auto& p : Q.points) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  return (hi - lo).norm();
}

}  // namespace

namespace {
// Deviation of limit points X (one per sample of S) from the input at the samples' slit
// coordinates: area-weighted RMS, per-sample RMS and max, relative to the bbox diagonal.
// Each face's samples stand for its area on the surface (the quad vertices lie on the
// input), so the RMS is the surface integral sqrt(int |e|^2 dA / A), not a per-face
// average that the many tiny faces near a puncture would dilute.
CageDeviation deviationOf(const QuadMesh& Q, const Samples& S, const std::vector<Eigen::Vector3d>& X,
                          const DomainLocator& loc) {
  CageDeviation d;
  double sq = 0, wsq = 0, wsum = 0;
  std::vector<double> face_area(Q.quads.size());
  for (size_t f = 0; f < Q.quads.size(); ++f) {
    const auto& q = Q.quads[f];
    const Eigen::Vector3d a = Q.points[size_t(q[2])] - Q.points[size_t(q[0])], b = Q.points[size_t(q[3])] - Q.points[size_t(q[1])];
    face_area[f] = 0.5 * a.cross(b).norm();
  }
  for (size_t k = 0; k < X.size(); ++k) {
    const double e = (X[k] - targetOf(S, k, loc)).norm();
    sq += e * e;
    wsq += face_area[size_t(S.face[k])] * e * e;
    wsum += face_area[size_t(S.face[k])];
    d.max = std::max(d.max, e);
  }
  const double diag = diagonal(Q);
  d.rms = wsum > 0 ? std::sqrt(wsq / wsum) / diag : 0;
  d.rms_per_sample = std::sqrt(sq / double(std::max<size_t>(1, X.size()))) / diag;
  d.max /= diag;
  return d;
}

// A control point for OpenSubdiv's primvar interpolation (Clear / AddWithWeight).
struct Point3 {
  double p[3] = {0, 0, 0};
  void Clear(void* = nullptr) { p[0] = p[1] = p[2] = 0; }
  void AddWithWeight(const Point3& s, double w) {
    p[0] += w * s.p[0];
    p[1] += w * s.p[1];
    p[2] += w * s.p[2];
  }
};
}  // namespace

CageDeviation limitDeviation(const QuadMesh& Q, const std::vector<Eigen::Vector3d>& P, const TriMesh&,
                             const DomainLocator& loc) {
  auto refiner = makeRefiner(Q);
  Samples S = gridSamples(Q, 5, false, SampleFaces::Targets);
  std::unique_ptr<const LimitTable> table(LimitFactory::Create(*refiner, S.arrays));
  const auto& sizes = table->GetSizes();
  const auto& offsets = table->GetOffsets();
  const auto& idx = table->GetControlIndices();
  const auto& w = table->GetWeights();
  std::vector<Eigen::Vector3d> X(size_t(table->GetNumStencils()), Eigen::Vector3d::Zero());
  for (size_t k = 0; k < X.size(); ++k)
    for (int j = 0; j < sizes[k]; ++j) X[k] += double(w[size_t(offsets[k] + j)]) * P[size_t(idx[size_t(offsets[k] + j)])];
  return deviationOf(Q, S, X, loc);
}

struct LimitSurface::Impl {
  std::unique_ptr<Far::TopologyRefiner> refiner;
  std::unique_ptr<const Far::PatchTable> patches;
  std::unique_ptr<Far::PatchMap> map;
  std::vector<Eigen::Vector3d> points;  // every refinement level, then the local points
};

LimitSurface::LimitSurface(const QuadMesh& Q, const std::vector<Eigen::Vector3d>& P) : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  I.refiner = makeRefiner(Q);
  Far::PatchTableFactory::Options popt(3);
  popt.SetEndCapType(Far::PatchTableFactory::Options::ENDCAP_GREGORY_BASIS);
  popt.SetPatchPrecision<double>();
  I.patches.reset(Far::PatchTableFactory::Create(*I.refiner, popt));
  if (!I.patches) throw InternalError("OpenSubdiv could not build the patch table");
  // Vertices of every refinement level, then the patches' local points.
  const int total = I.refiner->GetNumVerticesTotal(), local = I.patches->GetNumLocalPoints();
  std::vector<Point3> V(size_t(total + local));
  for (size_t i = 0; i < P.size(); ++i)
    for (int c = 0; c < 3; ++c) V[i].p[c] = P[i][c];
  Far::PrimvarRefinerReal<double> primvar(*I.refiner);
  Point3* src = V.data();
  for (int level = 1; level <= I.refiner->GetMaxLevel(); ++level) {
    Point3* dst = src + I.refiner->GetLevel(level - 1).GetNumVertices();
    primvar.Interpolate(level, src, dst);
    src = dst;
  }
  // (PatchTable::ComputeLocalPointValues reads float stencils; these are double.)
  if (local > 0) {
    const Far::StencilTableReal<double>* lp = I.patches->GetLocalPointStencilTable<double>();
    if (!lp) throw InternalError("OpenSubdiv patch table without local point stencils");
    lp->UpdateValues(V.data(), V.data() + total);
  }
  I.points.resize(V.size());
  for (size_t i = 0; i < V.size(); ++i) I.points[i] = Eigen::Vector3d(V[i].p[0], V[i].p[1], V[i].p[2]);
  I.map = std::make_unique<Far::PatchMap>(*I.patches);
}

LimitSurface::~LimitSurface() = default;

void LimitSurface::evaluate(int face, double s, double t, Eigen::Vector3d& P, Eigen::Vector3d* dPds,
                            Eigen::Vector3d* dPdt) const {
  const Impl& I = *impl_;
  s = std::clamp(s, 0.0, 1.0);
  t = std::clamp(t, 0.0, 1.0);
  const Far::PatchTable::PatchHandle* h = I.map->FindPatch(face, s, t);
  if (!h) throw InternalError("OpenSubdiv patch map: no patch at a limit point");
  double wP[20], wDs[20], wDt[20];
  I.patches->EvaluateBasis(*h, s, t, wP, wDs, wDt);
  const Far::ConstIndexArray cvs = I.patches->GetPatchVertices(*h);
  P.setZero();
  if (dPds) dPds->setZero();
  if (dPdt) dPdt->setZero();
  for (int k = 0; k < cvs.size(); ++k) {
    const Eigen::Vector3d& x = I.points[size_t(cvs[k])];
    P += wP[k] * x;
    if (dPds) *dPds += wDs[k] * x;
    if (dPdt) *dPdt += wDt[k] * x;
  }
}

CageDeviation limitDeviationByPatches(const QuadMesh& Q, const std::vector<Eigen::Vector3d>& P, const TriMesh&,
                                      const DomainLocator& loc) {
  const LimitSurface limit(Q, P);
  Samples S = gridSamples(Q, 5, false, SampleFaces::Targets);
  std::vector<Eigen::Vector3d> X;
  X.reserve(S.tau.size());
  for (const auto& a : S.arrays)
    for (int i = 0; i < a.numLocations; ++i) {
      Eigen::Vector3d x;
      limit.evaluate(a.ptexIdx, double(a.s[i]), double(a.t[i]), x);
      X.push_back(x);
    }
  return deviationOf(Q, S, X, loc);
}

Cage buildCage(const TriMesh& M, const SlitMap&, const DomainLocator& loc, const QuadMesh& Q, const CageOptions& opt) {
  Cage C;
  C.quads = Q;
  C.points = Q.points;
  C.unfitted = limitDeviation(Q, C.points, M, loc);
  if (!opt.fit) {
    C.fitted = C.unfitted;
    return C;
  }
  auto refiner = makeRefiner(Q);
  // Samples: a grid per face including its corners (so every cage vertex's limit point is
  // a row) plus interior points.
  Samples S = gridSamples(Q, std::max(2, opt.samples_per_face), true, SampleFaces::Targets);
  std::unique_ptr<const LimitTable> table(LimitFactory::Create(*refiner, S.arrays));
  const int rows = table->GetNumStencils(), cols = int(Q.points.size());
  C.samples = rows;
  std::vector<Eigen::Triplet<double>> trip;
  const auto& sizes = table->GetSizes();
  const auto& offsets = table->GetOffsets();
  const auto& idx = table->GetControlIndices();
  const auto& w = table->GetWeights();
  // Rows are weighted by sqrt of their face's surface area (relative to the mean), so the
  // least squares minimizes the same area-weighted error the deviation reports.
  std::vector<double> row_w(size_t(rows), 1.0);
  {
    std::vector<double> area(Q.quads.size(), 0);
    double mean = 0;
    for (size_t f = 0; f < Q.quads.size(); ++f) {
      const auto& q = Q.quads[f];
      area[f] = 0.5 * (Q.points[size_t(q[2])] - Q.points[size_t(q[0])]).cross(Q.points[size_t(q[3])] - Q.points[size_t(q[1])]).norm();
      mean += area[f] / double(std::max<size_t>(1, Q.quads.size()));
    }
    for (int k = 0; k < rows; ++k) row_w[size_t(k)] = mean > 0 ? std::sqrt(std::max(area[size_t(S.face[size_t(k)])] / mean, 1e-6)) : 1.0;
  }
  Eigen::MatrixXd X(rows, 3);
  for (int k = 0; k < rows; ++k) {
    for (int j = 0; j < sizes[size_t(k)]; ++j)
      trip.emplace_back(k, idx[size_t(offsets[size_t(k)] + j)], row_w[size_t(k)] * double(w[size_t(offsets[size_t(k)] + j)]));
    X.row(k) = row_w[size_t(k)] * targetOf(S, size_t(k), loc).transpose();
  }
  Eigen::SparseMatrix<double> W(rows, cols);
  W.setFromTriplets(trip.begin(), trip.end());
  Eigen::SparseMatrix<double> N = (W.transpose() * W).pruned();
  double trace = 0;
  for (int i = 0; i < cols; ++i) trace += N.coeff(i, i);
  // Cap vertices inside the removed one-ring (no slit coordinates, so no data there) keep
  // their positions on the input: rows P_i = x_i at the mean data weight. Every other vertex
  // gets a 1e-10 ridge toward its quad-mesh position, which only matters where the data
  // leave a direction free.
  std::vector<double> pin(size_t(cols), 1e-10 * trace / cols);
  for (const auto& cap : Q.caps)
    for (size_t f = cap.begin; f < cap.end; ++f)
      for (int v : Q.quads[f])
        if (Q.tau[size_t(v)].x() == cap.u_pole) pin[size_t(v)] = trace / cols;
  Eigen::SparseMatrix<double> reg(cols, cols);
  std::vector<Eigen::Triplet<double>> diag;
  for (int i = 0; i < cols; ++i) diag.emplace_back(i, i, pin[size_t(i)]);
  reg.setFromTriplets(diag.begin(), diag.end());
  N += reg;
  Eigen::SparseMatrix<double> lower = N.triangularView<Eigen::Lower>();
  SpdSolver solver;
  solver.factorize(lower);
  Eigen::MatrixXd B = W.transpose() * X;
  for (int i = 0; i < cols; ++i) B.row(i) += pin[size_t(i)] * Q.points[size_t(i)].transpose();
  for (int c = 0; c < 3; ++c) {
    double res = 0;
    const Eigen::VectorXd x = solver.solve(B.col(c), &res);
    C.solve_residual = std::max(C.solve_residual, res);
    for (int i = 0; i < cols; ++i) C.points[size_t(i)][c] = x[i];
  }
  C.fitted = limitDeviation(Q, C.points, M, loc);
  return C;
}

Cage buildCageChoosingGrading(const TriMesh& M, const SlitMap& S, const DomainLocator& loc, QuadOptions qo,
                              const std::vector<double>& gradings, const CageOptions& opt) {
  if (gradings.empty()) throw InternalError("buildCageChoosingGrading: no grading given");
  Cage best;
  bool have = false, refined = false;
  CageDeviation unrefined;
  bool have_unrefined = false;
  auto consider = [&](Cage&& c) {
    if (!c.quads.adapt.adapted && (!have_unrefined || c.fitted.rms < unrefined.rms)) {
      unrefined = c.fitted;
      have_unrefined = true;
    }
    if (!have || c.fitted.rms < best.fitted.rms) {
      best = std::move(c);
      have = true;
    }
  };
  for (double g : gradings) {
    qo.grading = g;
    const QuadMesh q = quadRemesh(M, S, loc, qo);
    const bool adapted = q.adapt.adapted;
    Cage c = buildCage(M, S, loc, q, opt);
    c.grading = g;
    consider(std::move(c));
    if (!adapted) continue;
    refined = true;
    QuadOptions plain = qo;
    plain.adapt = QuadOptions::Adapt::None;
    plain.max_edge = 0;
    Cage u = buildCage(M, S, loc, quadRemesh(M, S, loc, plain), opt);
    u.grading = g;
    consider(std::move(u));
  }
  best.compared_unadapted = refined;
  best.fitted_unadapted = unrefined;
  return best;
}

void writeCageObj(const std::string& path, const QuadMesh& Q, const std::vector<Eigen::Vector3d>& P,
                  const std::vector<std::array<Eigen::Vector2d, 4>>* uv) {
  if (uv && uv->size() != Q.quads.size()) throw InternalError("writeCageObj: one UV quadruple per face expected");
  writeAtomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(fileMessage(path, "cannot open output for writing"));
    std::fprintf(f, "# slitmap %s Catmull-Clark cage (OpenSubdiv: CATMARK, boundary EDGE_AND_CORNER)%s\n", SLITMAP_VERSION,
                 uv ? ", vt = atlas UV per face corner" : "");
    for (const auto& p : P) std::fprintf(f, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    if (uv)
      for (const auto& q : *uv)
        for (const auto& t : q) std::fprintf(f, "vt %.17g %.17g\n", t.x(), t.y());
    for (size_t i = 0; i < Q.quads.size(); ++i) {
      const auto& q = Q.quads[i];
      if (!uv) {
        std::fprintf(f, "f %d %d %d %d\n", q[0] + 1, q[1] + 1, q[2] + 1, q[3] + 1);
        continue;
      }
      const size_t b = 4 * i + 1;
      std::fprintf(f, "f %d/%zu %d/%zu %d/%zu %d/%zu\n", q[0] + 1, b, q[1] + 1, b + 1, q[2] + 1, b + 2, q[3] + 1, b + 3);
    }
    const bool bad = std::ferror(f) != 0;
    std::fclose(f);
    if (bad) throw InputError(fileMessage(path, "write failed"));
  });
}

Tessellation limitTessellation(const QuadMesh& Q, const std::vector<Eigen::Vector3d>& P, int level) {
  if (level < 0 || level > 6) throw InputError("--level must be between 0 and 6");
  auto refiner = makeRefiner(Q);
  const int n = (1 << level) + 1;
  Samples S = gridSamples(Q, n, true, SampleFaces::All);
  std::unique_ptr<const LimitTable> table(LimitFactory::Create(*refiner, S.arrays));
  const auto& sizes = table->GetSizes();
  const auto& offsets = table->GetOffsets();
  const auto& idx = table->GetControlIndices();
  const auto& w = table->GetWeights();
  Tessellation T;
  for (int k = 0; k < table->GetNumStencils(); ++k) {
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (int j = 0; j < sizes[size_t(k)]; ++j) x += double(w[size_t(offsets[size_t(k)] + j)]) * P[size_t(idx[size_t(offsets[size_t(k)] + j)])];
    T.points.push_back(x);
  }
  T.tau = S.tau;
  T.triangles = faceGridTriangles(Q.quads.size(), n);
  return T;
}

std::vector<std::array<int, 3>> faceGridTriangles(size_t faces, int n) {
  std::vector<std::array<int, 3>> T;
  T.reserve(faces * size_t(2 * (n - 1) * (n - 1)));
  for (size_t face = 0; face < faces; ++face) {
    const int base = int(face) * n * n;
    for (int i = 0; i + 1 < n; ++i)
      for (int j = 0; j + 1 < n; ++j) {
        // Sample (i, j) is (s, t) = (i, j) / (n - 1): counter-clockwise as the cage face.
        const int a = base + i * n + j, b = base + (i + 1) * n + j, c = base + (i + 1) * n + j + 1, d = base + i * n + j + 1;
        T.push_back({a, b, c});
        T.push_back({a, c, d});
      }
  }
  return T;
}

void writeLimitObj(const std::string& path, const QuadMesh& Q, const std::vector<Eigen::Vector3d>& P, int level,
                   double log_rho) {
  const Tessellation T = limitTessellation(Q, P, level);
  // Patches evaluate their shared edges separately (float stencil weights: equal to ~1e-7
  // of the coordinates): merge points within 1e-6 of the diagonal so the OBJ is one
  // connected surface; texture coordinates stay per patch point (the seam keeps U = 0 and 1).
  Eigen::Vector3d lo = T.points.empty() ? Eigen::Vector3d::Zero() : T.points[0], hi = lo;
  for (const auto& x : T.points) { lo = lo.cwiseMin(x); hi = hi.cwiseMax(x); }
  const std::vector<int> rep = weldVertices(T.points, 1e-6 * (hi - lo).norm());
  std::vector<int> vid(T.points.size(), -1);
  std::vector<size_t> unique;
  for (size_t i = 0; i < T.points.size(); ++i) {
    if (vid[size_t(rep[i])] < 0) {
      vid[size_t(rep[i])] = int(unique.size());
      unique.push_back(size_t(rep[i]));
    }
    vid[i] = vid[size_t(rep[i])];
  }
  writeAtomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(fileMessage(path, "cannot open output for writing"));
    std::fprintf(f, "# slitmap %s limit surface, level %d, (U, V) = slit coordinates\n", SLITMAP_VERSION, level);
    for (size_t i : unique) std::fprintf(f, "v %.17g %.17g %.17g\n", T.points[i].x(), T.points[i].y(), T.points[i].z());
    for (const auto& t : T.tau) std::fprintf(f, "vt %.17g %.17g\n", t.y() / (2 * M_PI), t.x() / log_rho);
    for (const auto& t : T.triangles)
      std::fprintf(f, "f %d/%d %d/%d %d/%d\n", vid[size_t(t[0])] + 1, t[0] + 1, vid[size_t(t[1])] + 1, t[1] + 1,
                   vid[size_t(t[2])] + 1, t[2] + 1);
    const bool bad = std::ferror(f) != 0;
    std::fclose(f);
    if (bad) throw InputError(fileMessage(path, "write failed"));
  });
}

}  // namespace slitmap
