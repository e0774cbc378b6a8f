#include "slitmap/jobs/export_job.h"

#include "slitmap/util/atomic_file.h"
#include "slitmap/util/error.h"
#include "slitmap/image/image_io.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/cage/cage.h"
#include "slitmap/displace/displacement_map.h"
#include "slitmap/map/domain_locator.h"
#include "slitmap/repair/mesh_clean.h"
#include "slitmap/quad/quad_io.h"
#include "slitmap/quad/quad_remesh.h"
#include <cmath>
#include <filesystem>

namespace slitmap {

GltfStats writeAtlasGltf(const std::string& path, const AtlasResult& R, int normal_depth) {
  GltfInput in;
  in.mesh = &R.asset.mesh;
  in.uv = &R.asset.layout.uv;
  in.normals = &R.vertex_normals;
  in.tangents = &R.vertex_tangents;
  if (auto it = R.bake.images.find("color"); it != R.bake.images.end()) in.color_png = encodePng(it->second, ImageEncoding::Png8Srgb);
  if (auto it = R.bake.images.find("normal"); it != R.bake.images.end())
    in.normal_png = encodePng(it->second, normal_depth == 16 ? ImageEncoding::Png16Linear : ImageEncoding::Png8Linear);
  return writeGltf(path, in);
}

namespace {

// The cage's displacement map in the atlas layout L and the displaced limit points at
// `level` (limitTessellation's order), measured against the scan; with out_dir the map is
// written as displacement.exr.
std::vector<Eigen::Vector3d> displacedLimitPoints(const TriMesh& M, const SlitMap& S, const std::vector<BoundaryLoop>& loops,
                                                  const DomainLocator& loc, const AtlasLayout& L, const Cage& cage, int level,
                                                  const DisplacementOptions& opt, DerivedSurfaceStats& st,
                                                  const std::string& out_dir, std::vector<std::array<Eigen::Vector2d, 4>>& cage_uv) {
  const LimitSurface limit(cage.quads, cage.points);
  AtlasLayout gapped;
  if (L.slit_gap_px == 0 && opt.slit_gap_px > 0) {  // export's exact layout: bake the map with a gap
    gapped = L;
    applySlitGap(M, S, loops, opt.slit_gap_px, gapped);
  }
  const DisplacementContext ctx{M, S, loc, gapped.uv.empty() ? L : gapped, cage.quads, limit};
  const DisplacementMap map = bakeDisplacement(ctx, opt);
  st.displaced = true;
  st.mode = opt.mode;
  std::vector<Eigen::Vector3d> points = displacedPoints(ctx, map, level);
  st.displaced_error = reconstructionError(weldDisplaced(ctx, points, level), M, opt.threads);
  DisplacementMap zero = map;
  std::fill(zero.image.pixels.begin(), zero.image.pixels.end(), 0.f);
  st.limit_error = reconstructionError(displacedLimit(ctx, zero, level), M, opt.threads);
  cage_uv = cageCornerUVs(ctx);
  if (!out_dir.empty()) writeImage((std::filesystem::path(out_dir) / "displacement.exr").string(), map.image, ImageEncoding::ExrFloat);
  return points;
}

}  // namespace

DerivedSurfaceStats exportDerivedSurface(const std::string& kind, const AtlasResult& A, const AtlasRequest& req, long quads,
                                         int level, const std::string& output, Progress& progress,
                                         const std::string& also_write_dir, const DisplacementOptions* displace) {
  if (displace && kind != "limit") throw InputError("export: --displaced needs --surface limit");
  const TriMesh& M = A.map.surface.clean.mesh;
  const SlitMap& S = A.map.map;
  DerivedSurfaceStats st;
  progress.begin(kind == "quad" ? "quad" : "cage");
  DomainLocator loc(M, S);
  QuadOptions qo;
  qo.quads = quads;
  qo.poles = A.map.surface.topology.poles;
  QuadMesh q;
  Cage cage;
  if (kind == "quad") {
    q = quadRemeshFewestFlips(M, S, loc, qo, kAutoQuadGradings).quads;
  } else {
    cage = buildCageChoosingGrading(M, S, loc, qo, kDefaultCageGradings, CageOptions{});
    q = cage.quads;
  }
  st.quads = long(q.quads.size());
  // The derived surface as a triangle soup whose corner UVs are its conformal atlas
  // coordinates (U, V) = (v / 2 pi, u / log rho), from which its slit coordinates are read
  // back after cleaning; with the even layout its atlas UVs are that layout's map at those
  // coordinates (no slit gap in either).
  SourceMesh soup;
  soup.path = kind + " surface";
  auto uvOf = [&](const Eigen::Vector2d& tau) { return Eigen::Vector2f(float(tau.y() / (2 * M_PI)), float(tau.x() / S.log_rho)); };
  if (kind == "quad") {
    if (!also_write_dir.empty()) writeQuadObj((std::filesystem::path(also_write_dir) / "quad.obj").string(), q, S.log_rho);
    soup.positions = q.points;
    for (size_t fi = 0; fi < q.quads.size(); ++fi) {
      const auto& f = q.quads[fi];
      const std::array<Eigen::Vector2d, 4> t = quadCornerTau(q, fi);
      soup.triangles.push_back({f[0], f[1], f[2]});
      soup.corner_uv.push_back({uvOf(t[0]), uvOf(t[1]), uvOf(t[2])});
      soup.triangles.push_back({f[0], f[2], f[3]});
      soup.corner_uv.push_back({uvOf(t[0]), uvOf(t[2]), uvOf(t[3])});
    }
  } else {
    st.control_points = long(cage.points.size());
    st.fitted_rms = cage.fitted.rms;
    st.unfitted_rms = cage.unfitted.rms;
    progress.begin("limit");
    Tessellation T = limitTessellation(cage.quads, cage.points, level);
    std::vector<std::array<Eigen::Vector2d, 4>> cage_uv;
    if (displace) {
      progress.begin("displacement");
      T.points = displacedLimitPoints(M, S, A.map.surface.topology.loops, loc, A.layout, cage, level, *displace, st,
                                      also_write_dir, cage_uv);
    }
    if (!also_write_dir.empty()) {
      writeCageObj((std::filesystem::path(also_write_dir) / "cage.obj").string(), cage.quads, cage.points,
                   displace ? &cage_uv : nullptr);
      writeLimitObj((std::filesystem::path(also_write_dir) / "limit.obj").string(), cage.quads, cage.points, level, S.log_rho);
    }
    soup.positions = T.points;
    for (const auto& t : T.triangles) {
      soup.triangles.push_back(t);
      soup.corner_uv.push_back({uvOf(T.tau[size_t(t[0])]), uvOf(T.tau[size_t(t[1])]), uvOf(T.tau[size_t(t[2])])});
    }
  }
  soup.polygons_read = long(soup.triangles.size());
  CleanOptions co;
  // Limit patches share edges up to the rounding of float stencil weights (~1e-7 of the
  // coordinates); distinct tessellation points are far further apart.
  co.weld_eps = 1e-6 * boundingBoxDiagonal(soup.positions);
  CleanMesh target;
  cleanMesh(soup, co, target);
  progress.begin(kind + "_bake");
  AtlasLayout L;
  L.width = A.layout.width;
  L.height = A.layout.height;
  L.uv.assign(target.mesh.n_halfedges(), Eigen::Vector2d::Zero());
  std::vector<Eigen::Vector2d> tau(target.mesh.n_halfedges(), Eigen::Vector2d::Zero());
  for (auto h : target.mesh.halfedges()) {
    if (target.mesh.is_boundary(h)) continue;
    const auto& t = target.mesh.texcoord2D(h);
    L.uv[size_t(h.idx())] = Eigen::Vector2d(t[0], t[1]);
    tau[size_t(h.idx())] = Eigen::Vector2d(double(t[1]) * S.log_rho, double(t[0]) * 2 * M_PI);
  }
  if (A.layout.kind == LayoutKind::Even) {
    // The even layout is a piecewise-linear map of the slit domain: evaluate it at each
    // corner's slit coordinates, each triangle unwrapped across the period of U.
    for (auto f : target.mesh.faces()) {
      double u_first = 0;
      bool first = true;
      for (auto h : target.mesh.fh_range(f)) {
        const Eigen::Vector2d& t = tau[size_t(h.idx())];
        const DomainHit hit = loc.locate(t.x(), t.y());
        Eigen::Vector2d uv = layoutUV(M, A.layout, hit.face, hit.bary);
        if (first) u_first = uv.x(), first = false;
        else uv.x() -= std::round(uv.x() - u_first);
        L.uv[size_t(h.idx())] = uv;
      }
    }
  }
  // Source: the original scan, with its texture when it has one.
  MeshEvaluator source(M, A.layout, A.textures.get(), req.bake.samples);
  DomainTransferEvaluator transfer(target.mesh, tau, loc, source);
  MeshEvaluator frame(target.mesh, L, nullptr);
  RetargetEvaluator eval(frame, transfer);
  BakeRequest b;
  b.bakes = {"color", "normal"};
  b.samples = req.bake.samples;
  b.threads = req.bake.threads;
  const BakeOutput baked = bakeAtlas(target.mesh, L, eval, b);
  progress.begin("gltf");
  GltfInput in;
  in.mesh = &target.mesh;
  in.uv = &L.uv;
  in.normals = &frame.vertexNormals();
  in.tangents = &frame.vertexTangents();
  in.color_png = encodePng(baked.images.at("color"), ImageEncoding::Png8Srgb);
  in.normal_png = encodePng(baked.images.at("normal"), req.normal_depth == 16 ? ImageEncoding::Png16Linear : ImageEncoding::Png8Linear);
  in.name = "slitmap_" + kind;
  st.gltf = writeGltf(output, in);
  progress.end();
  return st;
}

ExportResult runExport(const ExportRequest& req, Progress& progress) {
  if (req.surface != "original" && req.surface != "quad" && req.surface != "limit")
    throw InputError("export: --surface must be original, quad or limit");
  if (req.quads <= 0) throw InputError("export: --quads must be positive");
  if (req.level < 0 || req.level > 6) throw InputError("export: --level must be between 0 and 6");
  if (req.displaced && req.surface != "limit") throw InputError("export: --displaced needs --surface limit");
  const std::string ext = fileExtension(req.output);
  if (req.output.empty()) throw InputError("export: -o MODEL.glb|MODEL.gltf is required");
  if (ext != "glb" && ext != "gltf") throw InputError(fileMessage(req.output, "output must be .glb or .gltf"));
  checkOutputPath(req.output);
  for (const auto& b : req.atlas.bake.bakes)
    if (b != "color" && b != "normal")
      throw InputError("export: --bake takes color and normal only (glTF has no slot for '" + b + "')");
  ExportResult R;
  if (req.surface == "original") {
    R.atlas = computeAtlas(req.atlas, progress);
    progress.begin("gltf");
    R.gltf = writeAtlasGltf(req.output, R.atlas, req.atlas.normal_depth);
    progress.end();
    return R;
  }
  AtlasRequest areq = req.atlas;
  areq.layout.slit_gap_px = 0;  // derived surfaces use the exact layout (no slit gap)
  R.atlas = computeAtlas(areq, progress);
  DisplacementOptions d;
  d.threads = req.atlas.bake.threads;
  d.mode = req.displacement_mode;
  d.slit_gap_px = req.atlas.layout.slit_gap_px;  // the map keeps the atlas's gap; the GLB's UVs the exact layout
  R.derived = exportDerivedSurface(req.surface, R.atlas, areq, req.quads, req.level, req.output, progress, "",
                                   req.displaced ? &d : nullptr);
  R.gltf = R.derived.gltf;
  return R;
}

nlohmann::json derivedDisplacementJson(const DerivedSurfaceStats& st) {
  auto err = [](const ReconstructionError& e) {
    return nlohmann::json{{"rms", e.rms}, {"hausdorff", e.hausdorff}, {"max_to_scan", e.max_to_scan},
                          {"max_from_scan", e.max_from_scan}, {"rms_from_scan", e.rms_from_scan}};
  };
  return {{"displaced", true}, {"displacement_mode", displacementModeName(st.mode)}, {"displaced_rms", st.displaced_error.rms},
          {"displaced_hausdorff", st.displaced_error.hausdorff}, {"displaced_error", err(st.displaced_error)},
          {"limit_only_error", err(st.limit_error)}};
}

nlohmann::json exportReport(const ExportResult& R, const Progress& progress) {
  nlohmann::json j = atlasReport(R.atlas, progress);
  j["gltf"] = {{"vertices", R.gltf.vertices}, {"triangles", R.gltf.triangles}, {"index_bits", R.gltf.index32 ? 32 : 16},
               {"bytes", R.gltf.bytes}};
  if (R.derived.displaced) j["limit"] = derivedDisplacementJson(R.derived);
  return j;
}

}  // namespace slitmap
