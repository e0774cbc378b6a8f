#include "slitmap/quad_mesh.h"

#include <cmath>

namespace slitmap {

std::array<Eigen::Vector2d, 4> quadCornerTau(const QuadMesh& Q, size_t f) {
  std::array<Eigen::Vector2d, 4> c;
  for (int k = 0; k < 4; ++k) c[size_t(k)] = Q.tau[size_t(Q.quads[f][size_t(k)])];
  for (int k = 1; k < 4; ++k)
    if (c[size_t(k)].y() < c[0].y() - M_PI) c[size_t(k)].y() += 2 * M_PI;
    else if (c[size_t(k)].y() > c[0].y() + M_PI) c[size_t(k)].y() -= 2 * M_PI;
  return c;
}

}  // namespace slitmap
