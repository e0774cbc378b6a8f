#include "slitmap/atlas/bake.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <exception>
#include <thread>

#include "slitmap/map/domain_locator.h"
#include "slitmap/util/error.h"

namespace slitmap {

const std::vector<std::string>& knownBakes() {
  static const std::vector<std::string> names{"color", "normal", "normal_object", "position", "checker", "scale"};
  return names;
}

std::vector<std::string> parseBakeList(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string name;
  while (std::getline(ss, name, ',')) {
    if (name.empty()) continue;
    if (std::find(knownBakes().begin(), knownBakes().end(), name) == knownBakes().end())
      throw InputError("--bake: unknown bake '" + name + "' (known: color, normal, normal_object, position, checker, scale)");
    if (std::find(out.begin(), out.end(), name) == out.end()) out.push_back(name);
  }
  if (out.empty()) throw InputError("--bake: no bake named");
  return out;
}

namespace {

// The footprint of one atlas sample in source texels: the source UVs' Jacobian over the atlas
// UVs (one per triangle), scaled to texels on both sides, at `samples` jittered samples per
// atlas texel; log2 of its longer axis is the level of detail.
float levelOfDetail(const std::array<Eigen::Vector2f, 3>& src, const Eigen::Vector2d T[3], double atlas_w, double atlas_h,
                    double img_w, double img_h, int samples) {
  const Eigen::Vector2d a1 = (T[1] - T[0]).cwiseProduct(Eigen::Vector2d(atlas_w, atlas_h));
  const Eigen::Vector2d a2 = (T[2] - T[0]).cwiseProduct(Eigen::Vector2d(atlas_w, atlas_h));
  const double det = a1.x() * a2.y() - a1.y() * a2.x();
  if (!(std::abs(det) > 1e-12)) return 0;
  const Eigen::Vector2d s1 = (src[1] - src[0]).cast<double>().cwiseProduct(Eigen::Vector2d(img_w, img_h));
  const Eigen::Vector2d s2 = (src[2] - src[0]).cast<double>().cwiseProduct(Eigen::Vector2d(img_w, img_h));
  // d(source texels) / d(atlas texels) = [s1 s2] [a1 a2]^-1
  Eigen::Matrix2d A, S;
  A << a1, a2;
  S << s1, s2;
  const Eigen::Matrix2d J = S * A.inverse();
  const double len = std::max(J.col(0).norm(), J.col(1).norm()) / std::sqrt(double(std::max(1, samples)));
  return len > 1 ? float(std::log2(len)) : 0.f;
}

}  // namespace

PerImage<int> finestLevelsSampled(const TriMesh& M, const AtlasLayout& layout, const std::vector<Material>& materials,
                                  const std::vector<int>& face_material, const PerImage<std::pair<int, int>>& sizes, int samples) {
  PerImage<int> finest(materials.size());
  if (!M.has_halfedge_texcoords2D()) return finest;
  OriginProperties origins;
  const bool has_origins = findOrigins(M, origins);
  TextureSet lookup;  // only for the material and tile of a face
  lookup.materials = materials;
  lookup.face_material = face_material;
  for (auto f : M.faces()) {
    const int m = lookup.materialOf(has_origins ? M.property(origins.face, f) : -1);
    if (m < 0 || size_t(m) >= sizes.size() || sizes[size_t(m)].empty()) continue;
    std::array<Eigen::Vector2f, 3> st;
    Eigen::Vector2d T[3];
    int k = 0;
    for (auto h : M.fh_range(f)) {
      const auto& t = M.texcoord2D(h);
      st[size_t(k)] = materials[size_t(m)].transform.leftCols<2>() * Eigen::Vector2f(t[0], t[1]) + materials[size_t(m)].transform.col(2);
      T[k++] = layout.uv[size_t(h.idx())];
    }
    int tile = 0;
    if (materials[size_t(m)].udim) tile = udimTileOf((st[0] + st[1] + st[2]) / 3.f);
    const auto it = sizes[size_t(m)].find(tile);
    if (it == sizes[size_t(m)].end()) continue;
    const int level = int(std::floor(levelOfDetail(st, T, layout.width, layout.height, it->second.first, it->second.second, samples)));
    auto [at, added] = finest[size_t(m)].emplace(tile, level);
    if (!added) at->second = std::min(at->second, level);
  }
  return finest;
}

MeshEvaluator::MeshEvaluator(const TriMesh& M, const AtlasLayout& layout, const TextureSet* textures, int samples) {
  const bool uv = M.has_halfedge_texcoords2D();
  const bool vc = M.has_vertex_colors();
  OriginProperties origins;
  const bool has_origins = findOrigins(M, origins);
  const size_t nv = M.n_vertices();
  normal_.assign(nv, Eigen::Vector3f::Zero());
  tangent_.assign(nv, Eigen::Vector3f::Zero());
  bitangent_.assign(nv, Eigen::Vector3f::Zero());
  position_.resize(nv);
  for (auto v : M.vertices()) {
    const auto& p = M.point(v);
    position_[size_t(v.idx())] = Eigen::Vector3f(float(p[0]), float(p[1]), float(p[2]));
  }
  if (vc) {
    color_.resize(nv);
    for (auto v : M.vertices()) {
      const auto& c = M.color(v);
      color_[size_t(v.idx())] = Eigen::Vector3f(srgbToLinear(c[0]), srgbToLinear(c[1]), srgbToLinear(c[2]));
    }
  }
  face_vertices_.resize(M.n_faces());
  face_normal_.resize(M.n_faces());
  const bool materials = textures && !textures->materials.empty();
  if (uv) face_uv_.resize(M.n_faces());
  if (materials) face_texture_.resize(M.n_faces()), face_factor_.resize(M.n_faces(), Eigen::Vector4f::Ones());
  long textured = 0;
  for (auto f : M.faces()) {
    int k = 0;
    Eigen::Vector3d P[3];
    Eigen::Vector2d T[3];
    for (auto h : M.fh_range(f)) {
      const int v = M.to_vertex_handle(h).idx();
      face_vertices_[size_t(f.idx())][size_t(k)] = v;
      P[k] = toEigen(M.point(VertexHandle(v)));
      T[k] = layout.uv[size_t(h.idx())];
      if (uv) {
        const auto& t = M.texcoord2D(h);
        face_uv_[size_t(f.idx())][size_t(k)] = Eigen::Vector2f(t[0], t[1]);
      }
      ++k;
    }
    if (materials)
      textured += setFaceTexture(*textures, has_origins ? M.property(origins.face, f) : -1, uv, T, layout, samples, f.idx());
    const Eigen::Vector3d e1 = P[1] - P[0], e2 = P[2] - P[0];
    const Eigen::Vector3d n = e1.cross(e2);  // |n| = 2 area: area weighting for free
    face_normal_[size_t(f.idx())] = n.normalized().cast<float>();
    // dP/dU, dP/dV from the atlas UVs: [e1 e2] = [dPdU dPdV] [t1 t2].
    const Eigen::Vector2d t1 = T[1] - T[0], t2 = T[2] - T[0];
    const double det = t1.x() * t2.y() - t1.y() * t2.x();
    Eigen::Vector3d dU = Eigen::Vector3d::Zero(), dV = Eigen::Vector3d::Zero();
    if (std::abs(det) > 0) {
      dU = (e1 * t2.y() - e2 * t1.y()) / det;
      dV = (e2 * t1.x() - e1 * t2.x()) / det;
    }
    const double area = 0.5 * n.norm();
    for (int c = 0; c < 3; ++c) {
      const size_t v = size_t(face_vertices_[size_t(f.idx())][size_t(c)]);
      normal_[v] += n.cast<float>();
      tangent_[v] += (area * dU.normalized()).cast<float>();
      bitangent_[v] += (area * dV.normalized()).cast<float>();
    }
  }
  color_source_ = textured > 0 ? (textured == long(M.n_faces()) ? "texture" : "texture and materials")
                  : vc         ? "vertex_colors"
                  : materials  ? "materials"
                               : "constant";
  for (size_t v = 0; v < nv; ++v) {
    Eigen::Vector3f n = normal_[v].normalized();
    if (!n.allFinite()) n = Eigen::Vector3f::UnitZ();
    Eigen::Vector3f t = tangent_[v] - n * n.dot(tangent_[v]);
    if (t.norm() < 1e-12f) t = n.unitOrthogonal();
    t.normalize();
    normal_[v] = n;
    tangent_[v] = t;
    // Bitangent: n x t, signed to agree with dP/dV (the UV frame keeps the mesh's winding,
    // so this is +1 except on flipped faces).
    Eigen::Vector3f b = n.cross(t);
    if (b.dot(bitangent_[v]) < 0) b = -b;
    bitangent_[v] = b;
  }
}

// The face's material, its image and the lookup (transformed source UVs less the tile's
// offset, wrap, level of detail); 1 if the face samples an image.
int MeshEvaluator::setFaceTexture(const TextureSet& textures, int origin, bool uv, const Eigen::Vector2d T[3],
                                  const AtlasLayout& layout, int samples, int f) {
  const int m = textures.materialOf(origin);
  FaceTexture& ft = face_texture_[size_t(f)];
  if (m < 0) return 0;
  ft.material = true;
  const Material& mat = textures.materials[size_t(m)];
  face_factor_[size_t(f)] = mat.factor;
  if (!uv) return 0;
  auto& st = face_uv_[size_t(f)];
  for (auto& c : st) c = mat.transform.leftCols<2>() * c + mat.transform.col(2);
  ft.image = textures.imageFor(m, (st[0] + st[1] + st[2]) / 3.f, ft.offset, ft.clamp);
  if (!ft.image) return 0;
  for (auto& c : st) c -= ft.offset;
  ft.lod = levelOfDetail(st, T, layout.width, layout.height, ft.image->width(), ft.image->height(), samples);
  return 1;
}

void MeshEvaluator::evaluate(int face, const Eigen::Vector3f& w, unsigned needs, SurfacePoint& out) const {
  const auto& fv = face_vertices_[size_t(face)];
  auto lerp = [&](const std::vector<Eigen::Vector3f>& a) {
    return Eigen::Vector3f(w[0] * a[size_t(fv[0])] + w[1] * a[size_t(fv[1])] + w[2] * a[size_t(fv[2])]);
  };
  if (needs & kNeedPosition) out.position = lerp(position_);
  if (needs & (kNeedSmoothNormal | kNeedFrame)) out.normal_smooth = lerp(normal_).normalized();
  if (needs & kNeedFrame) {
    out.tangent = lerp(tangent_);
    out.tangent = (out.tangent - out.normal_smooth * out.normal_smooth.dot(out.tangent)).normalized();
    out.bitangent = lerp(bitangent_);
    out.bitangent = (out.bitangent - out.normal_smooth * out.normal_smooth.dot(out.bitangent) -
                     out.tangent * out.tangent.dot(out.bitangent)).normalized();
    out.normal_detail = face_normal_[size_t(face)];
  }
  if (!(needs & kNeedColor)) return;
  const FaceTexture* ft = face_texture_.empty() ? nullptr : &face_texture_[size_t(face)];
  if (ft && ft->image) {
    const auto& t = face_uv_[size_t(face)];
    const Eigen::Vector2f st = w[0] * t[0] + w[1] * t[1] + w[2] * t[2];
    float c[3];
    const Wrap wrap = ft->clamp ? Wrap::Clamp : Wrap::Repeat;
    ft->image->sample(st.x(), st.y(), ft->lod, wrap, wrap, c);
    out.color = Eigen::Vector3f(c[0], c[1], c[2]);
  } else if (!color_.empty()) {
    out.color = lerp(color_);
  } else if (ft && ft->material) {
    out.color = Eigen::Vector3f::Ones();
  }
  if (ft && ft->material) out.color = out.color.cwiseProduct(face_factor_[size_t(face)].head<3>());
}

DomainTransferEvaluator::DomainTransferEvaluator(const TriMesh& T, const std::vector<Eigen::Vector2d>& tau,
                                                 const DomainLocator& loc, const SurfaceEvaluator& src)
    : loc_(loc), src_(src) {
  tau_.resize(T.n_faces());
  for (auto f : T.faces()) {
    int k = 0;
    for (auto h : T.fh_range(f)) tau_[size_t(f.idx())][size_t(k++)] = tau[size_t(h.idx())];
  }
}

void DomainTransferEvaluator::evaluate(int face, const Eigen::Vector3f& w, unsigned needs, SurfacePoint& out) const {
  const auto& t = tau_[size_t(face)];
  const Eigen::Vector2d p = double(w[0]) * t[0] + double(w[1]) * t[1] + double(w[2]) * t[2];
  const DomainHit hit = loc_.locate(p.x(), p.y());
  if (hit.face < 0) return;
  src_.evaluate(hit.face, hit.bary.cast<float>(), needs, out);
}

void RetargetEvaluator::evaluate(int face, const Eigen::Vector3f& w, unsigned needs, SurfacePoint& out) const {
  frame_.evaluate(face, w, needs & ~unsigned(kNeedColor), out);
  if (needs & (kNeedColor | kNeedFrame)) {
    SurfacePoint s;
    source_.evaluate(face, w, (needs & kNeedColor) | kNeedSmoothNormal, s);
    out.color = s.color;
    if (needs & kNeedFrame) out.normal_detail = s.normal_smooth;
  }
}

namespace {

int channelsOf(const std::string& bake) { return bake == "scale" ? 1 : 3; }

}  // namespace

namespace {

// The steps of bakeAtlas, in order.

enum class Kind { Color, Normal, NormalObject, Position, Checker, Scale, Displacement };
// Colour (and the scale) average over the samples; position and normals are smooth or
// piecewise constant and are taken once per texel, at its first covered sample: this
// halves the cost of a colour + normal bake.
bool perSample(Kind k) { return k == Kind::Color || k == Kind::Scale; }

// The sample positions inside a texel: its centre for one sample, else the R2 sequence
// (Roberts 2018), deterministic.
std::vector<Eigen::Vector2f> sampleOffsets(int samples) {
  std::vector<Eigen::Vector2f> offsets(static_cast<size_t>(samples));
  for (int s = 0; s < samples; ++s) {
    if (samples == 1) { offsets[0] = Eigen::Vector2f(0.5f, 0.5f); break; }
    const double a1 = 0.7548776662466927, a2 = 0.5698402909980532;  // R2 sequence
    offsets[size_t(s)] = Eigen::Vector2f(float(std::fmod(0.5 + a1 * (s + 1), 1.0)), float(std::fmod(0.5 + a2 * (s + 1), 1.0)));
  }
  return offsets;
}

// A face in texel space (y down) with its signed area and rows.
struct FaceRaster { Eigen::Vector2d p[3]; double area; int y0, y1; };

// Every face in texel space, and its scale (surface length per texel: the conformal factor).
std::vector<FaceRaster> rasterFaces(const TriMesh& M, const AtlasLayout& L, std::vector<float>& face_scale) {
  const int W = L.width, H = L.height;
  std::vector<FaceRaster> faces(M.n_faces());
  face_scale.assign(M.n_faces(), 0.f);
  for (auto f : M.faces()) {
    FaceRaster& r = faces[size_t(f.idx())];
    int k = 0;
    Eigen::Vector3d P[3];
    for (auto h : M.fh_range(f)) {
      const Eigen::Vector2d& t = L.uv[size_t(h.idx())];
      r.p[k] = Eigen::Vector2d(t.x() * W, (1.0 - t.y()) * H);
      P[k] = toEigen(M.point(M.to_vertex_handle(h)));
      ++k;
    }
    r.area = (r.p[1] - r.p[0]).x() * (r.p[2] - r.p[0]).y() - (r.p[1] - r.p[0]).y() * (r.p[2] - r.p[0]).x();
    const double ymin = std::min({r.p[0].y(), r.p[1].y(), r.p[2].y()}), ymax = std::max({r.p[0].y(), r.p[1].y(), r.p[2].y()});
    r.y0 = std::max(0, int(std::floor(ymin)));
    r.y1 = std::min(H - 1, int(std::ceil(ymax)));
    const double a3 = 0.5 * (P[1] - P[0]).cross(P[2] - P[0]).norm();
    face_scale[size_t(f.idx())] = std::abs(r.area) > 0 ? float(std::sqrt(a3 / (0.5 * std::abs(r.area)))) : 0.f;
  }
  return faces;
}

// The rasterizer of one band of rows: every sample inside a face is evaluated on the surface
// and accumulated per bake; count holds the samples per texel.
struct BandRasterizer {
  const std::vector<FaceRaster>& faces;
  const std::vector<float>& face_scale;
  const std::vector<Eigen::Vector2f>& offsets;
  const std::vector<Kind>& kinds;
  const SurfaceEvaluator& eval;
  unsigned sample_needs, texel_needs;
  int W;
  std::vector<Image>& acc;
  std::vector<uint16_t>& count;

  void operator()(int row0, int row1) const {
    SurfacePoint sp;
    for (int f = 0; f < int(faces.size()); ++f) {
      const FaceRaster& r = faces[size_t(f)];
      if (r.area == 0 || r.y1 < row0 || r.y0 >= row1) continue;
      const double xmin = std::min({r.p[0].x(), r.p[1].x(), r.p[2].x()}), xmax = std::max({r.p[0].x(), r.p[1].x(), r.p[2].x()});
      const int x0 = int(std::floor(xmin)), x1 = int(std::ceil(xmax));
      const int y0 = std::max(row0, r.y0), y1 = std::min(row1 - 1, r.y1);
      const double inv = 1.0 / r.area;
      for (int y = y0; y <= y1; ++y)
        for (int x = x0; x <= x1; ++x) {
          const int xw = ((x % W) + W) % W;
          const size_t texel = size_t(y) * size_t(W) + size_t(xw);
          for (const auto& o : offsets) {
            const Eigen::Vector2d q(x + o.x(), y + o.y());
            // Barycentrics from edge functions, normalized by the signed area.
            const double w0 = ((r.p[1] - q).x() * (r.p[2] - q).y() - (r.p[1] - q).y() * (r.p[2] - q).x()) * inv;
            const double w1 = ((r.p[2] - q).x() * (r.p[0] - q).y() - (r.p[2] - q).y() * (r.p[0] - q).x()) * inv;
            const double w2 = 1.0 - w0 - w1;
            if (w0 < 0 || w1 < 0 || w2 < 0) continue;
            const Eigen::Vector3f w{static_cast<float>(w0), static_cast<float>(w1), static_cast<float>(w2)};
            const bool first = count[texel] == 0;
            const unsigned now = sample_needs | (first ? texel_needs : 0u);
            if (now) eval.evaluate(f, w, now, sp);
            for (size_t b = 0; b < kinds.size(); ++b) {
              if (!first && !perSample(kinds[b])) continue;
              float* a = acc[b].at(xw, y);
              switch (kinds[b]) {
                case Kind::Color: a[0] += sp.color.x(); a[1] += sp.color.y(); a[2] += sp.color.z(); break;
                case Kind::Position: a[0] = sp.position.x(); a[1] = sp.position.y(); a[2] = sp.position.z(); break;
                case Kind::NormalObject: a[0] = sp.normal_smooth.x(); a[1] = sp.normal_smooth.y(); a[2] = sp.normal_smooth.z(); break;
                case Kind::Normal:
                  // glTF convention: +X along the tangent (+U), +Y along the bitangent (+V, green up).
                  a[0] = sp.normal_detail.dot(sp.tangent);
                  a[1] = sp.normal_detail.dot(sp.bitangent);
                  a[2] = sp.normal_detail.dot(sp.normal_smooth);
                  break;
                case Kind::Scale: a[0] += face_scale[size_t(f)]; break;
                case Kind::Displacement: a[0] = sp.displacement.x(); a[1] = sp.displacement.y(); a[2] = sp.displacement.z(); break;
                case Kind::Checker: break;  // a pattern of the image, set below
              }
            }
            if (count[texel] < 65535) ++count[texel];
          }
        }
    }
  }
};

// Averages the per-sample bakes of covered texels; returns the covered count and marks them.
long normalizeCovered(const std::vector<uint16_t>& count, const std::vector<Kind>& kinds, std::vector<Image>& acc,
                      std::vector<char>& have) {
  long covered = 0;
  for (size_t i = 0; i < count.size(); ++i)
    if (count[i] > 0) {
      have[i] = 1;
      ++covered;
      for (size_t b = 0; b < acc.size(); ++b) {
        if (!perSample(kinds[b])) continue;
        Image& img = acc[b];
        for (int c = 0; c < img.channels; ++c) img.pixels[i * size_t(img.channels) + size_t(c)] /= float(count[i]);
      }
    }
  return covered;
}

// Dilates every image into the uncovered texels, one ring per pass (U wraps, V clamps);
// returns the texels filled.
long dilate(int W, int H, std::vector<char>& have, std::vector<Image>& acc) {
  long dilated = 0;
  std::vector<size_t> frontier;
  for (size_t i = 0; i < have.size(); ++i)
    if (!have[i]) frontier.push_back(i);
  // Calls fn(j) for every covered 8-neighbour j of texel i (U wraps, V clamps).
  auto coveredNeighbours = [&](size_t i, auto&& fn) {
    const int x = int(i % size_t(W)), y = int(i / size_t(W));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int yy = y + dy;
        if ((dx == 0 && dy == 0) || yy < 0 || yy >= H) continue;
        const size_t j = size_t(yy) * size_t(W) + size_t(((x + dx) % W + W) % W);
        if (have[j]) fn(j);
      }
  };
  for (int pass = 0; pass < 4096 && !frontier.empty(); ++pass) {
    std::vector<size_t> filled, rest;
    for (size_t i : frontier) {
      int n = 0;
      coveredNeighbours(i, [&](size_t) { ++n; });
      (n == 0 ? rest : filled).push_back(i);
    }
    if (filled.empty()) break;
    for (size_t i : filled)
      for (auto& img : acc) {
        float* dst = &img.pixels[i * size_t(img.channels)];
        int n = 0;
        for (int c = 0; c < img.channels; ++c) dst[c] = 0;
        coveredNeighbours(i, [&](size_t j) {
          for (int c = 0; c < img.channels; ++c) dst[c] += img.pixels[j * size_t(img.channels) + size_t(c)];
          ++n;
        });
        for (int c = 0; c < img.channels; ++c) dst[c] /= float(n);
      }
    for (size_t i : filled) have[i] = 1;
    dilated += long(filled.size());
    frontier.swap(rest);
  }
  return dilated;
}

// The checker is a pattern of the image itself: square cells of about 1/32 of the longer
// side, 10% and 90% grey as displayed (stored linear).
void paintChecker(Image& img, int W, int H) {
  const float dark = srgbToLinear(0.1f), light = srgbToLinear(0.9f);
  const int cell = std::max(1, std::max(W, H) / 32);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const float v = ((x / cell + y / cell) % 2) ? light : dark;
      float* p = img.at(x, y);
      p[0] = p[1] = p[2] = v;
    }
}

// Seam: compare the first and last columns with the first and second.
void measureSeam(const std::vector<Image>& acc, int W, int H, BakeOutput& out) {
  if (acc.empty() || W <= 2) return;
  const Image& img = acc[0];
  double seam = 0, adj = 0;
  for (int y = 0; y < H; ++y)
    for (int c = 0; c < img.channels; ++c) {
      seam += std::abs(img.at(0, y)[c] - img.at(W - 1, y)[c]);
      adj += std::abs(img.at(0, y)[c] - img.at(1, y)[c]);
    }
  out.seam_difference = seam / (H * img.channels);
  out.adjacent_column_difference = adj / (H * img.channels);
}

}  // namespace

BakeOutput bakeAtlas(const TriMesh& M, const AtlasLayout& L, const SurfaceEvaluator& eval, const BakeRequest& req) {
  if (req.samples < 1 || req.samples > 64) throw InputError("--samples must be between 1 and 64");
  const int W = L.width, H = L.height;
  BakeOutput out;
  // Accumulators: one float image per bake plus a per-texel sample count.
  std::vector<Image> acc;
  for (const auto& b : req.bakes) acc.emplace_back(W, H, channelsOf(b), 0.f);
  std::vector<uint16_t> count(size_t(W) * size_t(H), 0);
  const std::vector<Eigen::Vector2f> offsets = sampleOffsets(req.samples);
  std::vector<float> face_scale;
  const std::vector<FaceRaster> faces = rasterFaces(M, L, face_scale);
  std::vector<Kind> kinds;
  for (const auto& b : req.bakes)
    kinds.push_back(b == "color" ? Kind::Color : b == "normal" ? Kind::Normal : b == "normal_object" ? Kind::NormalObject
                    : b == "position" ? Kind::Position : b == "checker" ? Kind::Checker
                    : b == "displacement" ? Kind::Displacement : Kind::Scale);
  unsigned needs = 0;
  for (Kind k : kinds)
    needs |= k == Kind::Color ? kNeedColor : k == Kind::Position ? kNeedPosition : k == Kind::NormalObject ? kNeedSmoothNormal
           : k == Kind::Normal ? kNeedFrame : k == Kind::Displacement ? kNeedDisplacement : 0u;
  const unsigned sample_needs = needs & kNeedColor, texel_needs = needs & ~unsigned(kNeedColor);

  // Rasterize in bands of rows, one thread each (the images do not depend on the count).
  const BandRasterizer band{faces, face_scale, offsets, kinds, eval, sample_needs, texel_needs, W, acc, count};
  const int T = std::max(1, std::min(req.threads, H));
  // An evaluator that throws (a failed patch lookup) must not escape its thread, which would
  // end the process: the first error is rethrown here after every band has stopped.
  std::vector<std::thread> pool;
  std::vector<std::exception_ptr> errors(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t)
    pool.emplace_back([&, t] {
      try {
        band(H * t / T, H * (t + 1) / T);
      } catch (...) {
        errors[size_t(t)] = std::current_exception();
      }
    });
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  // Normalize covered texels; dilate into the rest (U wraps, V clamps).
  std::vector<char> have(count.size(), 0);
  out.coverage = double(normalizeCovered(count, kinds, acc, have)) / double(count.size());
  out.dilated_texels = dilate(W, H, have, acc);
  // Normal maps are stored encoded, n -> (n + 1) / 2, as they are written.
  for (size_t b = 0; b < req.bakes.size(); ++b)
    if (kinds[b] == Kind::Normal || kinds[b] == Kind::NormalObject)
      for (auto& v : acc[b].pixels) v = 0.5f * (v + 1.f);
  for (size_t b = 0; b < req.bakes.size(); ++b)
    if (kinds[b] == Kind::Checker) paintChecker(acc[b], W, H);
  measureSeam(acc, W, H, out);
  for (size_t b = 0; b < req.bakes.size(); ++b) out.images[req.bakes[b]] = std::move(acc[b]);
  return out;
}

}  // namespace slitmap
