// One atlas for every part of a multi-part asset: each part's slit rectangle packed into one
// image at one texel density.
//
// What it computes: for parts with surface areas A_k and layout aspects a_k (width / height
// of the part's own chart), rectangles w_k x h_k with w_k h_k = d A_k and w_k / h_k = a_k
// (the same texels per unit area d for all, so texel density is even across parts), placed
// without overlap in a W x H image, with the largest d that fits. A slit rectangle is gap-free,
// so this is rectangle packing, the easiest kind: shelves (rows) of rectangles in decreasing
// height, left to right, d found by bisection on "the shelves fit" (monotone in d).
//
// Each rectangle is periodic in U within its own columns: REPEAT across the whole image no
// longer applies, so its chart's wrap is kept by pad columns on both sides that duplicate the
// columns at the other edge (a face whose U runs past the part's right edge continues into
// the right pad, which shows the part's first columns). Faces are re-wrapped first (each
// moved by whole periods so its centroid lies in the chart) and the chart turned in U so its
// wrap crosses the faces that overhang it least, so the pads only hold the faces that
// straddle the wrap: each pad their largest overhang on its side, in texels. Between rectangles a gutter
// of `gutter` texels (filled from each rectangle's edge) keeps bilinear filtering and the
// first mip levels from mixing parts.
#pragma once

#include <vector>

namespace slitmap {

struct PartSize {
  double area = 0;      // surface area
  double aspect = 1;    // chart width / height
  double overhang_left = 0, overhang_right = 0;  // the pads needed, as fractions of the chart's width
};

struct PartRect {
  int x = 0, y = 0;     // top-left of the padded rectangle, in texels (row 0 at the top)
  int w = 0, h = 0;     // the chart's own columns and rows
  int pad = 0;          // pad columns on the left (the chart starts at x + pad)
  int pad_right = 0;    // and on the right (the rectangle is pad + w + pad_right wide)
};

struct Packing {
  std::vector<PartRect> rects;   // per part, in the parts' order
  double texels_per_area = 0;    // d
  double used_share = 0;         // sum of the charts' w h over W H
};

// Throws InputError if even 4 x 4 texels per part do not fit.
Packing packParts(const std::vector<PartSize>& parts, int width, int height, int gutter);

}  // namespace slitmap
