#include "slitmap/atlas/atlas_layout.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "slitmap/util/error.h"

namespace slitmap {

namespace {

struct SlitWarp {
  int loop = -1;
  double level = 0, center = 0, half = 0, radius_px = 0, gap_px = 0;
};

// Periodic offset of U from c, in [-0.5, 0.5).
double periodicOffset(double u, double c) {
  double d = std::fmod(u - c, 1.0);
  if (d < -0.5) d += 1.0;
  if (d >= 0.5) d -= 1.0;
  return d;
}

double signedArea(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

// Per slit: level (V) and U extent in the exact layout, from its vertices' UVs.
std::vector<SlitWarp> slitsOf(const TriMesh& M, const SlitMap& S, const std::vector<BoundaryLoop>& loops,
                              const std::vector<Eigen::Vector2d>& uv) {
  std::vector<SlitWarp> slits;
  for (size_t k = 0; k < S.role.size(); ++k) {
    if (S.role[k] != LoopRole::Slit) continue;
    double lo = 1e300, hi = -1e300, level = 0;
    for (auto v : loops[k].vertices)
      for (auto h : M.vih_range(v)) {
        if (M.is_boundary(h)) continue;
        lo = std::min(lo, uv[size_t(h.idx())].x());
        hi = std::max(hi, uv[size_t(h.idx())].x());
        level = uv[size_t(h.idx())].y();
        break;
      }
    SlitWarp s;
    s.loop = int(k);
    s.level = level;
    s.center = 0.5 * (lo + hi);
    s.half = 0.5 * (hi - lo);
    slits.push_back(s);
  }
  return slits;
}

// The lens warp of the header for the given per-slit gaps; who[corner] = the slit that moved it (-1: none).
void applyGap(const TriMesh& M, const std::vector<SlitWarp>& slits, double H, const std::vector<Eigen::Vector2d>& exact,
              std::vector<Eigen::Vector2d>& uv, std::vector<int>& who) {
  uv = exact;
  who.assign(exact.size(), -1);
  for (auto f : M.faces()) {
    HalfedgeHandle hs[3];
    int k = 0;
    for (auto h : M.fh_range(f)) hs[k++] = h;
    const double centroid_v = (exact[size_t(hs[0].idx())].y() + exact[size_t(hs[1].idx())].y() + exact[size_t(hs[2].idx())].y()) / 3;
    for (auto h : hs) {
      const Eigen::Vector2d& q = exact[size_t(h.idx())];
      Eigen::Vector2d& p = uv[size_t(h.idx())];
      for (size_t si = 0; si < slits.size(); ++si) {
        const SlitWarp& s = slits[si];
        if (s.gap_px <= 0) continue;
        const double du = periodicOffset(q.x(), s.center);
        if (std::abs(du) >= s.half) continue;
        const double d_px = (q.y() - s.level) * H;
        if (std::abs(d_px) >= s.radius_px) continue;
        const double phi = 1 - (du / s.half) * (du / s.half);
        const double psi = (1 - std::abs(d_px) / s.radius_px) * (1 - std::abs(d_px) / s.radius_px);
        const double side = d_px != 0 ? (d_px > 0 ? 1.0 : -1.0) : (centroid_v > s.level ? 1.0 : -1.0);
        p.y() += side * (s.gap_px / (2 * H)) * phi * psi;
        who[size_t(h.idx())] = int(si);
      }
    }
  }
}

}  // namespace

LayoutKind parseLayoutKind(const std::string& name) {
  if (name == "even") return LayoutKind::Even;
  if (name == "conformal") return LayoutKind::Conformal;
  throw InputError("--layout: unknown layout '" + name + "' (expected even or conformal)");
}

std::string layoutKindName(LayoutKind k) { return k == LayoutKind::Even ? "even" : "conformal"; }

namespace {

// The steps of layoutAtlas, in order.

// The even layout replaces the exact one only if it is flip-free and samples the surface
// better than the conformal layout (measured at the same aspect rule, without the gap);
// else the conformal one is written and the report says why.
void chooseEvenLayout(const TriMesh& M, const SlitMap& S, const std::vector<BoundaryLoop>& loops,
                      const AtlasOptions& opt, AtlasLayout& L, double& aspect) {
  EvenLayoutOptions eo = opt.even;
  eo.square = opt.square;
  eo.power_of_two = opt.power_of_two;
  L.even = evenLayout(M, S, loops, eo);
  // Kept only if it is flip-free and samples the surface better than the conformal
  // layout (measured at the same aspect rule, without the gap); else the conformal one
  // is written and the report says why.
  const double conformal_eff = measureUvStretch(M, L.uv_exact, opt.square ? 1.0 : aspect, 1.0).efficiency;
  const UvStretch even_st = measureUvStretch(M, L.even.uv, opt.square ? 1.0 : L.even.aspect, 1.0);
  if (L.even.flipped > 0) L.fallback = "the even layout left " + std::to_string(L.even.flipped) + " flipped triangles";
  else if (!(even_st.efficiency > conformal_eff)) L.fallback = "the even layout sampled the surface no better";
  if (L.fallback.empty()) {
    L.uv_exact = std::move(L.even.uv);
    aspect = L.even.aspect;
  } else {
    L.kind = LayoutKind::Conformal;
  }
}

// The image size: square, powers of two (the longer side the largest power of two <= size),
// or the longer side = size at the layout's aspect.
void chooseImageSize(const AtlasOptions& opt, double aspect, AtlasLayout& L) {
  if (opt.square) L.width = L.height = opt.size;
  else if (opt.power_of_two) {
    // both sides powers of two, the longer one the largest power of two <= size
    const int longer = 1 << int(std::floor(std::log2(double(opt.size)))), ratio = int(std::lround(std::max(aspect, 1 / aspect)));
    const int shorter = std::max(1, longer / std::max(1, ratio));
    L.width = aspect >= 1 ? longer : shorter;
    L.height = aspect >= 1 ? shorter : longer;
  } else if (aspect >= 1) { L.width = opt.size; L.height = std::max(1, int(std::lround(opt.size / aspect))); }
  else { L.height = opt.size; L.width = std::max(1, int(std::lround(opt.size * aspect))); }
}

// Slits: the lens radius and gap, reduced next to other levels overlapping in U.
void sizeSlitLenses(std::vector<SlitWarp>& slits, double slit_gap_px, double H) {
  for (auto& s : slits) {
    double nearest = std::min(s.level, 1.0 - s.level);  // to gamma_0 and gamma_1
    for (const auto& t : slits) {
      if (&t == &s) continue;
      const double du = std::abs(periodicOffset(t.center, s.center));
      if (du < s.half + t.half) nearest = std::min(nearest, std::abs(t.level - s.level));
    }
    s.radius_px = std::min(4 * slit_gap_px, 0.45 * nearest * H);
    s.gap_px = std::min(slit_gap_px, 0.5 * s.radius_px);
  }
}

// The warp, with every triangle checked: a slit whose warp folds a triangle (that the
// exact layout has the right way up) gets half the gap, until none folds.
void warpSlitsWithoutFolds(const TriMesh& M, double H, std::vector<SlitWarp>& slits, AtlasLayout& L) {
  std::vector<int> who;
  std::vector<char> was_positive(M.n_faces(), 0);
  for (auto f : M.faces()) {
    Eigen::Vector2d q[3];
    int k = 0;
    for (auto h : M.fh_range(f)) q[k++] = L.uv_exact[size_t(h.idx())];
    was_positive[size_t(f.idx())] = signedArea(q[0], q[1], q[2]) > 0;
  }
  for (int round = 0;; ++round) {
    applyGap(M, slits, H, L.uv_exact, L.uv, who);
    std::vector<char> halve(slits.size(), 0);
    bool any = false;
    for (auto f : M.faces()) {
      if (!was_positive[size_t(f.idx())]) continue;
      Eigen::Vector2d q[3];
      int ws[3];
      int k = 0;
      for (auto h : M.fh_range(f)) {
        q[k] = L.uv[size_t(h.idx())];
        ws[k++] = who[size_t(h.idx())];
      }
      if (signedArea(q[0], q[1], q[2]) > 0) continue;
      for (int w : ws)
        if (w >= 0) halve[size_t(w)] = 1, any = true;
    }
    if (!any) break;
    for (size_t si = 0; si < slits.size(); ++si)
      if (halve[si]) slits[si].gap_px = round >= 10 ? 0.0 : 0.5 * slits[si].gap_px;
  }
}

}  // namespace

// Texels per unit of surface area: min, median, max over the faces.
void measureTexelDensity(const TriMesh& M, AtlasLayout& L) {
  std::vector<double> densities;
  densities.reserve(M.n_faces());
  for (auto f : M.faces()) {
    HalfedgeHandle hs[3];
    int k = 0;
    for (auto h : M.fh_range(f)) hs[k++] = h;
    const double area3d = 0.5 * ((M.point(M.to_vertex_handle(hs[1])) - M.point(M.to_vertex_handle(hs[0]))) %
                                 (M.point(M.to_vertex_handle(hs[2])) - M.point(M.to_vertex_handle(hs[0]))))
                                    .norm();
    const double texels = 0.5 * std::abs(signedArea(L.uv[size_t(hs[0].idx())], L.uv[size_t(hs[1].idx())], L.uv[size_t(hs[2].idx())])) *
                          L.width * L.height;
    if (area3d > 0) densities.push_back(texels / area3d);
  }
  if (!densities.empty()) {
    std::sort(densities.begin(), densities.end());
    L.texel_density = {densities.front(), densities[densities.size() / 2], densities.back()};
  }
}

namespace {

// The pole bands of the header: sized per pole, then V moved in (uv_exact, before the gap).
void leavePoleBands(const TriMesh& M, const SlitMap& S, const std::vector<Pole>& poles, AtlasLayout& L) {
  double area = 0;
  for (auto f : M.faces()) {
    auto h = M.halfedge_handle(f);
    const auto& a = M.point(M.from_vertex_handle(h));
    const auto& b = M.point(M.to_vertex_handle(h));
    const auto& c = M.point(M.to_vertex_handle(M.next_halfedge_handle(h)));
    area += 0.5 * ((b - a) % (c - a)).norm();
  }
  auto fanArea = [](const Pole& pole, double* mean_height) {
    double sum = 0, height = 0;
    for (const auto& pf : pole.fan) {
      const Eigen::Vector3d e = pf.ring_position[1] - pf.ring_position[0];
      const double a = 0.5 * e.cross(pf.ring_position[0] - pole.position).norm();
      sum += a;
      height += e.norm() > 0 ? 2 * a / e.norm() : 0;
    }
    if (mean_height) *mean_height = pole.fan.empty() ? 0 : height / double(pole.fan.size());
    return sum;
  };
  for (const auto& pole : poles) area += fanArea(pole, nullptr);  // the asset's area: the fans are part of it
  double band[2] = {0, 0};
  for (const auto& pole : poles) {
    const int end = pole.loop == S.outer ? 0 : pole.loop == S.inner ? 1 : -1;
    if (end < 0 || pole.fan.empty() || band[end] > 0) continue;
    double height = 0;
    const double fan_area = fanArea(pole, &height);
    const double H = L.height;
    const double s = fan_area / std::max(area, 1e-300);
    const double B = height * std::sqrt(double(L.width) * H / std::max(area, 1e-300));
    band[end] = std::clamp(std::cbrt(s * B * B * H / 2), 1.0, H / 16);
    L.pole_bands.push_back({pole.loop, double(end), band[end]});
  }
  if (L.pole_bands.empty()) return;
  const double b0 = band[0] / L.height, scale = 1 - (band[0] + band[1]) / L.height;
  for (auto h : M.halfedges())
    if (!M.is_boundary(h)) L.uv_exact[size_t(h.idx())].y() = b0 + scale * L.uv_exact[size_t(h.idx())].y();
}

}  // namespace

AtlasLayout layoutAtlas(const TriMesh& M, const SlitMap& S, const std::vector<BoundaryLoop>& loops,
                        const AtlasOptions& opt, const std::vector<Pole>& poles, const std::vector<SplitVertex>& splits) {
  if (opt.size < 16 || opt.size > 16384)
    throw InputError("--size " + std::to_string(opt.size) + " is out of range (16 to 16384)");
  if (!(opt.slit_gap_px >= 0) || opt.slit_gap_px > 64) throw InputError("--slit-gap must be between 0 and 64 texels");
  AtlasLayout L;
  L.kind = opt.layout;

  // The exact layout and its aspect (width / height).
  double aspect = 2 * M_PI / -S.log_rho;
  L.uv_exact.assign(M.n_halfedges(), Eigen::Vector2d::Zero());
  for (auto h : M.halfedges())
    if (!M.is_boundary(h))
      L.uv_exact[size_t(h.idx())] =
          Eigen::Vector2d(S.v[size_t(h.idx())] / (2 * M_PI), S.u[size_t(M.to_vertex_handle(h).idx())] / S.log_rho);
  if (opt.power_of_two) aspect = std::exp2(std::round(std::log2(aspect)));
  if (opt.layout == LayoutKind::Even) {
    chooseEvenLayout(M, S, loops, opt, L, aspect);
    L.even.uv.clear();
  }
  chooseImageSize(opt, aspect, L);
  leavePoleBands(M, S, poles, L);
  L.unsplit = unsplitLayout(M, splits, L.uv_exact);
  applySlitGap(M, S, loops, opt.slit_gap_px, L);
  return L;
}

AtlasLayout layoutAtlas(const TriMesh& M, const SlitMap& S, const TopologyResult& T, const AtlasOptions& opt) {
  return layoutAtlas(M, S, T.loops, opt, T.poles, T.splits);
}

void applySlitGap(const TriMesh& M, const SlitMap& S, const std::vector<BoundaryLoop>& loops, double slit_gap_px,
                  AtlasLayout& L) {
  if (!(slit_gap_px >= 0) || slit_gap_px > 64) throw InputError("--slit-gap must be between 0 and 64 texels");
  L.slit_gap_px = slit_gap_px;
  const double H = L.height;
  std::vector<SlitWarp> slits = slitsOf(M, S, loops, L.uv_exact);
  sizeSlitLenses(slits, slit_gap_px, H);
  warpSlitsWithoutFolds(M, H, slits, L);
  L.slit_gap_px_min = slit_gap_px;
  for (const auto& s : slits) L.slit_gap_px_min = std::min(L.slit_gap_px_min, s.gap_px);
  if (slits.empty()) L.slit_gap_px_min = slit_gap_px;
  measureTexelDensity(M, L);
  L.stretch = measureUvStretch(M, L.uv, L.width, L.height);
}

Eigen::Vector2d layoutUV(const TriMesh& M, const AtlasLayout& L, int face, const Eigen::Vector3d& bary, bool with_slit_gap) {
  const std::vector<Eigen::Vector2d>& corner = with_slit_gap ? L.uv : L.uv_exact;
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();
  int k = 0;
  for (auto h : M.fh_range(M.face_handle(face))) uv += bary[k++] * corner[size_t(h.idx())];
  return uv;
}

}  // namespace slitmap
