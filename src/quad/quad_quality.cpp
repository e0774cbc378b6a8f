#include "slitmap/quad/quad_quality.h"

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace slitmap {

namespace {

// Vector area of the surface patch a quad replaces: 1/2 * closed integral of x cross dx
// along the patch boundary (Stokes: the integral of the unit normal over the patch), the
// boundary being the four iso-line pieces between the quad's corners traced on the input
// at kSteps points each, a hair inside the quad so slit rows resolve to the quad's side.
// This is the patch's mean orientation, robust to the scan's triangle-normal noise.
Eigen::Vector3d patchVectorArea(const QuadMesh& Q, size_t f, const DomainLocator& loc) {
  constexpr int kSteps = 4;
  auto at = [&](double s, double t) {
    const double e = 1e-6;
    const Eigen::Vector2d p = quadBilinearTau(Q, f, std::clamp(s, e, 1 - e), std::clamp(t, e, 1 - e));
    const DomainHit h = loc.locate(p.x(), p.y());
    return h.face < 0 ? Eigen::Vector3d::Zero().eval() : loc.point(h);
  };
  const double corner[5][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), first = at(0, 0), prev = first;
  for (int k = 0; k < 4; ++k)
    for (int i = 1; i <= kSteps; ++i) {
      const double w = double(i) / kSteps;
      const Eigen::Vector3d x = k == 3 && i == kSteps ? first
                                                      : at((1 - w) * corner[k][0] + w * corner[k + 1][0],
                                                           (1 - w) * corner[k][1] + w * corner[k + 1][1]);
      a += prev.cross(x);
      prev = x;
    }
  return 0.5 * a;
}
}  // namespace

QuadQuality measureQuads(const QuadMesh& Q, const TriMesh& M, const DomainLocator& loc) {
  QuadQuality q;
  q.quads = long(Q.quads.size());
  const size_t n = Q.points.size();
  // Topology: edges and their face counts; vertex valences and face counts.
  // Topology through OpenMesh: the quads go into a PolyMesh, whose add_face refuses a face
  // that would make an edge or vertex non-manifold or flip the orientation of a neighbour
  // (each refusal counts as non-manifold); valences come from its connectivity.
  OpenMesh::PolyMesh_ArrayKernelT<> P;
  P.reserve(n, 2 * Q.quads.size() + 16, Q.quads.size());
  for (const auto& x : Q.points) P.add_vertex(OpenMesh::Vec3f(float(x.x()), float(x.y()), float(x.z())));  // topology only
  omerr().disable();
  for (const auto& f : Q.quads) {
    const std::vector<OpenMesh::VertexHandle> vh{OpenMesh::VertexHandle(f[0]), OpenMesh::VertexHandle(f[1]),
                                                 OpenMesh::VertexHandle(f[2]), OpenMesh::VertexHandle(f[3])};
    if (!P.add_face(vh).is_valid()) ++q.nonmanifold;
  }
  omerr().enable();
  for (auto v : P.vertices()) {
    long faces = 0;
    for (auto fh : P.vf_range(v)) { (void)fh; ++faces; }
    if (faces == 0) continue;
    const bool irregular = P.is_boundary(v) ? faces != 2 : P.valence(v) != 4;
    q.irregular_vertices += irregular ? 1 : 0;
  }
  // Geometry.
  Eigen::Vector3d lo = Q.points.empty() ? Eigen::Vector3d::Zero() : Q.points[0], hi = lo;
  for (const auto& p : Q.points) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
  const double diag = (hi - lo).norm();
  double angle_sum = 0, aspect_sum = 0, amin = 1e300, amax = 0, sq = 0;
  q.angle_min = 360;
  long corners = 0;
  long measured = 0;
  for (size_t fi = 0; fi < Q.quads.size(); ++fi) {
    const auto& f = Q.quads[fi];
    const Eigen::Vector3d P[4] = {Q.points[size_t(f[0])], Q.points[size_t(f[1])], Q.points[size_t(f[2])], Q.points[size_t(f[3])]};
    double len[4];
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d e1 = P[(k + 1) % 4] - P[k], e0 = P[(k + 3) % 4] - P[k];
      len[k] = e1.norm();
      if (e1.norm() == 0 || e0.norm() == 0) continue;
      const double ang = std::acos(std::clamp(e1.normalized().dot(e0.normalized()), -1.0, 1.0)) * 180 / M_PI;
      q.angle_min = std::min(q.angle_min, ang);
      q.angle_max = std::max(q.angle_max, ang);
      angle_sum += ang;
      ++corners;
    }
    const double s1 = len[0] + len[2], s2 = len[1] + len[3];
    const double aspect = s1 > 0 && s2 > 0 ? std::max(s1 / s2, s2 / s1) : INFINITY;
    aspect_sum += aspect;
    q.aspect_max = std::max(q.aspect_max, aspect);
    const Eigen::Vector3d n1 = (P[1] - P[0]).cross(P[3] - P[0]), n2 = (P[3] - P[2]).cross(P[1] - P[2]);
    const double area = 0.5 * (n1.norm() + n2.norm());
    if (area <= 1e-14 * diag * diag) ++q.degenerate;
    amin = std::min(amin, area);
    amax = std::max(amax, area);
    // Distance samples: the centre and the four edge midpoints of the bilinear quad (the
    // corners lie on the surface), each against the surface point at the same slit
    // coordinates (quadPointTau: a hair inside the quad, so slit rows resolve to its side;
    // on caps through the cap's disk coordinate), measured along that point's face normal:
    // the tangential part of the offset is a shift along the surface, not away from it.
    const double st[5][2] = {{0.5, 0.5}, {0.5, 0}, {1, 0.5}, {0.5, 1}, {0, 0.5}};
    for (const auto& w : st) {
      const double e = 1e-6;
      Eigen::Vector2d tw;
      if (!quadPointTau(Q, fi, std::clamp(w[0], e, 1 - e), std::clamp(w[1], e, 1 - e), tw)) continue;
      const Eigen::Vector3d x = (1 - w[0]) * (1 - w[1]) * P[0] + w[0] * (1 - w[1]) * P[1] + w[0] * w[1] * P[2] +
                                (1 - w[0]) * w[1] * P[3];
      const DomainHit h = loc.locate(tw.x(), tw.y());
      if (h.face < 0) continue;
      const auto fn = M.calc_face_normal(FaceHandle(h.face));
      const double d = std::abs((x - loc.point(h)).dot(Eigen::Vector3d(fn[0], fn[1], fn[2])));
      sq += d * d;
      ++measured;
      q.hausdorff = std::max(q.hausdorff, d);
    }
    if (fi >= Q.grid_quads) {
      // Cap quads are not rectangles in the slit domain: checked against the input's face
      // normals at their four corners (area-weighted sum).
      Eigen::Vector3d ref = Eigen::Vector3d::Zero();
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector2d t = Q.tau[size_t(f[size_t(k)])];
        const DomainHit h = loc.locate(t.x(), t.y());
        if (h.face < 0) continue;
        const auto fn = M.calc_face_normal(FaceHandle(h.face));
        ref += M.calc_face_area(FaceHandle(h.face)) * Eigen::Vector3d(fn[0], fn[1], fn[2]);
      }
      if ((n1 + n2).dot(ref) < 0 && area > 1e-14 * diag * diag) ++q.flipped;
      continue;
    }
    // Flipped: the quad faces against the surface patch it replaces (vector areas).
    if ((n1 + n2).dot(patchVectorArea(Q, fi, loc)) < 0 && area > 1e-14 * diag * diag) ++q.flipped;
  }
  q.angle_mean = corners ? angle_sum / double(corners) : 0;
  q.aspect_mean = Q.quads.empty() ? 0 : aspect_sum / double(Q.quads.size());
  q.area_ratio = amin > 0 ? amax / amin : INFINITY;
  q.rms_distance = measured == 0 || diag == 0 ? 0 : std::sqrt(sq / double(measured)) / diag;
  q.hausdorff = diag > 0 ? q.hausdorff / diag : 0;
  return q;
}

}  // namespace slitmap
