#include "slitmap/quad/quad_mesh.h"

#include <cmath>
#include <complex>

namespace slitmap {

std::array<Eigen::Vector2d, 4> quadCornerTau(const QuadMesh& Q, size_t f) {
  std::array<Eigen::Vector2d, 4> c;
  for (int k = 0; k < 4; ++k) c[size_t(k)] = Q.tau[size_t(Q.quads[f][size_t(k)])];
  for (int k = 1; k < 4; ++k)
    if (c[size_t(k)].y() < c[0].y() - M_PI) c[size_t(k)].y() += 2 * M_PI;
    else if (c[size_t(k)].y() > c[0].y() + M_PI) c[size_t(k)].y() -= 2 * M_PI;
  return c;
}

Eigen::Vector2d quadBilinearTau(const QuadMesh& Q, size_t f, double s, double t) {
  const std::array<Eigen::Vector2d, 4> c = quadCornerTau(Q, f);
  return (1 - s) * (1 - t) * c[0] + s * (1 - t) * c[1] + s * t * c[2] + (1 - s) * t * c[3];
}

bool quadPointTau(const QuadMesh& Q, size_t f, double s, double t, Eigen::Vector2d& tau) {
  if (f < Q.grid_quads) {
    tau = quadBilinearTau(Q, f, s, t);
    return true;
  }
  const QuadMesh::Cap* cap = nullptr;
  for (const auto& c : Q.caps)
    if (f >= c.begin && f < c.end) cap = &c;
  if (!cap) return false;
  const double eps = std::exp(-std::abs(cap->u_pole - cap->u_row));
  std::complex<double> w[4];
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector2d x = Q.tau[size_t(Q.quads[f][size_t(k)])];
    const double r = std::exp(-std::abs(x.x() - cap->u_row));
    w[k] = std::polar(r, cap->top ? -x.y() : x.y());
  }
  const std::complex<double> z = (1 - s) * (1 - t) * w[0] + s * (1 - t) * w[1] + s * t * w[2] + (1 - s) * t * w[3];
  const double r = std::abs(z);
  if (!(r > eps * (1 + 1e-9)) || r > 1) return false;
  const double v = cap->top ? -std::arg(z) : std::arg(z);
  tau = Eigen::Vector2d(cap->top ? cap->u_row - std::log(r) : cap->u_row + std::log(r), v - 2 * M_PI * std::floor(v / (2 * M_PI)));
  return true;
}

}  // namespace slitmap
