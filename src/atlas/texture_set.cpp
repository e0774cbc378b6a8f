#include "slitmap/atlas/texture_set.h"

#include <algorithm>
#include <cmath>

namespace slitmap {

namespace {

// sRGB-encoded byte -> linear float (IEC 61966-2-1), once.
const std::array<float, 256>& srgbTable() {
  static const std::array<float, 256> t = [] {
    std::array<float, 256> a{};
    for (int i = 0; i < 256; ++i) a[size_t(i)] = srgbToLinear(float(i) / 255.f);
    return a;
  }();
  return t;
}

std::uint8_t encodeSrgb8(float linear) {
  const float v = linearToSrgb(std::clamp(linear, 0.f, 1.f));
  return std::uint8_t(std::lround(v * 255.f));
}

int wrapIndex(int i, int n, Wrap w) {
  if (w == Wrap::Clamp) return std::clamp(i, 0, n - 1);
  i %= n;
  return i < 0 ? i + n : i;
}

}  // namespace

TextureImage TextureImage::fromLinear(const Image& img) {
  TextureImage T;
  Level L;
  L.width = img.width;
  L.height = img.height;
  L.linear.resize(size_t(img.width) * size_t(img.height) * 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c)
        L.linear[(size_t(y) * size_t(img.width) + size_t(x)) * 3 + size_t(c)] = img.at(x, y)[img.channels >= 3 ? c : 0];  // grey (+ alpha) replicated
  T.levels_.push_back(std::move(L));
  T.buildMips();
  return T;
}

TextureImage TextureImage::fromSrgb8(int w, int h, std::vector<std::uint8_t> rgb) {
  TextureImage T;
  T.srgb8_ = true;
  Level L;
  L.width = w;
  L.height = h;
  L.srgb8 = std::move(rgb);
  T.levels_.push_back(std::move(L));
  T.buildMips();
  return T;
}

double TextureImage::estimateBytes(double w, double h, bool srgb8) { return w * h * 3 * (srgb8 ? 1.0 : 4.0) * 4.0 / 3.0; }

size_t TextureImage::bytes() const {
  size_t n = 0;
  for (const auto& L : levels_) n += L.srgb8.size() + 4 * L.linear.size();
  return n;
}

// Each next level: 2x2 box filter in linear light (a last odd row or column averages with
// itself), until 1x1.
void TextureImage::buildMips() {
  const auto& table = srgbTable();
  while (levels_.back().width > 1 || levels_.back().height > 1) {
    const Level& A = levels_.back();
    Level B;
    B.width = std::max(1, (A.width + 1) / 2);
    B.height = std::max(1, (A.height + 1) / 2);
    (srgb8_ ? B.srgb8.resize(size_t(B.width) * size_t(B.height) * 3) : B.linear.resize(size_t(B.width) * size_t(B.height) * 3));
    for (int y = 0; y < B.height; ++y)
      for (int x = 0; x < B.width; ++x)
        for (int c = 0; c < 3; ++c) {
          float sum = 0;
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
              const size_t i = (size_t(std::min(2 * y + dy, A.height - 1)) * size_t(A.width) + size_t(std::min(2 * x + dx, A.width - 1))) * 3 + size_t(c);
              sum += srgb8_ ? table[A.srgb8[i]] : A.linear[i];
            }
          const size_t o = (size_t(y) * size_t(B.width) + size_t(x)) * 3 + size_t(c);
          if (srgb8_) B.srgb8[o] = encodeSrgb8(0.25f * sum);
          else B.linear[o] = 0.25f * sum;
        }
    levels_.push_back(std::move(B));
  }
}

void TextureImage::tap(const Level& L, int x, int y, float out[3]) const {
  const size_t i = (size_t(y) * size_t(L.width) + size_t(x)) * 3;
  if (srgb8_) {
    const auto& table = srgbTable();
    out[0] = table[L.srgb8[i]], out[1] = table[L.srgb8[i + 1]], out[2] = table[L.srgb8[i + 2]];
  } else {
    out[0] = L.linear[i], out[1] = L.linear[i + 1], out[2] = L.linear[i + 2];
  }
}

// Texel centres at (i + 0.5) / n; row 0 at the top (t = 1).
void TextureImage::bilinear(const Level& L, double s, double t, Wrap ws, Wrap wt, float out[3]) const {
  // Into one period (or the image) first: texel indices stay small whatever the UVs.
  s = ws == Wrap::Repeat ? s - std::floor(s) : std::clamp(s, -1.0, 2.0);
  t = wt == Wrap::Repeat ? t - std::floor(t) : std::clamp(t, -1.0, 2.0);
  const double x = s * L.width - 0.5, y = (1.0 - t) * L.height - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const float ax = float(x - fx), ay = float(y - fy);
  const int x0 = wrapIndex(int(fx), L.width, ws), x1 = wrapIndex(int(fx) + 1, L.width, ws);
  const int y0 = wrapIndex(int(fy), L.height, wt), y1 = wrapIndex(int(fy) + 1, L.height, wt);
  float a[3], b[3], c[3], d[3];
  tap(L, x0, y0, a);
  tap(L, x1, y0, b);
  tap(L, x0, y1, c);
  tap(L, x1, y1, d);
  for (int k = 0; k < 3; ++k) out[k] = (1 - ay) * ((1 - ax) * a[k] + ax * b[k]) + ay * ((1 - ax) * c[k] + ax * d[k]);
}

void TextureImage::dropFinerThan(int level) {
  level = std::clamp(level, 0, int(levels_.size()) - 1);
  for (int l = first_level_; l < level; ++l) {
    levels_[size_t(l)].srgb8 = {};
    levels_[size_t(l)].linear = {};
  }
  first_level_ = std::max(first_level_, level);
}

void TextureImage::sample(double s, double t, double lod, Wrap ws, Wrap wt, float out[3]) const {
  if (!std::isfinite(s) || !std::isfinite(t)) s = t = 0;
  if (!(lod > first_level_)) lod = first_level_;
  if (lod == 0) return bilinear(levels_[0], s, t, ws, wt, out);
  const double top = double(levels_.size() - 1);
  lod = std::min(lod, top);
  const int l0 = int(std::floor(lod));
  const float f = float(lod - l0);
  bilinear(levels_[size_t(l0)], s, t, ws, wt, out);
  if (f == 0 || l0 + 1 > int(top)) return;
  float hi[3];
  bilinear(levels_[size_t(l0) + 1], s, t, ws, wt, hi);
  for (int k = 0; k < 3; ++k) out[k] = (1 - f) * out[k] + f * hi[k];
}

TextureSet TextureSet::single(TextureImage image) {
  TextureSet S;
  S.materials.emplace_back();
  S.materials[0].name = "texture";
  S.images.resize(1);
  S.images[0][0] = std::make_shared<const TextureImage>(std::move(image));
  return S;
}

const TextureImage* TextureSet::imageFor(int m, const Eigen::Vector2f& c, Eigen::Vector2f& offset, bool& clamp) const {
  offset.setZero();
  clamp = false;
  if (m < 0 || size_t(m) >= images.size()) return nullptr;
  const auto& tiles = images[size_t(m)];
  int key = 0;
  if (materials[size_t(m)].udim) {
    key = udimTileOf(c);
    if (key < 0) return nullptr;
    offset = Eigen::Vector2f(float((key - 1001) % 10), float((key - 1001) / 10));
    clamp = true;
  }
  const auto it = tiles.find(key);
  return it == tiles.end() ? nullptr : it->second.get();
}

size_t TextureSet::bytes() const {
  size_t n = 0;
  for (const auto& tiles : images)
    for (const auto& [k, img] : tiles) n += img->bytes();
  return n;
}

int udimTileOf(const Eigen::Vector2f& c) {
  const double u = std::floor(c.x()), v = std::floor(c.y());
  if (!(u >= 0 && u <= 9 && v >= 0 && v <= 99)) return -1;
  return 1001 + int(u) + 10 * int(v);
}

std::string udimTilePath(const std::string& pattern, int tile) {
  std::string p = pattern;
  const size_t at = p.rfind("<UDIM>");
  if (at != std::string::npos) p.replace(at, 6, std::to_string(tile));
  return p;
}

std::vector<std::set<int>> imagesUsed(const TriMesh& M, const std::vector<Pole>& poles, const std::vector<Material>& materials,
                                      const std::vector<int>& face_material) {
  std::vector<std::set<int>> used(materials.size());
  OriginProperties o;
  const bool origins = findOrigins(M, o);
  auto materialOf = [&](int origin) {
    if (face_material.empty()) return materials.empty() ? -1 : 0;
    return origin >= 0 && size_t(origin) < face_material.size() ? face_material[size_t(origin)] : -1;
  };
  auto use = [&](int m, const std::array<Eigen::Vector2f, 3>& uv) {
    if (m < 0 || size_t(m) >= materials.size() || !materials[size_t(m)].base_color.present()) return;
    if (!materials[size_t(m)].udim) {
      used[size_t(m)].insert(0);
      return;
    }
    const auto& A = materials[size_t(m)].transform;
    const Eigen::Vector2f c = (uv[0] + uv[1] + uv[2]) / 3.f;
    const int tile = udimTileOf(A.leftCols<2>() * c + A.col(2));
    if (tile > 0) used[size_t(m)].insert(tile);
  };
  const bool uv = M.has_halfedge_texcoords2D();
  for (auto f : M.faces()) {
    std::array<Eigen::Vector2f, 3> t{};
    int k = 0;
    for (auto h : M.fh_range(f)) {
      if (uv) t[size_t(k)] = Eigen::Vector2f(M.texcoord2D(h)[0], M.texcoord2D(h)[1]);
      ++k;
    }
    use(materialOf(origins ? M.property(o.face, f) : -1), t);
  }
  for (const auto& pole : poles)
    for (const auto& pf : pole.fan) use(materialOf(pf.origin), pf.source_uv);
  return used;
}

}  // namespace slitmap
