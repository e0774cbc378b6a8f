// A multi-part asset into one atlas (atlas_job.h, atlasOfParts): each part (a connected
// component the PartRule keeps) gets its own slit map, layout and asset; the charts are
// packed at one texel density (part_packing.h); each part is baked into its own periodic
// image at its rectangle's size and copied into the atlas with its wrap pads; the written
// asset is every part in one mesh with the packed UVs.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "slitmap/jobs/atlas_job.h"
#include "slitmap/util/error.h"

namespace slitmap {

namespace {

double meshArea(const TriMesh& M) {
  double a = 0;
  for (auto f : M.faces()) {
    auto h = M.halfedge_handle(f);
    const auto& p = M.point(M.from_vertex_handle(h));
    const auto& q = M.point(M.to_vertex_handle(h));
    const auto& r = M.point(M.to_vertex_handle(M.next_halfedge_handle(h)));
    a += 0.5 * ((q - p) % (r - p)).norm();
  }
  return a;
}

// The chart turned by s in U (the part's texels are periodic: the same texels) and each face
// moved by whole periods so its centroid lies in [0, 1); s is the one of 64 that leaves the
// least overhang (left + right) past the chart's edges. Returns the overhangs, as fractions
// of the width.
std::pair<double, double> rewrapFaces(const AssetMesh& A, AtlasLayout& L) {
  const TriMesh& M = A.mesh;
  std::vector<std::array<double, 3>> u;
  u.reserve(M.n_faces());
  for (auto f : M.faces()) {
    std::array<double, 3> t;
    int k = 0;
    for (auto h : M.fh_range(f)) t[size_t(k++)] = L.uv[size_t(h.idx())].x();
    u.push_back(t);
  }
  auto overhang = [&](double s) {
    double left = 0, right = 0;
    for (const auto& t : u) {
      const double w = -std::floor((t[0] + t[1] + t[2]) / 3 + s);
      for (double x : t) left = std::max(left, -(x + s + w)), right = std::max(right, x + s + w - 1);
    }
    return std::make_pair(left, right);
  };
  // Candidates: 64 even turns, and the wrap through a corner of each of the 32 widest faces
  // (a wrap through a vertex leaves every face at it whole on one side).
  std::vector<double> candidates;
  for (int k = 0; k < 64; ++k) candidates.push_back(k / 64.0);
  std::vector<size_t> widest(u.size());
  std::iota(widest.begin(), widest.end(), size_t(0));
  auto span = [&](size_t f) { return std::max({u[f][0], u[f][1], u[f][2]}) - std::min({u[f][0], u[f][1], u[f][2]}); };
  const size_t top = std::min<size_t>(32, widest.size());
  std::partial_sort(widest.begin(), widest.begin() + long(top), widest.end(), [&](size_t a, size_t b) { return span(a) > span(b); });
  for (size_t i = 0; i < top; ++i)
    for (double x : u[widest[i]]) candidates.push_back(-x - std::floor(-x));
  double best_s = 0;
  std::pair<double, double> best = overhang(0);
  for (double c : candidates) {
    const auto o = overhang(c);
    if (o.first + o.second < best.first + best.second) best = o, best_s = c;
  }
  // The move of a face: by its input face's first face's centroid (faces are in input order,
  // so the halves of a split input face, side by side, move together and stay one piece).
  double w = 0;
  int last_origin = -2;
  for (auto f : M.faces()) {
    HalfedgeHandle hs[3];
    int k = 0;
    for (auto h : M.fh_range(f)) hs[k++] = h;
    const int origin = A.face_map[size_t(f.idx())];
    if (origin < 0 || origin != last_origin) {
      const double c = (L.uv[size_t(hs[0].idx())].x() + L.uv[size_t(hs[1].idx())].x() + L.uv[size_t(hs[2].idx())].x()) / 3;
      w = best_s - std::floor(c + best_s);
    }
    last_origin = origin;
    for (auto h : hs) {
      L.uv[size_t(h.idx())].x() += w;
      L.uv_exact[size_t(h.idx())].x() += w;
      best.first = std::max(best.first, -L.uv[size_t(h.idx())].x());  // as moved (a half can reach a little further)
      best.second = std::max(best.second, L.uv[size_t(h.idx())].x() - 1);
    }
  }
  return best;
}

// The part's image copied into the atlas: its rows, its columns and the pads on each side
// continuing them periodically.
void composeInto(const Image& part, const PartRect& r, Image& atlas) {
  for (int y = 0; y < r.h; ++y)
    for (int c = -r.pad; c < r.w + r.pad_right; ++c) {
      const int sx = ((c % r.w) + r.w) % r.w;
      const int dx = r.x + r.pad + c, dy = r.y + y;
      if (dx < 0 || dx >= atlas.width || dy < 0 || dy >= atlas.height) continue;
      std::copy(part.at(sx, y), part.at(sx, y) + part.channels, atlas.at(dx, dy));
    }
}

// Texels between rectangles (the gutters) take the mean of their filled 4-neighbours, in
// rounds, so filtering at a rectangle's edge reads its own colours.
void fillGutters(std::vector<char>& have, Image& img, int rounds) {
  const int W = img.width, H = img.height, C = img.channels;
  for (int round = 0; round < rounds; ++round) {
    std::vector<std::pair<int, int>> fill;
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        if (have[size_t(y) * size_t(W) + size_t(x)]) continue;
        const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
        for (int k = 0; k < 4; ++k)
          if (nx[k] >= 0 && nx[k] < W && ny[k] >= 0 && ny[k] < H && have[size_t(ny[k]) * size_t(W) + size_t(nx[k])]) {
            fill.emplace_back(x, y);
            break;
          }
      }
    if (fill.empty()) return;
    for (auto [x, y] : fill) {
      float sum[8] = {0};
      int n = 0;
      const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
      for (int k = 0; k < 4; ++k)
        if (nx[k] >= 0 && nx[k] < W && ny[k] >= 0 && ny[k] < H && have[size_t(ny[k]) * size_t(W) + size_t(nx[k])]) {
          for (int c = 0; c < C && c < 8; ++c) sum[c] += img.at(nx[k], ny[k])[c];
          ++n;
        }
      for (int c = 0; c < C && c < 8; ++c) img.at(x, y)[c] = sum[c] / float(n);
    }
    for (auto [x, y] : fill) have[size_t(y) * size_t(W) + size_t(x)] = 1;
  }
}

// Every part's asset in one mesh (parts in order), the packed UVs on its half-edges.
void combineAssets(const std::vector<AtlasResult>& parts, const std::vector<PartRect>& rects, int W, int H, AtlasResult& R) {
  FaceSoup all;
  std::vector<std::array<Eigen::Vector2d, 3>> uv, exact;
  for (size_t k = 0; k < parts.size(); ++k) {
    const AssetMesh& A = parts[k].asset;
    const PartRect& r = rects[k];
    const int base = int(all.points.size());
    FaceSoup s = toSoup(A.mesh);
    all.points.insert(all.points.end(), s.points.begin(), s.points.end());
    all.colors.insert(all.colors.end(), s.colors.begin(), s.colors.end());
    all.point_origin.insert(all.point_origin.end(), s.point_origin.begin(), s.point_origin.end());
    all.face_origin.insert(all.face_origin.end(), s.face_origin.begin(), s.face_origin.end());
    all.corner_uv.insert(all.corner_uv.end(), s.corner_uv.begin(), s.corner_uv.end());
    auto packed = [&](const Eigen::Vector2d& t) {
      return Eigen::Vector2d((r.x + r.pad + t.x() * r.w) / W, (H - r.y - r.h + t.y() * r.h) / H);
    };
    for (auto f : A.mesh.faces()) {
      std::array<int, 3> t;
      std::array<Eigen::Vector2d, 3> a, b;
      int c = 0;
      for (auto h : A.mesh.fh_range(f)) {
        t[size_t(c)] = base + A.mesh.to_vertex_handle(h).idx();
        a[size_t(c)] = packed(A.layout.uv[size_t(h.idx())]);
        b[size_t(c)] = packed(A.layout.uv_exact[size_t(h.idx())]);
        ++c;
      }
      all.faces.push_back(t);
      uv.push_back(a);
      exact.push_back(b);
    }
    R.vertex_normals.insert(R.vertex_normals.end(), parts[k].vertex_normals.begin(), parts[k].vertex_normals.end());
    R.vertex_tangents.insert(R.vertex_tangents.end(), parts[k].vertex_tangents.begin(), parts[k].vertex_tangents.end());
  }
  // The input's face order across the parts (by source triangle, stable).
  std::vector<int> order(all.faces.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return all.face_origin[size_t(a)] < all.face_origin[size_t(b)]; });
  FaceSoup sorted;
  sorted.points = std::move(all.points);
  sorted.colors = std::move(all.colors);
  sorted.point_origin = std::move(all.point_origin);
  std::vector<std::array<Eigen::Vector2d, 3>> uv_sorted, exact_sorted;
  for (int f : order) {
    sorted.faces.push_back(all.faces[size_t(f)]);
    sorted.face_origin.push_back(all.face_origin[size_t(f)]);
    if (!all.corner_uv.empty()) sorted.corner_uv.push_back(all.corner_uv[size_t(f)]);
    uv_sorted.push_back(uv[size_t(f)]);
    exact_sorted.push_back(exact[size_t(f)]);
  }
  all = std::move(sorted);
  uv = std::move(uv_sorted);
  exact = std::move(exact_sorted);
  AssetMesh& A = R.asset;
  buildFromSoup(all, A.mesh);
  A.layout.kind = parts[0].asset.layout.kind;
  A.layout.width = W;
  A.layout.height = H;
  A.layout.slit_gap_px = parts[0].asset.layout.slit_gap_px;
  A.layout.slit_gap_px_min = parts[0].asset.layout.slit_gap_px_min;
  A.layout.uv.assign(A.mesh.n_halfedges(), Eigen::Vector2d::Zero());
  A.layout.uv_exact.assign(A.mesh.n_halfedges(), Eigen::Vector2d::Zero());
  for (auto f : A.mesh.faces()) {
    const auto& t = all.faces[size_t(f.idx())];
    for (auto h : A.mesh.fh_range(f)) {
      const int v = A.mesh.to_vertex_handle(h).idx();
      const size_t k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
      A.layout.uv[size_t(h.idx())] = uv[size_t(f.idx())][k];
      A.layout.uv_exact[size_t(h.idx())] = exact[size_t(f.idx())][k];
    }
  }
  A.layout.stretch = measureUvStretch(A.mesh, A.layout.uv, W, H);
  measureTexelDensity(A.mesh, A.layout);
  A.layout.even = parts[0].asset.layout.even;
  A.layout.fallback = parts[0].asset.layout.fallback;
  for (const auto& p : parts)
    for (const auto& b : p.asset.layout.pole_bands) A.layout.pole_bands.push_back(b);
  A.face_map = std::move(all.face_origin);
  A.vertex_map = std::move(all.point_origin);
  for (const auto& p : parts) {
    A.restored_faces += p.asset.restored_faces;
    A.merged_faces += p.asset.merged_faces;
    A.unrestored_faces += p.asset.unrestored_faces;
    A.layout.unsplit.snapped += p.asset.layout.unsplit.snapped;
    A.layout.unsplit.flipped_before += p.asset.layout.unsplit.flipped_before;
    A.layout.unsplit.flipped_after += p.asset.layout.unsplit.flipped_after;
  }
}

}  // namespace

void atlasOfParts(const AtlasRequest& req, const MapRequest& mreq, std::vector<PreparedSurface> surfaces,
                  std::vector<PartFailure> failed, SourceTextures textures, Progress& progress, AtlasResult& R) {
  const int longest = req.layout.power_of_two ? 1 << int(std::floor(std::log2(double(req.layout.size)))) : req.layout.size;
  double total = 0;
  std::vector<double> areas;
  for (const auto& S : surfaces) areas.push_back(meshArea(S.clean.mesh)), total += areas.back();
  // 1. Each part alone: map, layout at about the size its share of the atlas will give it.
  std::vector<AtlasResult> parts;
  std::vector<PartSize> sizes;
  std::vector<double> part_areas;
  for (size_t k = 0; k < surfaces.size(); ++k) {
    AtlasResult P;
    P.map.surface = std::move(surfaces[k]);
    MapRequest mk = mreq;
    mk.clean.component = P.map.surface.clean.report.chosen_component;
    AtlasOptions lo = req.layout;
    lo.square = lo.power_of_two = false;
    lo.size = std::clamp(int(std::lround(longest * std::sqrt(areas[k] / total))), 16, 16384);
    try {
      layOutPart(req, mk, lo, progress, P);
    } catch (const InputError& e) {
      if (k == 0) throw;  // the largest part's failure is the job's
      failed.push_back({mk.clean.component, long(P.map.surface.clean.mesh.n_faces()), e.what()});
      continue;
    }
    part_areas.push_back(areas[k]);
    parts.push_back(std::move(P));
    AtlasResult& Pk = parts.back();
    const auto over = rewrapFaces(Pk.asset, Pk.asset.layout);
    sizes.push_back({meshArea(Pk.asset.mesh), double(Pk.asset.layout.width) / Pk.asset.layout.height, over.first, over.second});
  }
  areas = std::move(part_areas);
  total = 0;
  for (double a : areas) total += a;
  // 2. The charts packed at one density; each baked at its rectangle's size.
  progress.begin("pack");
  const int gutter = std::max(2, int(std::ceil(req.layout.slit_gap_px)));
  // The atlas's aspect: the power-of-two ratio (1:8 to 8:1, or square with --aspect 1) whose
  // packing fills the most of its image, the longer side --size.
  int W = longest, H = longest;
  Packing pk;
  for (int e = -3; e <= 3; ++e) {
    if (req.layout.square && e != 0) continue;
    const int w = e >= 0 ? longest : std::max(16, longest >> -e), h = e <= 0 ? longest : std::max(16, longest >> e);
    try {
      Packing p = packParts(sizes, w, h, gutter);
      if (p.used_share > pk.used_share) pk = std::move(p), W = w, H = h;
    } catch (const InputError&) {
      // too small at this aspect
    }
  }
  if (pk.rects.empty()) pk = packParts(sizes, W, H, gutter);  // throws the message
  R.texels_per_area = pk.texels_per_area;
  std::vector<std::pair<const TriMesh*, const AtlasLayout*>> bakes;
  for (size_t k = 0; k < parts.size(); ++k) {
    parts[k].asset.layout.width = pk.rects[k].w;
    parts[k].asset.layout.height = pk.rects[k].h;
    bakes.emplace_back(&parts[k].asset.mesh, &parts[k].asset.layout);
  }
  if (std::find(req.bake.bakes.begin(), req.bake.bakes.end(), "color") != req.bake.bakes.end()) {
    progress.begin("texture");
    loadSourceTextures(req, parts[0].map.surface.clean, bakes, textures);
    R.textures = textures.set;
  }
  progress.begin("bake");
  for (size_t k = 0; k < parts.size(); ++k) {
    AtlasResult& P = parts[k];
    MeshEvaluator eval(P.asset.mesh, P.asset.layout, R.textures.get(), req.bake.samples);
    if (k == 0) R.color_source = eval.colorSource();
    P.bake = bakeAtlas(P.asset.mesh, P.asset.layout, eval, req.bake);
    P.vertex_normals = eval.vertexNormals();
    P.vertex_tangents = eval.vertexTangents();
  }
  // 3. The atlas: every part's image in its rectangle, the gutters filled from the edges.
  std::vector<char> covered(size_t(W) * size_t(H), 0);
  for (size_t k = 0; k < parts.size(); ++k) {
    const PartRect& r = pk.rects[k];
    for (int y = r.y; y < r.y + r.h && y < H; ++y)
      for (int x = r.x; x < r.x + r.pad + r.w + r.pad_right && x < W; ++x) covered[size_t(y) * size_t(W) + size_t(x)] = 1;
  }
  double coverage = 0;
  for (const auto& name : req.bake.bakes) {
    const Image& first = parts[0].bake.images.at(name);
    Image atlas(W, H, first.channels, 0.f);
    for (size_t k = 0; k < parts.size(); ++k) composeInto(parts[k].bake.images.at(name), pk.rects[k], atlas);
    std::vector<char> have = covered;
    fillGutters(have, atlas, gutter + 2);
    R.bake.images[name] = std::move(atlas);
  }
  for (size_t k = 0; k < parts.size(); ++k)
    coverage += parts[k].bake.coverage * double(pk.rects[k].w) * double(pk.rects[k].h) / (double(W) * double(H));
  R.bake.coverage = coverage;
  for (const auto& p : parts) R.bake.dilated_texels += p.bake.dilated_texels;
  combineAssets(parts, pk.rects, W, H, R);
  for (size_t k = 0; k < parts.size(); ++k) {
    PartSummary s;
    s.component = parts[k].map.surface.clean.report.chosen_component;
    s.faces = long(parts[k].asset.mesh.n_faces());
    s.area_share = areas[k] / total;
    s.rect = pk.rects[k];
    s.efficiency = parts[k].layout.stretch.efficiency;
    s.texel_density = parts[k].asset.layout.texel_density.median * double(s.rect.w) * double(s.rect.h) /
                      (double(parts[k].layout.width) * double(parts[k].layout.height));
    R.parts.push_back(s);
  }
  R.part_failures = std::move(failed);
  // The largest part's map and layout stand for the asset where one is needed (the map
  // report, derived surfaces).
  R.map = std::move(parts[0].map);
  R.layout = std::move(parts[0].layout);
  for (size_t k = 1; k < parts.size(); ++k) R.part_maps.push_back(std::move(parts[k].map));
  progress.end();
}

}  // namespace slitmap
