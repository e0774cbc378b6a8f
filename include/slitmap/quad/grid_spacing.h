// Spacing of the quad grid's rows (iso-lines of u) or columns (iso-lines of v).
//
// With grading g = 0 rows and columns are evenly
// spaced (square quads in the domain, near square on the surface: the map is conformal).
// With g > 0 the spacing along an axis is proportional to (lambda_max / lambda(x))^g, where
// lambda(x) is the RMS conformal factor of the surface over the domain band at coordinate x
// (sqrt of surface area over domain area, smoothed over a few bins) and lambda_max its
// maximum, floored so a cell is at most 8x wider than the finest: where the map shrinks the
// surface (around a puncture, a far limb) the grid thins out and the budget moves to where
// quads are largest on the surface (g = 1: about equal spacing on the surface). Grid lines
// sit at equal steps of the measure Phi(x) = integral of max((lambda / lambda_max)^g, 1/8),
// so g = 0 is exactly the even spacing. Rows and columns are graded separably (the grid
// stays iso-lines of u and v).
#pragma once

#include <vector>

#include "slitmap/util/mesh.h"
#include "slitmap/map/slit_map.h"

namespace slitmap {

class GridSpacing {
 public:
  enum Axis { U = 0, V = 1 };  // U: u over [log rho, 0]; V: v over [0, 2 pi), periodic
  GridSpacing(const TriMesh& mesh, const SlitMap& map, double grading, Axis axis);
  // Phi(x), increasing; the identity when the grading is 0. Periodic axes continue by whole
  // periods.
  double measure(double x) const;
  // The x in [lo, hi] with measure(x) = m (measure is monotone).
  double inverse(double m, double lo, double hi) const;
  bool even() const { return g_ <= 0; }

 private:
  double lo_, hi_;
  bool periodic_;
  double g_;
  std::vector<double> phi_;
};

// The RMS conformal factor (sqrt of surface area over domain area) in `bins` equal bands
// of u over [log rho, 0] (bin 0 at log rho) or of v over [0, 2 pi), smoothed over +-4 bins.
std::vector<double> conformalFactorProfile(const TriMesh& mesh, const SlitMap& map, GridSpacing::Axis axis, int bins);

// The conformal factor's mean over the domain between rows u_lo and u_hi (weighted by
// domain area): the mean surface edge of quads spread evenly over that part of the domain
// is their domain side times this.
double meanConformalFactor(const TriMesh& mesh, const SlitMap& map, double u_lo, double u_hi);

}  // namespace slitmap
