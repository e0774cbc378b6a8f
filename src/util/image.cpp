#include "slitmap/util/image.h"

#include <algorithm>
#include <cmath>

namespace slitmap {

namespace {
inline int wrapIndex(long i, int n, Wrap w) {
  if (i >= 0 && i < n) return int(i);  // the common case: no modulo
  if (w == Wrap::Clamp) return int(std::clamp<long>(i, 0, n - 1));
  long r = i % n;
  return int(r < 0 ? r + n : r);
}
}  // namespace

void sampleBilinear(const Image& img, double s, double t, Wrap ws, Wrap wt, float* out) {
  const double x = s * img.width - 0.5, y = (1.0 - t) * img.height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const float ax = float(x - fx), ay = float(y - fy);
  const int x0 = wrapIndex(long(fx), img.width, ws), x1 = wrapIndex(long(fx) + 1, img.width, ws);
  const int y0 = wrapIndex(long(fy), img.height, wt), y1 = wrapIndex(long(fy) + 1, img.height, wt);
  const float *p00 = img.at(x0, y0), *p10 = img.at(x1, y0), *p01 = img.at(x0, y1), *p11 = img.at(x1, y1);
  const float w00 = (1 - ax) * (1 - ay), w10 = ax * (1 - ay), w01 = (1 - ax) * ay, w11 = ax * ay;
  if (img.channels == 3) {
    for (int c = 0; c < 3; ++c) out[c] = w00 * p00[c] + w10 * p10[c] + w01 * p01[c] + w11 * p11[c];
    return;
  }
  for (int c = 0; c < img.channels; ++c) out[c] = w00 * p00[c] + w10 * p10[c] + w01 * p01[c] + w11 * p11[c];
}

float srgbToLinear(float c) { return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f); }
float linearToSrgb(float c) {
  c = std::clamp(c, 0.f, 1.f);
  return c <= 0.0031308f ? 12.92f * c : 1.055f * std::pow(c, 1.f / 2.4f) - 0.055f;
}

}  // namespace slitmap
