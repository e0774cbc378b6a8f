#include "slitmap/jobs/atlas_job.h"

#include <cmath>
#include <filesystem>
#include <future>
#include <limits>

#include "slitmap/util/error.h"
#include "slitmap/util/atomic_file.h"
#include "slitmap/image/image_io.h"
#include "slitmap/map/mapped_mesh_io.h"
#include "slitmap/util/memory_budget.h"
#include "slitmap/jobs/report.h"

namespace fs = std::filesystem;

namespace slitmap {

namespace {

std::string imageFile(const std::string& bake) {
  return bake == "position" || bake == "scale" ? bake + ".exr" : bake + ".png";
}

// The loop of `to` that holds the first vertex of loop k of `from` (the same position).
int sameLoop(const PreparedSurface& from, int k, const PreparedSurface& to) {
  const Eigen::Vector3d p = toEigen(from.clean.mesh.point(from.topology.loops[size_t(k)].vertices.front()));
  int best = 0;
  double bd = std::numeric_limits<double>::infinity();
  for (size_t l = 0; l < to.topology.loops.size(); ++l)
    for (auto v : to.topology.loops[l].vertices)
      if (const double d = (toEigen(to.clean.mesh.point(v)) - p).squaredNorm(); d < bd) bd = d, best = int(l);
  return best;
}

// --cuts N (after Gu, Gortler, Hoppe 2002, "Geometry images", section 3.2: grow the cut where
// the parameterization is worst, keep the cut while it helps): a limb that ends away from
// every hole (a closed finger, leg or ear) can only be laid out inside its attaching circle,
// squeezed; a seam along it lets the even layout open it. Each round cuts the shortest path
// from the vertex farthest from the boundary (earlier seams included) to the boundary, maps
// and lays out again, and keeps the seam if the efficiency rises by more than 1%; the first
// seam that does not ends the search. Measured on ogre (one leg and two arms closed): 0.427
// -> 0.466 -> 0.487 with seams at a foot and both hands.
void addSeams(const AtlasRequest& req, MapRequest& mreq, Progress& progress, AtlasResult& R) {
  R.efficiency_without_cuts = R.layout.stretch.efficiency;
  for (int k = 0; k < req.auto_cuts; ++k) {
    progress.begin("seams");
    SeamTrial trial;
    trial.from = farthestFromBoundary(R.map.surface.clean.mesh);
    MapRequest next = mreq;
    next.choose_loops = false;
    next.topology.cuts.push_back(trial.from);
    Progress quiet(true);
    MapResult map;
    AtlasLayout layout;
    try {
      prepareSurface(next.input, next.clean, next.topology, quiet, map.surface, next.read, next.source.get());
      // gamma_0 and gamma_1 stay the same holes (a seam lengthens a loop and can reorder them)
      next.map.outer = sameLoop(R.map.surface, R.map.map.outer, map.surface);
      next.map.inner = sameLoop(R.map.surface, R.map.map.inner, map.surface);
      mapSurface(next, quiet, map);
      layout = layoutAtlas(map.surface.clean.mesh, map.map, map.surface.topology, req.layout);
      trial.efficiency = layout.kind == LayoutKind::Even ? layout.stretch.efficiency : 0;
    } catch (const InputError&) {
      trial.efficiency = 0;  // the seam's loop order or map failed: not kept
    }
    trial.kept = trial.efficiency > 1.01 * R.layout.stretch.efficiency;
    R.seam_trials.push_back(trial);
    if (!trial.kept) break;
    mreq = next;
    R.map = std::move(map);
    R.layout = std::move(layout);
  }
}

// What the colour bake samples: --texture (or the Python module's array) for every face, or
// the images of the surface's own materials (each face its own), or only the materials'
// factors. checkSourceTextures (before the map) reads the images' headers only, so a missing
// one is an error before any work; loadSourceTextures (before the bake) decodes each down to
// the finest level the bake will sample (finestLevelsSampled on every part's asset).
}  // namespace

SourceTextures checkSourceTextures(const AtlasRequest& req, const std::vector<const PreparedSurface*>& surfaces) {
  SourceTextures T;
  const CleanMesh& C = surfaces.front()->clean;
  if (req.texture_image) {
    T.used = "array";
    T.set = std::make_shared<const TextureSet>(TextureSet::single(TextureImage::fromLinear(*req.texture_image)));
    return T;
  }
  if (!req.texture.empty()) {
    T.used = req.texture;
    T.set = std::make_shared<const TextureSet>(TextureSet::single(readTextureImage({req.texture, {}, ""}, req.map.input, req.texture_flip_v)));
    return T;
  }
  if (C.materials.empty()) return T;
  T.images.assign(C.materials.size(), {});
  for (const PreparedSurface* S : surfaces)
    if (S->clean.has_uv) {
      const auto part = imagesUsed(S->clean.mesh, S->topology.poles, C.materials, C.face_material);
      for (size_t m = 0; m < part.size(); ++m) T.images[m].insert(part[m].begin(), part[m].end());
    }
  T.sizes = textureSizes(C.materials, T.images, req.map.input);
  for (size_t m = 0; m < T.images.size(); ++m)
    if (!T.images[m].empty()) {
      const TextureRef& ref = C.materials[m].base_color;
      T.used += (T.used.empty() ? "" : ", ") + (ref.path.empty() ? std::string("embedded") : ref.path);
    }
  // Without images: the materials alone (their factors).
  if (std::all_of(T.images.begin(), T.images.end(), [](const std::set<int>& s) { return s.empty(); }))
    T.set = loadTextureSet(C.materials, C.face_material, T.images, req.map.input);
  return T;
}

void loadSourceTextures(const AtlasRequest& req, const CleanMesh& C,
                        const std::vector<std::pair<const TriMesh*, const AtlasLayout*>>& bakes, SourceTextures& T) {
  if (T.set || T.images.empty()) return;
  PerImage<int> finest(C.materials.size());
  for (const auto& [mesh, layout] : bakes) {
    const PerImage<int> f = finestLevelsSampled(*mesh, *layout, C.materials, C.face_material, T.sizes, req.bake.samples);
    for (size_t m = 0; m < f.size(); ++m)
      for (const auto& [tile, level] : f[m]) {
        auto [it, added] = finest[m].emplace(tile, level);
        if (!added) it->second = std::min(it->second, level);
      }
  }
  // An image some fan or derived surface samples but no baked face: kept whole.
  for (size_t m = 0; m < T.images.size(); ++m)
    for (int tile : T.images[m]) finest[m].emplace(tile, 0);
  T.set = loadTextureSet(C.materials, C.face_material, T.images, req.map.input, &finest);
}

namespace {

}  // namespace

// Map, layout (with the --outer auto revert and --cuts seams) and the asset of one prepared
// part (R.map.surface).
void layOutPart(const AtlasRequest& req, MapRequest& mreq, const AtlasOptions& layout, Progress& progress, AtlasResult& R) {
  mapSurface(mreq, progress, R.map);
  const TriMesh& M = R.map.surface.clean.mesh;
  progress.begin("layout");
  R.layout = layoutAtlas(M, R.map.map, R.map.surface.topology, layout);
  // --outer auto: a probe can mispredict; a chosen pair whose layout falls below the first
  // pair's probe is replaced by the first pair (the default), mapped and laid out again.
  const auto& trials = R.map.loop_choice.trials;
  if (!trials.empty() && (R.map.map.outer != trials[0].outer || R.map.map.inner != trials[0].inner) &&
      R.layout.stretch.efficiency < trials[0].efficiency) {
    MapRequest first = mreq;
    first.choose_loops = false;
    first.map.outer = trials[0].outer;
    first.map.inner = trials[0].inner;
    const LoopChoice choice = R.map.loop_choice;
    mapSurface(first, progress, R.map);
    R.map.loop_choice = choice;
    R.map.loop_choice_reverted = true;
    progress.begin("layout");
    R.layout = layoutAtlas(M, R.map.map, R.map.surface.topology, layout);
  }
  if (req.auto_cuts > 0 && layout.layout == LayoutKind::Even) addSeams(req, mreq, progress, R);
  // The user's asset: every input face back (the punctures' fans), in the input's order.
  R.asset = buildAssetMesh(R.map.surface.clean.mesh, R.layout, R.map.surface.topology.poles);  // with the seams kept
}

// An output folder, with or without a trailing slash, is made with its missing parents when
// the files are written (as mkdir -p would); here only what would make that fail is refused.
void checkAtlasOutput(const std::string& out_dir) {
  std::error_code ec;
  if (out_dir.empty()) throw InputError("atlas: -o OUT_DIR is required");
  fs::path p(out_dir);
  while (p.has_relative_path() && p.filename().empty()) p = p.parent_path();  // "out/scan/" -> "out/scan"
  if (fs::exists(p, ec) && !fs::is_directory(p, ec)) throw InputError(fileMessage(out_dir, "output exists and is not a folder"));
  fs::path up = fs::absolute(p).parent_path();
  while (!up.empty() && !fs::exists(up, ec) && up != up.parent_path()) up = up.parent_path();
  if (!fs::is_directory(up, ec)) throw InputError(fileMessage(out_dir, up.string() + " is not a folder"));
}

AtlasResult computeAtlas(const AtlasRequest& req, Progress& progress) {
  AtlasResult R;
  if (req.normal_depth != 8 && req.normal_depth != 16) throw InputError("--depth must be 8 or 16");
  if (req.bake.samples < 1 || req.bake.samples > 64) throw InputError("--samples must be between 1 and 64");
  if (req.layout.size < 16 || req.layout.size > 16384)
    throw InputError("--size " + std::to_string(req.layout.size) + " is out of range (16 to 16384)");

  const double texels = double(req.layout.size) * double(req.layout.size);
  checkMemory(req.map.input, "a " + std::to_string(req.layout.size) + " atlas",
              estimateAtlasImageBytes(texels, int(req.bake.bakes.size())));
  MapRequest mreq = req.map;
  mreq.domain = Domain::Parallel;
  mreq.probe_layout = req.layout.even;
  mreq.probe_layout.square = req.layout.square;
  mreq.probe_layout.power_of_two = req.layout.power_of_two;
  mreq.choose_loops = mreq.choose_loops && req.layout.layout == LayoutKind::Even;
  // Every part of the asset (PartRule), unless --component asks for one.
  std::vector<PartFailure> failed;
  std::vector<PreparedSurface> surfaces;
  if (mreq.clean.component < 0 && req.all_parts) {
    surfaces = prepareParts(mreq, req.parts, progress, failed);
  } else {
    surfaces.emplace_back();
    prepareSurface(mreq.input, mreq.clean, mreq.topology, progress, surfaces[0], mreq.read, mreq.source.get());
  }
  double faces = 0;
  for (const auto& S : surfaces) faces += double(S.clean.mesh.n_faces());
  checkMemory(req.map.input,
              std::string(req.layout.layout == LayoutKind::Even ? "the even layout" : "the atlas") + " of " +
                  std::to_string(long(faces)) + " faces at size " + std::to_string(req.layout.size),
              (req.layout.layout == LayoutKind::Even ? estimateEvenLayoutBytes(faces) : estimateMapBytes(faces)) +
                  estimateAtlasImageBytes(texels, int(req.bake.bakes.size())));

  // The source images are needed only by the colour bake (and its errors come before the map).
  const bool want_color = std::find(req.bake.bakes.begin(), req.bake.bakes.end(), "color") != req.bake.bakes.end();
  if ((!req.texture.empty() || req.texture_image) && !surfaces[0].clean.has_uv)
    throw InputError(fileMessage(req.map.input, "--texture given but the mesh has no UVs to sample it with"));
  SourceTextures textures;
  if (want_color) {
    progress.begin("texture");
    std::vector<const PreparedSurface*> all;
    for (const auto& S : surfaces) all.push_back(&S);
    textures = checkSourceTextures(req, all);
    R.texture_used = textures.used;
  }
  if (surfaces.size() > 1) {
    atlasOfParts(req, mreq, std::move(surfaces), std::move(failed), std::move(textures), progress, R);
    return R;
  }
  R.map.surface = std::move(surfaces[0]);
  R.part_failures = std::move(failed);
  layOutPart(req, mreq, req.layout, progress, R);
  if (want_color) {
    progress.begin("texture");
    loadSourceTextures(req, R.map.surface.clean, {{&R.asset.mesh, &R.asset.layout}}, textures);
    R.textures = textures.set;
  }
  progress.begin("bake");
  const TriMesh& Mb = R.asset.mesh;
  MeshEvaluator eval(Mb, R.asset.layout, R.textures.get(), req.bake.samples);
  R.color_source = eval.colorSource();
  R.bake = bakeAtlas(Mb, R.asset.layout, eval, req.bake);
  R.vertex_normals = eval.vertexNormals();
  R.vertex_tangents = eval.vertexTangents();
  return R;
}

AtlasResult runAtlas(const AtlasRequest& req, Progress& progress) {
  checkAtlasOutput(req.out_dir);
  AtlasResult R = computeAtlas(req, progress);
  writeAtlasFiles(req, R, progress);
  return R;
}

void writeAtlasFiles(const AtlasRequest& req, AtlasResult& R, Progress& progress) {
  std::error_code ec;
  const TriMesh& M = R.asset.mesh;
  const bool want_color = std::find(req.bake.bakes.begin(), req.bake.bakes.end(), "color") != req.bake.bakes.end();
  // Images, material and mesh are written concurrently (separate files; each atomically).
  progress.begin("write");
  fs::create_directories(req.out_dir, ec);
  if (ec) throw InputError(fileMessage(req.out_dir, "cannot create folder: " + ec.message()));
  std::vector<std::future<void>> jobs;
  for (const auto& name : req.bake.bakes) {
    const std::string path = (fs::path(req.out_dir) / imageFile(name)).string();
    const ImageEncoding enc = name == "color" || name == "checker" ? ImageEncoding::Png8Srgb
                              : name == "position" || name == "scale" ? ImageEncoding::ExrFloat
                              : req.normal_depth == 16 ? ImageEncoding::Png16Linear : ImageEncoding::Png8Linear;
    const Image* img = &R.bake.images.at(name);
    jobs.push_back(std::async(std::launch::async, [path, img, enc] { writeImage(path, *img, enc); }));
    R.files.push_back(path);
  }
  const std::string mtl = (fs::path(req.out_dir) / "atlas.mtl").string();
  writeAtomically(mtl, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(fileMessage(mtl, "cannot open for writing"));
    std::fprintf(f, "# slitmap %s atlas material\nnewmtl slitmap_atlas\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\n", SLITMAP_VERSION);
    if (want_color) std::fprintf(f, "map_Kd color.png\n");
    if (std::find(req.bake.bakes.begin(), req.bake.bakes.end(), "normal") != req.bake.bakes.end())
      std::fprintf(f, "# tangent-space normal map (glTF convention, +Y up, tangent along +U)\nnorm normal.png\n");
    std::fclose(f);
  });
  R.files.push_back(mtl);
  const std::string obj = (fs::path(req.out_dir) / "atlas.obj").string();
  writeMeshWithCornerUV(obj, M, R.asset.layout.uv, "slit atlas of " + req.map.input, "atlas.mtl", "slitmap_atlas");
  R.files.push_back(obj);
  for (auto& j : jobs) j.get();  // rethrows a failed write
  progress.end();
}

namespace {

// Which components are in the atlas: every part with its rectangle, the fragments the rule
// left out and the parts that could not be mapped, each with its faces and area share.
nlohmann::json partsReport(const AtlasResult& R) {
  const CleanReport& C = R.map.surface.clean.report;
  double area = 0;
  for (const auto& c : C.components) area += c.area;
  nlohmann::json mapped = nlohmann::json::array(), dropped = nlohmann::json::array();
  if (R.parts.empty()) {
    mapped.push_back({{"component", C.chosen_component}, {"faces", R.asset.mesh.n_faces()},
                      {"area_share", area > 0 ? C.components[size_t(C.chosen_component)].area / area : 1.0}});
  }
  for (const auto& p : R.parts)
    mapped.push_back({{"component", p.component}, {"faces", p.faces}, {"area_share", p.area_share},
                      {"rect", {{"x", p.rect.x}, {"y", p.rect.y}, {"w", p.rect.w}, {"h", p.rect.h}, {"pad_left", p.rect.pad}, {"pad_right", p.rect.pad_right}}},
                      {"efficiency", p.efficiency}, {"texel_density_median", p.texel_density}});
  long dropped_faces = 0;
  double dropped_area = 0;
  for (size_t k = 0; k < C.components.size(); ++k) {
    bool in = false;
    for (const auto& m : mapped) in = in || m["component"].get<int>() == int(k);
    if (in) continue;
    std::string why = "fragment (below --min-part)";
    for (const auto& f : R.part_failures)
      if (f.component == int(k)) why = f.reason;
    if (R.parts.empty() && R.part_failures.empty() && k != size_t(C.chosen_component) && C.chosen_component != 0)
      why = "not asked for (--component)";
    dropped.push_back({{"component", k}, {"faces", C.components[k].faces},
                       {"area_share", area > 0 ? C.components[k].area / area : 0.0}, {"why", why}});
    dropped_faces += C.components[k].faces;
    dropped_area += C.components[k].area;
  }
  return {{"mapped", mapped},
          {"dropped", dropped},
          {"dropped_faces", dropped_faces},
          {"dropped_area_share", area > 0 ? dropped_area / area : 0.0},
          {"texels_per_area", R.texels_per_area}};
}

}  // namespace

nlohmann::json atlasReport(const AtlasResult& R, const Progress& progress) {
  nlohmann::json j = mapReport(R.map, progress);
  const auto& L = R.asset.layout;  // as written
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  j["atlas"] = {{"layout", layoutKindName(L.kind)},
                {"width", L.width},
                {"height", L.height},
                {"slit_gap_px", L.slit_gap_px},
                {"slit_gap_px_min", L.slit_gap_px_min},
                {"l2_stretch", num(L.stretch.l2)},
                {"texture_efficiency", L.stretch.efficiency},
                {"chart_share", L.stretch.chart_share},
                {"anisotropy", L.stretch.anisotropy},
                {"flipped_uv", L.stretch.flipped},
                {"coverage", R.bake.coverage},
                {"dilated_texels", R.bake.dilated_texels},
                {"texel_density", {{"min", L.texel_density.min}, {"median", L.texel_density.median}, {"max", L.texel_density.max}}},
                {"seam_difference", R.bake.seam_difference},
                {"adjacent_column_difference", R.bake.adjacent_column_difference},
                {"color_source", R.color_source},
                {"texture", R.texture_used},
                {"files", R.files},
                {"faces", R.asset.mesh.n_faces()},
                {"vertices", R.asset.mesh.n_vertices()},
                {"restored_pole_faces", R.asset.restored_faces},
                {"merged_split_faces", R.asset.merged_faces},
                {"unsplit", {{"snapped", L.unsplit.snapped},
                             {"input_faces_flipped_by_the_snap", L.unsplit.flipped_before},
                             {"input_faces_flipped", L.unsplit.flipped_after},
                             {"reverted", L.unsplit.reverted}}}};
  if (!L.pole_bands.empty()) {
    nlohmann::json bands = nlohmann::json::array();
    for (const auto& b : L.pole_bands) bands.push_back({{"loop", b.loop}, {"v", b.v_pole}, {"texels", b.texels}});
    j["atlas"]["pole_bands"] = bands;
  }
  if (R.asset.unrestored_faces > 0) j["atlas"]["unrestored_pole_faces"] = R.asset.unrestored_faces;
  j["atlas"]["parts"] = partsReport(R);
  if (!L.fallback.empty()) j["atlas"]["layout_fallback"] = L.fallback;
  if (!R.seam_trials.empty()) {
    nlohmann::json trials = nlohmann::json::array();
    for (const auto& t : R.seam_trials)
      trials.push_back({{"from", {t.from.x(), t.from.y(), t.from.z()}}, {"efficiency", t.efficiency}, {"kept", t.kept}});
    j["atlas"]["seams"] = {{"by", "vertex farthest from the boundary, kept if the efficiency rises by > 1%"},
                           {"efficiency_without", R.efficiency_without_cuts},
                           {"trials", trials}};
  }
  if (L.kind == LayoutKind::Even || !L.fallback.empty())
    j["atlas"]["even"] = {{"flipped", L.even.flipped},
                          {"iterations", L.even.iterations},
                          {"newton_iterations", L.even.newton_iterations},
                          {"best_iteration", L.even.best_iteration},
                          {"energy", L.even.energy},
                          {"energy_start", num(L.even.energy_start)},
                          {"aspect", L.even.aspect},
                          {"start_faces_outside_barrier", L.even.barrier_excluded_start},
                          {"start_folds_untangled", L.even.start_folds_untangled},
                          {"start_slivers_untangled", L.even.start_slivers_untangled},
                          {"untangle_iterations", L.even.untangle_iterations},
                          {"solve_residual", L.even.solve_residual},
                          {"stopped_by_solver", L.even.stopped_by_solver},
                          {"coarse_faces", L.even.coarse_faces},
                          {"coarse_efficiency", L.even.coarse_efficiency},
                          {"relaxed_vertices", L.even.relaxed_vertices}};
  if ((L.kind == LayoutKind::Even || !L.fallback.empty()) && L.even.coarse_faces > 0) {
    const auto& T = L.even.coarse_timing;
    j["atlas"]["even"]["coarse_timing_s"] = {{"coarsen", T.coarsen}, {"coarse_layout", T.coarse_layout}, {"prolong", T.prolong},
                                            {"untangle", T.untangle}, {"relax", T.relax}};
  }
  return j;
}

}  // namespace slitmap
