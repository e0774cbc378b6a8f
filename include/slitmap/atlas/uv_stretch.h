// Texture-stretch measures of a UV layout, as the field measures atlases.
//
// For a triangle T with surface area A3 and the Jacobian J of surface -> image (image in
// texel units, so texels are square), sigma_1 >= sigma_2 its singular values:
//   L2 stretch (Sander, Snyder, Gortler, Hoppe 2001, "Texture mapping progressive meshes",
//   eq. 3, of the inverse map image -> surface, singular values 1 / sigma_i):
//     L2(T)^2 = (sigma_1^-2 + sigma_2^-2) / 2,
//     L2 = sqrt(sum A3 L2(T)^2 / sum A3) * sqrt(sum Aimg / sum A3)   (normalized: 1 for an
//     isometry up to scale, > 1 otherwise);
//   texture efficiency = (chart area / image area) / L2^2: the share of the image's texels
//     that count when the surface is to be sampled evenly (1: every texel carries the same
//     surface area, squarely);
//   anisotropy = area-weighted mean of sigma_1 / sigma_2 (1: square texels on the surface).
// Triangles with det J <= 0 are flipped; their L2 is infinite (efficiency 0).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "slitmap/util/mesh.h"

namespace slitmap {

struct UvStretch {
  double l2 = 0;             // normalized L2 stretch (inf when a triangle is flipped or degenerate)
  double efficiency = 0;     // chart share / l2^2
  double chart_share = 0;    // sum of image areas / image area
  double anisotropy = 0;     // area-weighted mean sigma_max / sigma_min (flipped faces excluded)
  long flipped = 0;          // det J <= 0 (image orientation against the mesh's)
};

// uv: per half-edge with a face (the corner at to_vertex), in [0, 1]^2 image coordinates
// (U may leave [0, 1]: the area is the same); width and height: the image in texels.
UvStretch measureUvStretch(const TriMesh& mesh, const std::vector<Eigen::Vector2d>& uv, double width, double height);

}  // namespace slitmap
