#include "slitmap/map/domain_locator.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace slitmap {

namespace {
constexpr double kTwoPi = 2 * M_PI;

double wrapV(double v) {
  double r = std::fmod(v, kTwoPi);
  return r < 0 ? r + kTwoPi : r;
}
}  // namespace

DomainLocator::DomainLocator(const TriMesh& M, const SlitMap& S, int cells) : M_(&M) {
  u0_ = S.log_rho;
  u1_ = 0.0;
  tri_.resize(M.n_faces());
  for (auto f : M.faces()) {
    int k = 0;
    auto& t = tri_[size_t(f.idx())];
    for (auto h : M.fh_range(f)) t[size_t(k++)] = Eigen::Vector2d(S.u[size_t(M.to_vertex_handle(h).idx())], S.v[size_t(h.idx())]);
  }
  build(cells);
}

DomainLocator::DomainLocator(const std::vector<std::array<Eigen::Vector2d, 3>>& triangles, double log_rho, int cells)
    : u0_(log_rho), u1_(0.0), tri_(triangles) {
  build(cells);
}

void DomainLocator::build(int cells) {
  const int n = cells > 0 ? cells : std::max(8, int(std::sqrt(double(tri_.size()) / 2.0)));
  // Cells about square in the domain: the rectangle is 2 pi wide and |log rho| tall.
  const double aspect = kTwoPi / (u1_ - u0_);
  nv_ = std::max(1, int(std::lround(n * std::sqrt(aspect))));
  nu_ = std::max(1, int(std::lround(n / std::sqrt(aspect))));
  cells_.assign(size_t(nu_) * size_t(nv_), {});
  for (size_t f = 0; f < tri_.size(); ++f) {
    auto& t = tri_[f];
    // Bring the triangle into one period: its smallest v into [0, 2 pi).
    const double vmin = std::min({t[0].y(), t[1].y(), t[2].y()});
    const double shift = wrapV(vmin) - vmin;
    for (auto& p : t) p.y() += shift;
    const double umin = std::min({t[0].x(), t[1].x(), t[2].x()}), umax = std::max({t[0].x(), t[1].x(), t[2].x()});
    const double vlo = std::min({t[0].y(), t[1].y(), t[2].y()}), vhi = std::max({t[0].y(), t[1].y(), t[2].y()});
    const int iu0 = cellU(umin), iu1 = cellU(umax);
    const int jv0 = int(std::floor(vlo / kTwoPi * nv_)), jv1 = int(std::floor(vhi / kTwoPi * nv_));
    for (int i = iu0; i <= iu1; ++i)
      for (int j = jv0; j <= jv1; ++j) cells_[size_t(i) * size_t(nv_) + size_t(((j % nv_) + nv_) % nv_)].push_back(int(f));
  }
}

int DomainLocator::cellU(double u) const {
  return std::clamp(int(std::floor((u - u0_) / (u1_ - u0_) * nu_)), 0, nu_ - 1);
}
int DomainLocator::cellV(double v) const { return std::clamp(int(std::floor(wrapV(v) / kTwoPi * nv_)), 0, nv_ - 1); }

bool DomainLocator::barycentric(int f, const Eigen::Vector2d& p, Eigen::Vector3d& w) const {
  const auto& t = tri_[size_t(f)];
  // The triangle may sit one period to the left of p (it straddles 2 pi): try both.
  for (double shift : {0.0, kTwoPi, -kTwoPi}) {
    const Eigen::Vector2d q(p.x(), p.y() + shift);
    const Eigen::Vector2d e1 = t[1] - t[0], e2 = t[2] - t[0], d = q - t[0];
    const double det = e1.x() * e2.y() - e1.y() * e2.x();
    if (det == 0) return false;
    const double b1 = (d.x() * e2.y() - d.y() * e2.x()) / det, b2 = (e1.x() * d.y() - e1.y() * d.x()) / det;
    w = Eigen::Vector3d(1 - b1 - b2, b1, b2);
    if (w.minCoeff() >= -1e-12) return true;
  }
  return false;
}

DomainHit DomainLocator::locate(double u, double v) const {
  DomainHit hit;
  const Eigen::Vector2d p(u, wrapV(v));
  const int i = cellU(u), j = cellV(v);
  for (int f : cells_[size_t(i) * size_t(nv_) + size_t(j)]) {
    Eigen::Vector3d w;
    if (barycentric(f, p, w)) {
      hit.face = f;
      hit.bary = w;
      hit.inside = true;
      return hit;
    }
  }
  // Not inside any triangle (a slit, the rectangle's edge): the nearest of the 3x3 cells,
  // by the clamped barycentric point.
  double best = std::numeric_limits<double>::infinity();
  for (int di = -1; di <= 1; ++di)
    for (int dj = -1; dj <= 1; ++dj) {
      const int ii = i + di;
      if (ii < 0 || ii >= nu_) continue;
      const int jj = ((j + dj) % nv_ + nv_) % nv_;
      for (int f : cells_[size_t(ii) * size_t(nv_) + size_t(jj)]) {
        const auto& t = tri_[size_t(f)];
        for (double shift : {0.0, kTwoPi, -kTwoPi}) {
          const Eigen::Vector2d q(p.x(), p.y() + shift);
          const Eigen::Vector2d e1 = t[1] - t[0], e2 = t[2] - t[0], d = q - t[0];
          const double det = e1.x() * e2.y() - e1.y() * e2.x();
          if (det == 0) continue;
          double b1 = (d.x() * e2.y() - d.y() * e2.x()) / det, b2 = (e1.x() * d.y() - e1.y() * d.x()) / det;
          b1 = std::clamp(b1, 0.0, 1.0);
          b2 = std::clamp(b2, 0.0, 1.0 - b1);
          const Eigen::Vector2d c = t[0] + b1 * e1 + b2 * e2;
          const double dist = (c - q).squaredNorm();
          if (dist < best) {
            best = dist;
            hit.face = f;
            hit.bary = Eigen::Vector3d(1 - b1 - b2, b1, b2);
          }
        }
      }
    }
  return hit;
}

Eigen::Vector3d DomainLocator::point(const DomainHit& h) const {
  if (h.face < 0 || !M_) return Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  int k = 0;
  for (auto vh : M_->fv_range(FaceHandle(h.face))) p += h.bary[k++] * toEigen(M_->point(vh));
  return p;
}

Eigen::Vector3d DomainLocator::position(double u, double v) const { return point(locate(u, v)); }

}  // namespace slitmap
