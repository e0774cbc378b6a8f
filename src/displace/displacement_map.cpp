#include "slitmap/displace/displacement_map.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "slitmap/atlas/bake.h"
#include "slitmap/displace/surface_distance.h"
#include "slitmap/repair/mesh_clean.h"
#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"

namespace slitmap {

DisplacementMode parseDisplacementMode(const std::string& name) {
  if (name == "vector") return DisplacementMode::Vector;
  if (name == "normal") return DisplacementMode::Normal;
  throw InputError("--displacement-mode must be vector or normal, got '" + name + "'");
}

std::string displacementModeName(DisplacementMode m) { return m == DisplacementMode::Vector ? "vector" : "normal"; }

namespace {

// Slit coordinates of (s, t) looked up a hair inside face f: on a slit row both sides of
// the hole share (u, v), and only the face knows its side. Inside a cap's removed one-ring
// (no slit coordinates) the bilinear corner coordinates stand in, which the locator snaps
// to the puncture's rim.
Eigen::Vector2d insideTau(const QuadMesh& Q, int f, double s, double t) {
  const double e = 1e-6;
  Eigen::Vector2d tau;
  if (!quadPointTau(Q, size_t(f), std::clamp(s, e, 1 - e), std::clamp(t, e, 1 - e), tau)) tau = quadBilinearTau(Q, size_t(f), s, t);
  return tau;
}

double wrapPi(double d) { return d - 2 * M_PI * std::round(d / (2 * M_PI)); }

struct LimitFrame {
  Eigen::Vector3d P, T, B, N;
};

// The limit point and its (T, B, N) frame at (f, s, t) (header: T along dP/dv).
LimitFrame frameAt(const DisplacementContext& c, int f, double s, double t) {
  LimitFrame F;
  Eigen::Vector3d Ps, Pt;
  c.limit.evaluate(f, s, t, F.P, &Ps, &Pt);
  F.N = Ps.cross(Pt);
  if (!(F.N.norm() > 0)) F.N = Eigen::Vector3d::UnitZ();
  F.N.normalize();
  // dtau/d(s, t) by central differences inside the face (exact on grid faces: bilinear).
  const double h = 1e-4, e = 1e-6;
  const double s0 = std::max(e, s - h), s1 = std::min(1 - e, s + h), t0 = std::max(e, t - h), t1 = std::min(1 - e, t + h);
  const Eigen::Vector2d a = insideTau(c.topology, f, s1, t) - insideTau(c.topology, f, s0, t);
  const Eigen::Vector2d b = insideTau(c.topology, f, s, t1) - insideTau(c.topology, f, s, t0);
  Eigen::Matrix2d J;
  J << a.x() / (s1 - s0), b.x() / (t1 - t0), wrapPi(a.y()) / (s1 - s0), wrapPi(b.y()) / (t1 - t0);
  Eigen::Vector3d Pv = Ps;
  if (std::abs(J.determinant()) > 1e-14 * (J.squaredNorm() + 1e-300)) {
    const Eigen::Matrix2d Ji = J.inverse();
    Pv = Ps * Ji(0, 1) + Pt * Ji(1, 1);
  }
  F.T = Pv - F.N * F.N.dot(Pv);
  if (!(F.T.norm() > 1e-300)) F.T = F.N.unitOrthogonal();
  F.T.normalize();
  F.B = F.N.cross(F.T);
  return F;
}

// The atlas UV (slit gap included) and the scan point at slit coordinates tau.
Eigen::Vector2d atlasUV(const DisplacementContext& c, const Eigen::Vector2d& tau) {
  const DomainHit hit = c.locator.locate(tau.x(), tau.y());
  return layoutUV(c.scan, c.layout, hit.face, hit.bary, true);
}

// A per-face grid of (2^level + 1)^2 points (unwelded between faces): (s, t) and atlas UV
// of each, two triangles per cell, counter-clockwise as the face.
struct FaceGrids {
  int n = 0;
  std::vector<Eigen::Vector2d> st, uv;
  std::vector<std::array<int, 3>> triangles;
  int faceOf(size_t point) const { return int(point / size_t(n * n)); }
};

FaceGrids faceGrids(const DisplacementContext& c, int level, bool with_uv = true) {
  FaceGrids G;
  G.n = (1 << level) + 1;
  const int n = G.n;
  const size_t nf = c.topology.quads.size();
  G.st.resize(nf * size_t(n * n));
  G.uv.resize(G.st.size());
  for (size_t f = 0; f < nf; ++f)
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const size_t k = f * size_t(n * n) + size_t(i * n + j);
        G.st[k] = Eigen::Vector2d(double(i) / (n - 1), double(j) / (n - 1));
        if (with_uv) G.uv[k] = atlasUV(c, insideTau(c.topology, int(f), G.st[k].x(), G.st[k].y()));
      }
  G.triangles = faceGridTriangles(nf, n);
  return G;
}

// Unwraps U of a face's corner UVs to its first corner's period (the seam U = 0 = 1).
template <size_t K>
void unwrapU(std::array<Eigen::Vector2d, K>& uv) {
  for (size_t k = 1; k < K; ++k) uv[k].x() -= std::round(uv[k].x() - uv[0].x());
}

// Point location on the cage faces in the slit domain: every face tessellated into
// 2 n^2 triangles of its slit coordinates (quadPointTau; triangles inside a cap's removed
// one-ring, which has none, are left out), a DomainLocator over them, then Newton on
// tau(s, t) = target from the interpolated (s, t) (exact on grid faces that are
// parallelograms of the domain; other grid faces -- snapped rows, a refined grid's corner
// templates -- and the smooth disk map of caps take 3 steps).
class CageLocator {
 public:
  CageLocator(const QuadMesh& Q, double log_rho, int level) : Q_(Q), n_(1 << level) {
    // Grid faces that are parallelograms of the domain (bilinear = affine: the tessellation's
    // interpolated (s, t) is exact); a refined grid's corner templates and snapped rows are not.
    parallelogram_.assign(Q.grid_quads, 0);
    for (size_t f = 0; f < Q.grid_quads; ++f) {
      const std::array<Eigen::Vector2d, 4> c = quadCornerTau(Q, f);
      const double scale = (c[1] - c[0]).norm() + (c[3] - c[0]).norm();
      parallelogram_[f] = (c[0] + c[2] - c[1] - c[3]).norm() <= 1e-12 * scale;
    }
    std::vector<std::array<Eigen::Vector2d, 3>> tris;
    const int n = n_;
    for (size_t f = 0; f < Q.quads.size(); ++f) {
      std::vector<Eigen::Vector2d> tau(size_t((n + 1) * (n + 1)));
      std::vector<char> ok(tau.size());
      for (int i = 0; i <= n; ++i)
        for (int j = 0; j <= n; ++j) {
          const size_t k = size_t(i * (n + 1) + j);
          const double e = 1e-6, s = std::clamp(double(i) / n, e, 1 - e), t = std::clamp(double(j) / n, e, 1 - e);
          ok[k] = quadPointTau(Q, f, s, t, tau[k]);
        }
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const size_t a = size_t(i * (n + 1) + j), b = a + size_t(n + 1), c = b + 1, d = a + 1;
          for (const auto& t : {std::array<size_t, 3>{a, b, c}, std::array<size_t, 3>{a, c, d}}) {
            if (!ok[t[0]] || !ok[t[1]] || !ok[t[2]]) continue;
            std::array<Eigen::Vector2d, 3> x{tau[t[0]], tau[t[1]], tau[t[2]]};
            for (int k = 1; k < 3; ++k) x[size_t(k)].y() = x[0].y() + wrapPi(x[size_t(k)].y() - x[0].y());
            const auto st = [&](size_t q) { return Eigen::Vector2d(double(q / size_t(n + 1)) / n, double(q % size_t(n + 1)) / n); };
            tris.push_back(x);
            corner_st_.push_back({st(t[0]), st(t[1]), st(t[2])});
            face_.push_back(int(f));
          }
        }
    }
    locator_ = std::make_unique<DomainLocator>(tris, log_rho);
  }

  // The cage face and (s, t) holding slit coordinates tau; false if none does.
  bool locate(const Eigen::Vector2d& tau, int& f, Eigen::Vector2d& st) const {
    const DomainHit hit = locator_->locate(tau.x(), tau.y());
    if (hit.face < 0) return false;
    f = face_[size_t(hit.face)];
    const auto& c = corner_st_[size_t(hit.face)];
    st = hit.bary[0] * c[0] + hit.bary[1] * c[1] + hit.bary[2] * c[2];
    if (size_t(f) < Q_.grid_quads && parallelogram_[size_t(f)]) return true;  // bilinear: exact already
    for (int it = 0; it < 3; ++it) {
      // Central differences kept inside [e, 1 - e], where insideTau does not clamp.
      const double h = 1e-5, e = 2e-6;
      const double s0 = std::max(e, st.x() - h), s1 = std::min(1 - e, st.x() + h);
      const double t0 = std::max(e, st.y() - h), t1 = std::min(1 - e, st.y() + h);
      const Eigen::Vector2d x = insideTau(Q_, f, st.x(), st.y());
      const Eigen::Vector2d ds = insideTau(Q_, f, s1, st.y()) - insideTau(Q_, f, s0, st.y());
      const Eigen::Vector2d dt = insideTau(Q_, f, st.x(), t1) - insideTau(Q_, f, st.x(), t0);
      Eigen::Matrix2d J;
      J << ds.x() / (s1 - s0), dt.x() / (t1 - t0), wrapPi(ds.y()) / (s1 - s0), wrapPi(dt.y()) / (t1 - t0);
      const Eigen::Vector2d r(tau.x() - x.x(), wrapPi(tau.y() - x.y()));
      if (!(std::abs(J.determinant()) > 1e-12 * J.squaredNorm())) break;
      st = (st + J.inverse() * r).cwiseMax(0.0).cwiseMin(1.0);
    }
    return true;
  }

 private:
  const QuadMesh& Q_;
  int n_;
  std::vector<std::array<Eigen::Vector2d, 3>> corner_st_;
  std::vector<int> face_;
  std::vector<char> parallelogram_;
  std::unique_ptr<DomainLocator> locator_;
};

// What a texel of the displacement bake holds: the scan mesh is rasterized in its own
// atlas, and each texel's scan point X (face, barycentrics) is paired with the limit point
// at X's slit coordinates: (D.T, D.B, D.N), or (h, missed, 0).
class DisplacementEvaluator : public SurfaceEvaluator {
 public:
  DisplacementEvaluator(const DisplacementContext& c, const CageLocator& cage, DisplacementMode mode,
                        const TriangleBvh* scan_bvh, double diagonal)
      : c_(c), cage_(cage), mode_(mode), bvh_(scan_bvh), diagonal_(diagonal) {
    corner_.resize(c.scan.n_faces());
    for (auto f : c.scan.faces()) {
      int k = 0;
      for (auto h : c.scan.fh_range(f)) {
        const VertexHandle v = c.scan.to_vertex_handle(h);
        corner_[size_t(f.idx())][size_t(k++)] = {toEigen(c.scan.point(v)),
                                                 Eigen::Vector2d(c.map.u[size_t(v.idx())], c.map.v[size_t(h.idx())])};
      }
    }
  }
  void evaluate(int face, const Eigen::Vector3f& w, unsigned needs, SurfacePoint& out) const override {
    if (!(needs & kNeedDisplacement)) return;
    out.displacement.setZero();  // also the value where no cage face holds the point
    const auto& cr = corner_[size_t(face)];
    Eigen::Vector3d X = Eigen::Vector3d::Zero();
    Eigen::Vector2d tau = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) {
      X += double(w[k]) * cr[size_t(k)].first;
      tau += double(w[k]) * cr[size_t(k)].second;
    }
    int f = -1;
    Eigen::Vector2d st;
    if (!cage_.locate(tau, f, st)) return;  // no cage face (not seen on a mapped scan): zero
    const LimitFrame F = frameAt(c_, f, st.x(), st.y());
    const Eigen::Vector3d D = X - F.P;
    if (mode_ == DisplacementMode::Vector) {
      out.displacement = Eigen::Vector3f(float(D.dot(F.T)), float(D.dot(F.B)), float(D.dot(F.N)));
      return;
    }
    double h = 0;
    const bool hit = bvh_->nearestLineHit(F.P, F.N, 4 * D.norm() + 1e-3 * diagonal_, h);
    out.displacement = Eigen::Vector3f(float(hit ? h : D.dot(F.N)), hit ? 0.f : 1.f, 0.f);
  }

 private:
  const DisplacementContext& c_;
  const CageLocator& cage_;
  DisplacementMode mode_;
  const TriangleBvh* bvh_;
  double diagonal_;
  std::vector<std::array<std::pair<Eigen::Vector3d, Eigen::Vector2d>, 3>> corner_;  // position, (u, v)
};

std::vector<Eigen::Vector3d> scanPoints(const TriMesh& M) {
  std::vector<Eigen::Vector3d> P;
  P.reserve(M.n_vertices());
  for (auto v : M.vertices()) P.push_back(toEigen(M.point(v)));
  return P;
}

std::vector<std::array<int, 3>> scanTriangles(const TriMesh& M) {
  std::vector<std::array<int, 3>> T;
  T.reserve(M.n_faces());
  for (auto f : M.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : M.fv_range(f)) t[size_t(k++)] = v.idx();
    T.push_back(t);
  }
  return T;
}

}  // namespace

DisplacementMap bakeDisplacement(const DisplacementContext& c, const DisplacementOptions& opt) {
  if (opt.locator_level < 1 || opt.locator_level > 6) throw InputError("displacement: locator level must be between 1 and 6");
  const CageLocator cage(c.topology, c.map.log_rho, opt.locator_level);
  const std::vector<Eigen::Vector3d> scan_points = scanPoints(c.scan);
  const double diagonal = boundingBoxDiagonal(scan_points);
  std::unique_ptr<TriangleBvh> bvh;
  if (opt.mode == DisplacementMode::Normal) bvh = std::make_unique<TriangleBvh>(scan_points, scanTriangles(c.scan));
  const DisplacementEvaluator eval(c, cage, opt.mode, bvh.get(), diagonal);
  BakeRequest req;
  req.bakes = {"displacement"};
  req.samples = 1;  // the texel centre: bilinear lookups reconstruct at the centres
  req.threads = opt.threads;
  BakeOutput baked = bakeAtlas(c.scan, c.layout, eval, req);
  DisplacementMap out;
  out.mode = opt.mode;
  out.coverage = baked.coverage;
  out.dilated_texels = baked.dilated_texels;
  Image& img = baked.images.at("displacement");
  if (opt.mode == DisplacementMode::Vector) {
    for (size_t i = 0; i < img.pixels.size(); i += 3)
      out.max_magnitude = std::max(out.max_magnitude, double(Eigen::Vector3f(img.pixels[i], img.pixels[i + 1], img.pixels[i + 2]).norm()));
    out.image = std::move(img);
    return out;
  }
  out.image = Image(img.width, img.height, 1);
  for (size_t i = 0; i < out.image.pixels.size(); ++i) {
    out.image.pixels[i] = img.pixels[3 * i];
    out.max_magnitude = std::max(out.max_magnitude, double(std::abs(img.pixels[3 * i])));
    if (img.pixels[3 * i + 1] == 1.f) ++out.line_misses;  // 1: a texel that missed, or filled only from such texels
  }
  return out;
}

std::vector<Eigen::Vector3d> displacedPoints(const DisplacementContext& c, const DisplacementMap& map, int level) {
  if (level < 0 || level > 6) throw InputError("--level must be between 0 and 6");
  if (map.image.width != c.layout.width || map.image.height != c.layout.height)
    throw InputError("displacement map is " + std::to_string(map.image.width) + "x" + std::to_string(map.image.height) +
                     ", the atlas " + std::to_string(c.layout.width) + "x" + std::to_string(c.layout.height));
  const FaceGrids G = faceGrids(c, level);
  std::vector<Eigen::Vector3d> Q(G.st.size());
  for (size_t k = 0; k < G.st.size(); ++k) {
    const LimitFrame F = frameAt(c, G.faceOf(k), G.st[k].x(), G.st[k].y());
    float d[3] = {0, 0, 0};
    sampleBilinear(map.image, G.uv[k].x(), G.uv[k].y(), Wrap::Repeat, Wrap::Clamp, d);
    Q[k] = map.mode == DisplacementMode::Vector ? Eigen::Vector3d(F.P + double(d[0]) * F.T + double(d[1]) * F.B + double(d[2]) * F.N)
                                                : Eigen::Vector3d(F.P + double(d[0]) * F.N);
  }
  return Q;
}

DisplacedSurface displacedLimit(const DisplacementContext& c, const DisplacementMap& map, int level) {
  return weldDisplaced(c, displacedPoints(c, map, level), level);
}

DisplacedSurface weldDisplaced(const DisplacementContext& c, const std::vector<Eigen::Vector3d>& Q, int level) {
  const FaceGrids G = faceGrids(c, level, false);
  if (Q.size() != G.st.size()) throw InternalError("weldDisplaced: one point per tessellation point expected");
  // Weld the points neighbouring faces share (they differ by the rounding of the patch
  // evaluation and the lookups a hair inside each face).
  const std::vector<int> rep = weldVertices(Q, 1e-6 * boundingBoxDiagonal(Q));
  DisplacedSurface S;
  std::vector<int> id(Q.size(), -1);
  for (size_t k = 0; k < Q.size(); ++k) {
    const size_t r = size_t(rep[k]);
    if (id[r] < 0) {
      id[r] = int(S.points.size());
      S.points.push_back(Q[r]);
    }
    id[k] = id[r];
  }
  for (const auto& t : G.triangles) {
    const std::array<int, 3> w{id[size_t(t[0])], id[size_t(t[1])], id[size_t(t[2])]};
    if (w[0] != w[1] && w[1] != w[2] && w[0] != w[2]) S.triangles.push_back(w);
  }
  return S;
}

ReconstructionError reconstructionError(const DisplacedSurface& S, const TriMesh& scan, int threads) {
  const std::vector<Eigen::Vector3d> P = scanPoints(scan);
  const std::vector<std::array<int, 3>> T = scanTriangles(scan);
  const double diagonal = boundingBoxDiagonal(P);
  ReconstructionError e;
  {
    const TriangleBvh to(P, T);
    const SurfaceDistance d = surfaceDistance(S.points, S.triangles, to, diagonal, threads);
    e.rms = d.rms;
    e.max_to_scan = d.max;
  }
  const TriangleBvh from(S.points, S.triangles);
  const SurfaceDistance d = surfaceDistance(P, T, from, diagonal, threads);
  e.rms_from_scan = d.rms;
  e.max_from_scan = d.max;
  e.hausdorff = std::max(e.max_to_scan, e.max_from_scan);
  return e;
}

std::vector<std::array<Eigen::Vector2d, 4>> cageCornerUVs(const DisplacementContext& c) {
  const double corner_st[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // ptex corners
  std::vector<std::array<Eigen::Vector2d, 4>> out(c.topology.quads.size());
  for (size_t q = 0; q < out.size(); ++q) {
    for (int k = 0; k < 4; ++k) out[q][size_t(k)] = atlasUV(c, insideTau(c.topology, int(q), corner_st[k][0], corner_st[k][1]));
    unwrapU(out[q]);
  }
  return out;
}

void writeDisplacedObj(const std::string& path, const DisplacedSurface& S) {
  writeAtomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(fileMessage(path, "cannot open output for writing"));
    std::fprintf(f, "# slitmap %s displaced limit surface\n", SLITMAP_VERSION);
    for (const auto& p : S.points) std::fprintf(f, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    for (const auto& t : S.triangles) std::fprintf(f, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    const bool bad = std::ferror(f) != 0;
    std::fclose(f);
    if (bad) throw InputError(fileMessage(path, "write failed"));
  });
}

}  // namespace slitmap
