// Texture baking into the slit atlas.
//
// Every texel is covered by S samples at fixed low-discrepancy offsets (the R2 sequence,
// Roberts 2018): deterministic jitter. Each sample inside a triangle of the atlas layout is
// evaluated on the surface at its barycentric point; colour (averaged in linear light) and
// scale are the mean of a texel's covered samples, position and normals are taken at its
// first covered sample (smooth or piecewise constant: once per texel halves the cost). Texels no triangle covers (slit gaps) are
// filled by dilation from covered neighbours, each side of a gap from its own side, so
// bilinear filtering and mip maps never reach a background colour. U wraps (REPEAT): a
// triangle that crosses the right edge continues at the left, so the first and last
// columns continue each other. Rows are split into bands, one per thread, each band
// processed in face order: the same image at any thread count.
//
// The evaluator is separate from the rasterizer: the target is any mesh with atlas UVs,
// and SurfaceEvaluator says what a point (face, barycentric) of the target looks like. For
// the mesh itself that is interpolation of its own attributes; a quad remesh or a limit
// surface that shares (u, v) with the original will evaluate through a domain lookup.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "slitmap/atlas/atlas_layout.h"
#include "slitmap/atlas/texture_set.h"
#include "slitmap/util/image.h"
#include "slitmap/util/mesh.h"

namespace slitmap {

// The bakes slitmap knows, in the order they are written.
const std::vector<std::string>& knownBakes();  // color normal normal_object position checker scale

// Throws InputError naming an unknown bake.
std::vector<std::string> parseBakeList(const std::string& list);

// What a surface point looks like. Values are linear; normals unit length.
struct SurfacePoint {
  Eigen::Vector3f color = Eigen::Vector3f(0.8f, 0.8f, 0.8f);
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  Eigen::Vector3f normal_smooth = Eigen::Vector3f::UnitZ();  // interpolated vertex normal
  Eigen::Vector3f normal_detail = Eigen::Vector3f::UnitZ();  // the normal to encode
  Eigen::Vector3f tangent = Eigen::Vector3f::UnitX();        // +U direction, orthogonal to normal_smooth
  Eigen::Vector3f bitangent = Eigen::Vector3f::UnitY();      // +V direction
  Eigen::Vector3f displacement = Eigen::Vector3f::Zero();    // the "displacement" bake (displacement_map.h)
};

// Which SurfacePoint fields a bake needs (an evaluator may skip the others).
enum SurfaceNeed : unsigned { kNeedColor = 1, kNeedPosition = 2, kNeedSmoothNormal = 4, kNeedFrame = 8, kNeedDisplacement = 16 };

class SurfaceEvaluator {
 public:
  virtual ~SurfaceEvaluator() = default;
  virtual void evaluate(int face, const Eigen::Vector3f& bary, unsigned needs, SurfacePoint& out) const = 0;
};

// Evaluates a mesh's own attributes: colour per face from its own material (the face's
// origin names it, texture_set.h): its image through the face's source UVs (the material's
// texture transform applied; REPEAT, or the face's UDIM tile clamped) at the level of detail
// of the face's footprint (one atlas sample in source texels: the source UVs' Jacobian over
// the atlas UVs, at `samples` samples per texel), times the material's factor; else the
// vertex colours (sRGB-encoded, decoded to linear) times the factor; else the factor; a
// constant grey for a mesh without materials or colours. Smooth area-weighted vertex normals;
// the face normal as the detail normal; the tangent frame from the atlas UV frame (per-vertex
// average of dP/dU and dP/dV, Gram-Schmidt against the smooth normal).
class MeshEvaluator : public SurfaceEvaluator {
 public:
  MeshEvaluator(const TriMesh& mesh, const AtlasLayout& layout, const TextureSet* textures, int samples_per_texel = 4);
  void evaluate(int face, const Eigen::Vector3f& bary, unsigned needs, SurfacePoint& out) const override;
  std::string colorSource() const { return color_source_; }
  const std::vector<Eigen::Vector3f>& vertexTangents() const { return tangent_; }
  const std::vector<Eigen::Vector3f>& vertexNormals() const { return normal_; }

 private:
  // Per face: its image (null: none) and the lookup's tile offset, wrap and level of detail.
  struct FaceTexture {
    const TextureImage* image = nullptr;
    Eigen::Vector2f offset = Eigen::Vector2f::Zero();
    bool clamp = false;
    bool material = false;  // the face has a material (its factor applies)
    float lod = 0;
  };
  std::string color_source_;
  std::vector<std::array<int, 3>> face_vertices_;
  std::vector<std::array<Eigen::Vector2f, 3>> face_uv_;  // source UVs, transformed
  std::vector<FaceTexture> face_texture_;
  std::vector<Eigen::Vector4f> face_factor_;              // empty: no materials
  int setFaceTexture(const TextureSet& textures, int origin, bool uv, const Eigen::Vector2d T[3], const AtlasLayout& layout,
                     int samples, int f);
  std::vector<Eigen::Vector3f> normal_, tangent_, bitangent_, face_normal_, position_, color_;
};

// The finest mip level MeshEvaluator samples each image at on this mesh and layout (the
// coarsest face footprint of the image's faces), from the images' sizes (width, height) alone:
// what a loader needs to decode. Images no face samples are absent.
PerImage<int> finestLevelsSampled(const TriMesh& mesh, const AtlasLayout& layout, const std::vector<Material>& materials,
                                  const std::vector<int>& face_material, const PerImage<std::pair<int, int>>& sizes,
                                  int samples_per_texel);

// Evaluates a target mesh that shares the slit domain with a source (a quad remesh, a limit
// surface): the target point's (u, v) is interpolated from its corners, located in the
// source's domain, and the source evaluated there. Transfer is a lookup in the domain.
class DomainLocator;
class DomainTransferEvaluator : public SurfaceEvaluator {
 public:
  // target_tau: per half-edge of the target, (u, v) as in SlitMap (v with the cut's jump).
  DomainTransferEvaluator(const TriMesh& target, const std::vector<Eigen::Vector2d>& target_tau,
                          const DomainLocator& source_locator, const SurfaceEvaluator& source);
  void evaluate(int face, const Eigen::Vector3f& bary, unsigned needs, SurfacePoint& out) const override;

 private:
  std::vector<std::array<Eigen::Vector2d, 3>> tau_;
  const DomainLocator& loc_;
  const SurfaceEvaluator& src_;
};

// Bakes a target surface (a quad remesh, a limit surface) from a source scan through the
// shared domain: the target's own smooth normal and tangent frame (its MeshEvaluator), the
// source's colour and its interpolated normal as the detail normal to encode in that frame.
class RetargetEvaluator : public SurfaceEvaluator {
 public:
  RetargetEvaluator(const MeshEvaluator& target_frame, const DomainTransferEvaluator& source)
      : frame_(target_frame), source_(source) {}
  void evaluate(int face, const Eigen::Vector3f& bary, unsigned needs, SurfacePoint& out) const override;

 private:
  const MeshEvaluator& frame_;
  const DomainTransferEvaluator& source_;
};

// bakes: names from knownBakes(), or "displacement" (3 float channels of
// SurfacePoint::displacement, once per texel; for derived surfaces, not a --bake choice).
struct BakeRequest {
  std::vector<std::string> bakes{"color"};
  int samples = 4;
  int threads = 2;
};

struct BakeOutput {
  // Linear float, row 0 = top (V = 1). normal and normal_object are stored encoded as
  // (n + 1) / 2 in [0, 1], ready to write; position in mesh units; scale in surface length
  // per texel.
  std::map<std::string, Image> images;
  double coverage = 0;                  // texels covered by the chart, before dilation
  long dilated_texels = 0;
  // Mean |first column - last column| of the first bake, and, for scale, the mean
  // |column 0 - column 1|: a seamless wrap makes the two alike.
  double seam_difference = 0, adjacent_column_difference = 0;
};

BakeOutput bakeAtlas(const TriMesh& mesh, const AtlasLayout& layout, const SurfaceEvaluator& eval,
                     const BakeRequest& request);

}  // namespace slitmap
