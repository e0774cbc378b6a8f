// A float image in memory: row 0 is the top row, pixels interleaved, values linear unless
// noted. Sampling helpers for bilinear lookups with REPEAT or CLAMP wrapping.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace slitmap {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // width * height * channels

  Image() = default;
  Image(int w, int h, int c, float fill = 0.f) : width(w), height(h), channels(c), pixels(size_t(w) * size_t(h) * size_t(c), fill) {}
  float* at(int x, int y) { return &pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels)]; }
  const float* at(int x, int y) const { return &pixels[(size_t(y) * size_t(width) + size_t(x)) * size_t(channels)]; }
  bool empty() const { return pixels.empty(); }
};

enum class Wrap { Repeat, Clamp };

// Bilinear sample at texture coordinates (s, t) with the OBJ/OpenGL convention: t = 0 is the
// bottom row. out receives `channels` values.
void sampleBilinear(const Image& img, double s, double t, Wrap wrap_s, Wrap wrap_t, float* out);

// sRGB transfer functions (IEC 61966-2-1).
float srgbToLinear(float c);
float linearToSrgb(float c);

}  // namespace slitmap
