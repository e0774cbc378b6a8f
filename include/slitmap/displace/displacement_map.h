// Displacement maps on a cage's limit surface: the scan detail the smooth limit misses,
// baked in the atlas the scan and the cage share through the slit domain.
//
// A point (f, s, t) of cage face f has slit coordinates tau(f, s, t) (quadPointTau:
// bilinear on grid faces, through the disk on caps), so it has two surface points: the
// limit point P(f, s, t) (OpenSubdiv, LimitSurface) and the scan point X(tau) with the same
// slit coordinates (DomainLocator). The displacement is D = X - P, stored per texel of the
// atlas at the texel's (f, s, t):
//  - vector mode (default): D in the limit's tangent frame (T, B, N), 3 float channels:
//      N = P_s x P_t / |P_s x P_t| (the limit normal, outward as the scan's faces),
//      T = the unit projection onto the tangent plane of dP/dv, the derivative along the
//          slit coordinate v (solved from [P_s P_t] = [dP/du dP/dv] dtau/d(s,t)); it runs
//          along the atlas's U axis (exactly in the conformal layout, up to the layout's
//          distortion in the even one) and is continuous across cage faces, because grid
//          faces are rectangles of the domain,
//      B = N x T;
//    the surface is rebuilt as P + D_T T + D_B B + D_N N and passes through the scan point
//    of every texel;
//  - normal mode: a scalar h along N, 1 float channel: the line P + h N cut with the scan
//    (the hit with the smallest |h| within 4 |D| + 1e-3 of the diagonal; D . N where the
//    line misses, e.g. across a hole's rim).
// The scan is rasterized in its own atlas (the layout with its slit gap, one sample at each
// texel centre), so a texel's scan point X is the one every other bake uses there; X's slit
// coordinates are located on the cage faces (a locator over the faces' tessellation, then
// Newton on the cap's disk map) to give (f, s, t). Texels no face covers (slit gaps) are
// dilated from their own side, as in every bake (bake.h). Deterministic: the same image at
// any thread count.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "slitmap/atlas/atlas_layout.h"
#include "slitmap/cage/cage.h"
#include "slitmap/map/domain_locator.h"
#include "slitmap/util/image.h"
#include "slitmap/util/mesh.h"

namespace slitmap {

enum class DisplacementMode { Vector, Normal };
DisplacementMode parseDisplacementMode(const std::string& name);  // "vector" | "normal"; throws InputError
std::string displacementModeName(DisplacementMode mode);

struct DisplacementOptions {
  DisplacementMode mode = DisplacementMode::Vector;
  int locator_level = 3;  // each cage face cut into 2 (2^level)^2 triangles to locate slit coordinates
  int threads = 2;
  // The slit gap the map is baked with when the given layout has none (export's derived
  // surfaces use the exact layout): texels at a slit then never mix its two rims.
  double slit_gap_px = 4.0;
};

struct DisplacementMap {
  Image image;  // width x height of the atlas; 3 channels (T, B, N) or 1 (h); mesh units
  DisplacementMode mode = DisplacementMode::Vector;
  double coverage = 0;        // texels covered before dilation
  long dilated_texels = 0;
  double max_magnitude = 0;   // largest |D| (vector) or |h| (normal) over covered texels, mesh units
  long line_misses = 0;       // normal mode: texels where the line missed the scan (or filled only from such)
};

// The shared geometry of baking and rebuilding: the scan, its locator and atlas layout,
// the cage topology and its limit surface.
struct DisplacementContext {
  const TriMesh& scan;
  const SlitMap& map;
  const DomainLocator& locator;
  const AtlasLayout& layout;
  const QuadMesh& topology;
  const LimitSurface& limit;
};

DisplacementMap bakeDisplacement(const DisplacementContext& ctx, const DisplacementOptions& options);

// The displaced limit surface: the limit tessellated at `level` ((2^level + 1)^2 points per
// face), each point moved by the map sampled bilinearly at its atlas UV (U repeats, V
// clamps). Points of neighbouring faces that coincide are welded (1e-6 of the diagonal),
// so the result is one surface.
struct DisplacedSurface {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::array<int, 3>> triangles;
};
DisplacedSurface displacedLimit(const DisplacementContext& ctx, const DisplacementMap& map, int level);
// The displaced points before welding, in limitTessellation's order (per face, (s, t) =
// (i, j) / 2^level at index i (2^level + 1) + j).
std::vector<Eigen::Vector3d> displacedPoints(const DisplacementContext& ctx, const DisplacementMap& map, int level);
// Welds such points (displacedPoints' order) into one surface.
DisplacedSurface weldDisplaced(const DisplacementContext& ctx, const std::vector<Eigen::Vector3d>& points, int level);

// Distances of a rebuilt surface to the scan, relative to the scan's bounding-box diagonal:
// to_scan from the surface's vertices (area-weighted RMS, max), from_scan from the scan's
// vertices to the surface; hausdorff = the larger max.
struct ReconstructionError {
  double rms = 0, max_to_scan = 0, rms_from_scan = 0, max_from_scan = 0, hausdorff = 0;
};
ReconstructionError reconstructionError(const DisplacedSurface& surface, const TriMesh& scan, int threads = 2);

// The atlas UVs of every cage face's corners (looked up a hair inside the face, U unwrapped
// per face): the cage's texture coordinates for the map in a DCC tool.
std::vector<std::array<Eigen::Vector2d, 4>> cageCornerUVs(const DisplacementContext& ctx);

// The displaced surface as OBJ.
void writeDisplacedObj(const std::string& path, const DisplacedSurface& surface);

}  // namespace slitmap
