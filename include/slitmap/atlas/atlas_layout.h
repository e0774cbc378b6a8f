// The single-chart atlas layout on the parallel slit rectangle.
//
// Two layouts of the same chart (one chart, gamma_0 the bottom edge, gamma_1 the top edge,
// slits horizontal segments, U periodic):
//  - even (default): the stretch-optimized flip-free map of the slit domain (even_layout.h),
//    texels spread evenly over the surface; the image aspect is the one it chose (a power
//    of two with power_of_two);
//  - conformal: the slit rectangle itself, described below.
//
// Conformal: UV = (v / 2 pi, u / log rho): the rectangle scaled to the unit square, gamma_0 at V = 0
// (bottom), gamma_1 at V = 1 (top), v along U, no mirroring. U is periodic (period 1): the
// cut from gamma_1 to gamma_0 becomes the left and right image edges, and near the cut U
// may leave [0, 1] by the cut's wiggle; sample with REPEAT in U. The image aspect follows
// the rectangle's (2 pi : -log rho), so texels are square on the surface up to the
// conformal factor (size = the longer side; `square` forces a square image).
//
// Slit gap: both sides of a slit touch in the domain, so bilinear filtering and mip maps
// would mix the two sides of a hole. With slit_gap_px = g > 0 each slit k (level V_k,
// U in [a, b]) is opened into a lens of height g texels at its middle by the warp
//   V' = V + s (g / 2H) phi(U) psi(V - V_k),  phi = 1 - (2 (U - c) / (b - a))^2 on [a, b],
//   psi(d) = (1 - |d| H / R)^2 for |d| H < R,
// s = +1 above the slit, -1 below (for corners on the slit: the side of their face). R is
// 4 g, reduced to 0.45 of the distance to the nearest other level overlapping in U (and the
// gap to R / 2 with it). dV'/dV >= 1 - g / R > 0, and U' = U, so the continuous warp never
// folds; it is discontinuous only across the slit itself, which is a mesh boundary. Its
// piecewise-linear version on the mesh can still fold a triangle that is large against R,
// so every triangle is checked after the warp, and a slit whose warp folds one has its gap
// halved until none does (AtlasLayout::slit_gap_px_min reports the smallest gap kept).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slitmap/atlas/even_layout.h"
#include "slitmap/atlas/input_faces.h"
#include "slitmap/util/mesh.h"
#include "slitmap/map/slit_map.h"
#include "slitmap/repair/topology.h"
#include "slitmap/atlas/uv_stretch.h"

namespace slitmap {

enum class LayoutKind { Even, Conformal };
LayoutKind parseLayoutKind(const std::string& name);  // "even" | "conformal"; throws InputError
std::string layoutKindName(LayoutKind k);

struct AtlasOptions {
  int size = 2048;           // the longer image side, texels
  bool square = false;       // --aspect 1
  bool power_of_two = false; // both sides powers of two (export and run)
  double slit_gap_px = 4.0;  // 0 keeps the exact layout
  LayoutKind layout = LayoutKind::Even;
  EvenLayoutOptions even;    // square / power_of_two are taken from the fields above
};

// Pole bands: a puncture is a device of the computation, and the outputs put its one-ring
// fan back (asset_mesh.h) with the pole at the image edge of its loop, V = 0 (gamma_0) or
// V = 1 (gamma_1), the way a latitude-longitude sphere has its poles (each fan triangle's
// pole corner at the U of its ring edge's middle). To give those triangles texels, the
// layout leaves a band of b texels at that edge: V' = b0 / H + (1 - (b0 + b1) / H) V. The
// band trades rows for the fan's stretch: with s the fan's share of the surface area and
// B = r sqrt(W H / A) its height r (pole to ring edge) in mean texels, the band costs about
// 2 b / H of the texture efficiency and the fan's L2 stretch adds s B^2 / (2 b^2) to L2^2;
// the sum is least at b = (s B^2 H / 2)^(1/3), kept within [1, H / 16] texels.
// A pole on a slit (a --puncture point that became a slit) gets no band: its fan lies flat
// on the slit.
struct PoleBand {
  int loop = -1;
  double v_pole = 0;     // the pole's V: 0 or 1
  double texels = 0;     // b
};

struct AtlasLayout {
  LayoutKind kind = LayoutKind::Even;
  int width = 0, height = 0;
  std::vector<Eigen::Vector2d> uv;  // per half-edge with a face (corner at to_vertex), as written
  // The layout before the slit gap: a piecewise-linear map of the slit domain (per face of
  // the source mesh), which derived surfaces evaluate at their slit coordinates.
  std::vector<Eigen::Vector2d> uv_exact;
  double slit_gap_px = 0;           // requested
  double slit_gap_px_min = 0;       // the smallest gap kept on any slit (halved where the warp would fold)
  struct Density { double min = 0, median = 0, max = 0; } texel_density;  // texels per unit surface area
  UvStretch stretch;                // of uv, as written (flipped: flipped_uv of the report)
  EvenLayoutResult even;            // iterations, energy, ... (when the even layout was computed)
  std::string fallback;             // why the conformal layout was written although even was asked
  std::vector<PoleBand> pole_bands; // the bands left for the punctures' fans (at most two)
  UnsplitResult unsplit;            // split vertices put on their edges (input_faces.h)
};


// Throws InputError for a size outside [16, 16384]. With the topology's poles and splits,
// the layout leaves the pole bands and is made a layout of the input's faces too
// (unsplitLayout, before the slit gap).
AtlasLayout layoutAtlas(const TriMesh& mesh, const SlitMap& map, const std::vector<BoundaryLoop>& loops,
                        const AtlasOptions& options, const std::vector<Pole>& poles = {},
                        const std::vector<SplitVertex>& splits = {});
// The layout of a prepared surface: its loops, poles and splits from its topology.
AtlasLayout layoutAtlas(const TriMesh& mesh, const SlitMap& map, const TopologyResult& topology, const AtlasOptions& options);

// (Re)applies the slit gap to a layout (its uv from uv_exact, the gaps, texel density and
// stretch): the last step of layoutAtlas, also used to bake a derived surface's
// displacement map with a gap in a layout computed without one.
void applySlitGap(const TriMesh& mesh, const SlitMap& map, const std::vector<BoundaryLoop>& loops, double slit_gap_px,
                  AtlasLayout& layout);

// Texels per unit of surface area of the layout as written (L.uv at L.width x L.height): min,
// median, max over the faces, into L.texel_density.
void measureTexelDensity(const TriMesh& mesh, AtlasLayout& layout);

// The atlas UV of a point of the slit domain: the layout's map evaluated on the source
// face and barycentrics that hold it (DomainLocator::locate), before the slit gap, or with
// it (the UVs as written, so the point sits on its own side of an opened slit).
Eigen::Vector2d layoutUV(const TriMesh& mesh, const AtlasLayout& layout, int face, const Eigen::Vector3d& bary,
                         bool with_slit_gap = false);

}  // namespace slitmap
