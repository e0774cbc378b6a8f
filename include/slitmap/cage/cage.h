// Catmull-Clark control cages for OpenSubdiv, fitted to the scan.
//
// The quad remesh is the cage topology: a Far::TopologyRefiner (Catmull-Clark, boundary
// interpolation EDGE_AND_CORNER, so rim and slit boundaries are boundaries and their valence-2
// vertices corners). Every cage face is a ptex face; a point (s, t) of a grid face f has slit
// coordinates bilinear in the face's corner (u, v), so the input surface point that the limit
// surface should pass through is known exactly through the shared domain. Fitting solves the
// weighted least-squares problem  min_P sum_k a_k |sum_i w_ki P_i - x_k|^2  over the cage
// points P, with w the rows of Far::LimitStencilTable at the cage vertices and at extra
// samples per grid face, x_k the input points at the same (u, v) and a_k the sample's face
// area over the mean (so the fit minimizes the area-weighted error the deviation reports).
// Pole-cap faces are fitted too (their samples' slit coordinates through the cap's disk,
// quadPointTau); cap vertices inside the removed one-ring (no slit coordinates) are pinned
// to their positions on the input with weight trace(W^T W)/n, every other vertex gets a
// 1e-10 ridge toward its quad position: (W^T A W + D) P = W^T A X + D P0, solved with the
// project's sparse Cholesky, residual checked.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "slitmap/map/domain_locator.h"
#include "slitmap/util/mesh.h"
#include "slitmap/quad/quad_remesh.h"

namespace slitmap {

// Cages are built on the quad remesh, square (grading 0) or graded by the conformal factor
// (QuadOptions::grading, 1: about even spacing on the surface). On scans the fit error lives
// where cage faces are large on the surface and grading 1 evens them out (corpus:
// area-weighted fitted RMS 1.5-3.4x lower); on smooth surfaces square faces fit better (a
// sphere: 4x lower at grading 0). By default both are fitted and the better one is kept.
inline const std::vector<double> kDefaultCageGradings = {0.0, 1.0};

struct CageOptions {
  bool fit = true;
  int samples_per_face = 3;  // s, t grid of fitting samples per face (plus the cage vertices)
};

struct CageDeviation {
  // Limit surface vs input at the same slit coordinates, 5x5 samples per face, relative to
  // the bbox diagonal: rms is area-weighted (each face's samples weighted by its surface
  // area), rms_per_sample the plain mean over samples, max the largest.
  double rms = 0, max = 0, rms_per_sample = 0;
};

struct Cage {
  QuadMesh quads;                       // topology and (u, v) of the cage vertices
  std::vector<Eigen::Vector3d> points;  // control points (fitted, or the quad vertices)
  CageDeviation fitted, unfitted;
  double solve_residual = 0;
  long samples = 0;
  double grading = 0;  // of the quad remesh the cage was built on
  // When a candidate grid was locally refined (quads.adapt): the best fitted deviation of the
  // unrefined grids at the same gradings, which were fitted too.
  bool compared_unadapted = false;
  CageDeviation fitted_unadapted;
};

Cage buildCage(const TriMesh& mesh, const SlitMap& map, const DomainLocator& locator, const QuadMesh& quads,
               const CageOptions& options);

// The cage on the quad remesh (options `quads`, poles) at each of `gradings`, keeping the
// one with the lowest fitted area-weighted RMS (the first on ties). Where the remesh is
// locally refined (QuadOptions::adapt), the unrefined grid is fitted as well and competes.
Cage buildCageChoosingGrading(const TriMesh& mesh, const SlitMap& map, const DomainLocator& locator, QuadOptions quads,
                              const std::vector<double>& gradings, const CageOptions& options);

// Limit-surface deviation of control points P over the cage topology (OpenSubdiv limit
// stencils at a 5x5 grid per face, caps included outside their removed one-ring) against
// the input at the same slit coordinates.
CageDeviation limitDeviation(const QuadMesh& topology, const std::vector<Eigen::Vector3d>& points, const TriMesh& mesh,
                             const DomainLocator& locator);

// The same deviation with the limit surface evaluated through Far::PatchTable (Gregory end
// caps, double precision) and Far::PatchMap instead of limit stencils: an independent
// OpenSubdiv evaluation path, used to check a written cage.
CageDeviation limitDeviationByPatches(const QuadMesh& topology, const std::vector<Eigen::Vector3d>& points,
                                      const TriMesh& mesh, const DomainLocator& locator);

// The exact limit surface of a cage for point queries: Far::PatchTable (Gregory end caps,
// double precision) with the control points refined once, Far::PatchMap to find the patch
// of a ptex point. Faces are ptex faces (a pure quad mesh: face f is ptex face f). Const
// queries are thread-safe.
class LimitSurface {
 public:
  LimitSurface(const QuadMesh& topology, const std::vector<Eigen::Vector3d>& points);
  ~LimitSurface();
  LimitSurface(const LimitSurface&) = delete;
  LimitSurface& operator=(const LimitSurface&) = delete;
  // The limit point at (s, t) in [0, 1]^2 of face `face` and, if asked, its derivatives.
  void evaluate(int face, double s, double t, Eigen::Vector3d& P, Eigen::Vector3d* dPds = nullptr,
                Eigen::Vector3d* dPdt = nullptr) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The limit surface tessellated at level K: (2^K + 1)^2 points per face with their slit
// coordinates (v unwrapped per face), two triangles per grid cell.
struct Tessellation {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector2d> tau;
  std::vector<std::array<int, 3>> triangles;
};
Tessellation limitTessellation(const QuadMesh& topology, const std::vector<Eigen::Vector3d>& points, int level);

// Two triangles per cell of per-face n x n point grids (face f's point (i, j) at index
// f n^2 + i n + j, (s, t) = (i, j) / (n - 1)), counter-clockwise as the face.
std::vector<std::array<int, 3>> faceGridTriangles(size_t faces, int n);


// The limit surface tessellated at level K ((2^K + 1)^2 points per face, shared along
// edges only by position) with (U, V) per vertex, as an OBJ of triangles.
void writeLimitObj(const std::string& path, const QuadMesh& topology, const std::vector<Eigen::Vector3d>& points,
                   int level, double log_rho);

// The cage as OBJ quads (no tags needed: EDGE_AND_CORNER boundary interpolation makes the
// boundary valence-2 vertices corners by rule), with per-corner texture coordinates when
// corner_uv is given (one per face corner, in the faces' order).
void writeCageObj(const std::string& path, const QuadMesh& topology, const std::vector<Eigen::Vector3d>& points,
                  const std::vector<std::array<Eigen::Vector2d, 4>>* corner_uv = nullptr);

}  // namespace slitmap
