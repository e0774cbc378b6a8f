#include "slitmap/quad/grid_spacing.h"

#include <algorithm>
#include <cmath>

namespace slitmap {

namespace {
constexpr double kTwoPi = 2 * M_PI;
}

std::vector<double> conformalFactorProfile(const TriMesh& M, const SlitMap& S, GridSpacing::Axis axis, int bins) {
  const bool periodic = axis == GridSpacing::V;
  const double lo = axis == GridSpacing::U ? S.log_rho : 0.0, hi = axis == GridSpacing::U ? 0.0 : kTwoPi;
  std::vector<double> area3(size_t(bins), 0), area2(size_t(bins), 0);
  for (auto f : M.faces()) {
    Eigen::Vector2d t[3];
    int k = 0;
    for (auto h : M.fh_range(f)) t[k++] = Eigen::Vector2d(S.u[size_t(M.to_vertex_handle(h).idx())], S.v[size_t(h.idx())]);
    const Eigen::Vector2d e1 = t[1] - t[0], e2 = t[2] - t[0];
    double x = (axis == GridSpacing::U ? t[0].x() + t[1].x() + t[2].x() : t[0].y() + t[1].y() + t[2].y()) / 3;
    if (periodic) x -= kTwoPi * std::floor(x / kTwoPi);
    const int b = std::clamp(int((x - lo) / (hi - lo) * bins), 0, bins - 1);
    area2[size_t(b)] += 0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x());
    area3[size_t(b)] += M.calc_face_area(f);
  }
  // lambda per bin (empty bins take their neighbours' values), smoothed over +-4 bins.
  std::vector<double> lam(size_t(bins), 0);
  for (int b = 0; b < bins; ++b) lam[size_t(b)] = area2[size_t(b)] > 0 ? std::sqrt(area3[size_t(b)] / area2[size_t(b)]) : 0;
  for (int b = 1; b < bins; ++b) if (lam[size_t(b)] == 0) lam[size_t(b)] = lam[size_t(b - 1)];
  for (int b = bins - 2; b >= 0; --b) if (lam[size_t(b)] == 0) lam[size_t(b)] = lam[size_t(b + 1)];
  std::vector<double> smooth(size_t(bins), 0);
  for (int b = 0; b < bins; ++b) {
    double sum = 0;
    int c = 0;
    for (int d = -4; d <= 4; ++d) {
      int bb = b + d;
      if (periodic) bb = (bb + bins) % bins;
      if (bb < 0 || bb >= bins) continue;
      sum += lam[size_t(bb)];
      ++c;
    }
    smooth[size_t(b)] = sum / c;
  }
  return smooth;
}

double meanConformalFactor(const TriMesh& M, const SlitMap& S, double u_lo, double u_hi) {
  double num = 0, den = 0;
  for (auto f : M.faces()) {
    Eigen::Vector2d t[3];
    int k = 0;
    for (auto h : M.fh_range(f)) t[k++] = Eigen::Vector2d(S.u[size_t(M.to_vertex_handle(h).idx())], S.v[size_t(h.idx())]);
    const double u = (t[0].x() + t[1].x() + t[2].x()) / 3;
    if (u < u_lo || u > u_hi) continue;
    const Eigen::Vector2d e1 = t[1] - t[0], e2 = t[2] - t[0];
    const double a2 = 0.5 * std::abs(e1.x() * e2.y() - e1.y() * e2.x()), a3 = M.calc_face_area(f);
    num += std::sqrt(a2 * a3);  // lambda * domain area, lambda = sqrt(a3 / a2)
    den += a2;
  }
  return den > 0 ? num / den : 0;
}

GridSpacing::GridSpacing(const TriMesh& M, const SlitMap& S, double g, Axis axis)
    : lo_(axis == U ? S.log_rho : 0.0), hi_(axis == U ? 0.0 : kTwoPi), periodic_(axis == V), g_(g) {
  if (g_ <= 0) return;
  const int bins = 1024;
  const std::vector<double> smooth = conformalFactorProfile(M, S, axis, bins);
  const double lmax = *std::max_element(smooth.begin(), smooth.end());
  if (!(lmax > 0)) { g_ = 0; return; }
  phi_.assign(size_t(bins) + 1, 0);
  const double dx = (hi_ - lo_) / bins;
  for (int b = 0; b < bins; ++b)
    phi_[size_t(b) + 1] = phi_[size_t(b)] + dx * std::max(std::pow(smooth[size_t(b)] / lmax, g_), 0.125);
}

double GridSpacing::measure(double x) const {
  if (g_ <= 0) return x;
  double whole = 0;
  if (periodic_) {
    const double k = std::floor(x / kTwoPi);
    x -= k * kTwoPi;
    whole = k * phi_.back();
  }
  const double d = std::clamp((x - lo_) / (hi_ - lo_), 0.0, 1.0) * double(phi_.size() - 1);
  const size_t b = std::min(size_t(d), phi_.size() - 2);
  const double f = d - double(b);
  return whole + (1 - f) * phi_[b] + f * phi_[b + 1];
  
}

double GridSpacing::inverse(double m, double lo, double hi) const {
  if (g_ <= 0) return std::clamp(m, lo, hi);
  for (int it = 0; it < 200 && hi - lo > 1e-15 * std::max(1.0, hi_ - lo_); ++it) {
    const double mid = 0.5 * (lo + hi);
    (measure(mid) < m ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
  
}

}  // namespace slitmap
