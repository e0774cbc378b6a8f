#include "slitmap/atlas/part_packing.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "slitmap/util/error.h"

namespace slitmap {

namespace {

// Sizes at density d, then shelves; false if they do not fit.
bool tryPack(const std::vector<PartSize>& parts, double d, int W, int H, int gutter, std::vector<PartRect>& rects) {
  const size_t n = parts.size();
  rects.assign(n, {});
  for (size_t k = 0; k < n; ++k) {
    const double a = std::max(parts[k].aspect, 1e-3);
    rects[k].w = std::max(4, int(std::floor(std::sqrt(d * parts[k].area * a))));
    rects[k].h = std::max(4, int(std::floor(std::sqrt(d * parts[k].area / a))));
    rects[k].pad = int(std::ceil(parts[k].overhang_left * rects[k].w)) + 1;
    rects[k].pad_right = int(std::ceil(parts[k].overhang_right * rects[k].w)) + 1;
  }
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return rects[a].h > rects[b].h; });
  int x = 0, y = 0, shelf = 0;
  for (size_t k : order) {
    PartRect& r = rects[k];
    const int width = r.pad + r.w + r.pad_right;
    if (width > W || r.h > H) return false;
    if (x > 0 && x + width > W) {  // next shelf
      y += shelf + gutter;
      x = 0;
      shelf = 0;
    }
    if (y + r.h > H) return false;
    r.x = x;
    r.y = y;
    x += width + gutter;
    shelf = std::max(shelf, r.h);
  }
  return true;
}

}  // namespace

Packing packParts(const std::vector<PartSize>& parts, int W, int H, int gutter) {
  Packing P;
  double total = 0;
  for (const auto& p : parts) total += p.area;
  if (parts.empty() || !(total > 0)) throw InputError("packing: no part with a surface");
  double lo = 0, hi = 2.0 * double(W) * double(H) / total;  // d above which even the charts alone overflow
  std::vector<PartRect> rects;
  if (!tryPack(parts, 1e-300, W, H, gutter, rects))
    throw InputError("packing: " + std::to_string(parts.size()) + " parts do not fit a " + std::to_string(W) + "x" +
                     std::to_string(H) + " atlas at 4x4 texels each (use a larger --size)");
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (tryPack(parts, mid, W, H, gutter, rects)) lo = mid;
    else hi = mid;
  }
  tryPack(parts, lo, W, H, gutter, P.rects);
  P.texels_per_area = lo;
  double used = 0;
  for (const auto& r : P.rects) used += double(r.w) * double(r.h);
  P.used_share = used / (double(W) * double(H));
  return P;
}

}  // namespace slitmap
