#include "slitmap/atlas_layout.h"

#include <algorithm>
#include <cmath>

#include "slitmap/error.h"

namespace slitmap {

namespace {

struct SlitWarp {
  double level, center, half, radius_px, gap_px;
};

// Periodic offset of U from c, in [-0.5, 0.5).
double periodicOffset(double u, double c) {
  double d = std::fmod(u - c, 1.0);
  if (d < -0.5) d += 1.0;
  if (d >= 0.5) d -= 1.0;
  return d;
}

}  // namespace

AtlasLayout layoutAtlas(const TriMesh& M, const SlitMap& S, const AtlasOptions& opt) {
  if (opt.size < 16 || opt.size > 16384)
    throw InputError("--size " + std::to_string(opt.size) + " is out of range (16 to 16384)");
  if (!(opt.slit_gap_px >= 0) || opt.slit_gap_px > 64) throw InputError("--slit-gap must be between 0 and 64 texels");
  AtlasLayout L;
  const double aspect = 2 * M_PI / -S.log_rho;  // width / height
  if (opt.square) L.width = L.height = opt.size;
  else if (aspect >= 1) { L.width = opt.size; L.height = std::max(1, int(std::lround(opt.size / aspect))); }
  else { L.height = opt.size; L.width = std::max(1, int(std::lround(opt.size * aspect))); }
  L.slit_gap_px = opt.slit_gap_px;
  const double H = L.height;

  // Slits: level in V, U extent.
  std::vector<SlitWarp> slits;
  for (size_t k = 0; k < S.role.size(); ++k) {
    if (S.role[k] != LoopRole::Slit) continue;
    const double a = S.v_min[k] / (2 * M_PI), b = S.v_max[k] / (2 * M_PI);
    slits.push_back({S.level[k] / S.log_rho, 0.5 * (a + b), 0.5 * (b - a), 0, 0});
  }
  for (auto& s : slits) {
    double nearest = std::min(s.level, 1.0 - s.level);  // to gamma_0 and gamma_1
    for (const auto& t : slits) {
      if (&t == &s) continue;
      const double du = std::abs(periodicOffset(t.center, s.center));
      if (du < s.half + t.half) nearest = std::min(nearest, std::abs(t.level - s.level));
    }
    s.radius_px = std::min(4 * opt.slit_gap_px, 0.45 * nearest * H);
    s.gap_px = std::min(opt.slit_gap_px, 0.5 * s.radius_px);
  }

  L.uv.assign(M.n_halfedges(), Eigen::Vector2d::Zero());
  std::vector<double> densities;
  densities.reserve(M.n_faces());
  for (auto f : M.faces()) {
    Eigen::Vector2d q[3];
    HalfedgeHandle hs[3];
    int k = 0;
    for (auto h : M.fh_range(f)) {
      hs[k] = h;
      q[k] = Eigen::Vector2d(S.v[size_t(h.idx())] / (2 * M_PI), S.u[size_t(M.to_vertex_handle(h).idx())] / S.log_rho);
      ++k;
    }
    const double centroid_v = (q[0].y() + q[1].y() + q[2].y()) / 3;
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector2d p = q[c];
      if (opt.slit_gap_px > 0)
        for (const auto& s : slits) {
          if (s.gap_px <= 0) continue;
          const double du = periodicOffset(p.x(), s.center);
          if (std::abs(du) >= s.half) continue;
          const double d_px = (q[c].y() - s.level) * H;
          if (std::abs(d_px) >= s.radius_px) continue;
          const double phi = 1 - (du / s.half) * (du / s.half);
          const double psi = (1 - std::abs(d_px) / s.radius_px) * (1 - std::abs(d_px) / s.radius_px);
          const double side = d_px != 0 ? (d_px > 0 ? 1.0 : -1.0) : (centroid_v > s.level ? 1.0 : -1.0);
          p.y() += side * (s.gap_px / (2 * H)) * phi * psi;
        }
      L.uv[size_t(hs[c].idx())] = p;
    }
    const double area3d = 0.5 * ((M.point(M.to_vertex_handle(hs[1])) - M.point(M.to_vertex_handle(hs[0]))) %
                                 (M.point(M.to_vertex_handle(hs[2])) - M.point(M.to_vertex_handle(hs[0]))))
                                    .norm();
    const Eigen::Vector2d e1 = L.uv[size_t(hs[1].idx())] - L.uv[size_t(hs[0].idx())];
    const Eigen::Vector2d e2 = L.uv[size_t(hs[2].idx())] - L.uv[size_t(hs[0].idx())];
    const double texels = 0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x()) * L.width * L.height;
    if (area3d > 0) densities.push_back(texels / area3d);
  }
  if (!densities.empty()) {
    std::sort(densities.begin(), densities.end());
    L.texel_density = {densities.front(), densities[densities.size() / 2], densities.back()};
  }
  return L;
}

}  // namespace slitmap
