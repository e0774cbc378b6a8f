// The `slitmap` Python module (pybind11): the library's jobs on numpy arrays, no temporary
// files. Arrays in are checked as the readers check files (validateSourceMesh: shapes,
// finite values, indices in range) and every InputError becomes slitmap.InputError with
// the CLI's message. The GIL is released while a job runs (map, atlas, quad, cage, export).
// Results are types.SimpleNamespace objects; reports are the dicts of the CLI's --json.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "slitmap/io/mesh_io.h"
#include "slitmap/jobs/atlas_job.h"
#include "slitmap/jobs/cage_job.h"
#include "slitmap/jobs/export_job.h"
#include "slitmap/jobs/report.h"
#include "slitmap/map/domain_locator.h"
#include "slitmap/quad/quad_remesh.h"
#include "slitmap/util/error.h"

namespace py = pybind11;
using namespace slitmap;

namespace {

const char* kArrays = "arrays";  // the name errors give in-memory input

std::string shapeOf(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// An (n, k) or (n, k, l) float array as doubles; InputError naming `what` otherwise.
py::array_t<double, py::array::c_style> floats(const py::object& o, const char* what, std::vector<py::ssize_t> shape) {
  py::array a = py::array::ensure(o);
  if (!a) throw InputError(std::string(what) + " must be a numpy array");
  const char kind = a.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u') throw InputError(std::string(what) + " must hold numbers, got dtype " + std::string(py::str(a.dtype())));
  bool ok = a.ndim() == py::ssize_t(shape.size());
  for (size_t i = 0; ok && i < shape.size(); ++i) ok = shape[i] < 0 || a.shape(py::ssize_t(i)) == shape[i];
  if (!ok) throw InputError(std::string(what) + " has shape " + shapeOf(a) + ", expected " + [&] {
    std::string s = "(";
    for (size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + (shape[i] < 0 ? std::string("n") : std::to_string(shape[i]));
    return s + ")";
  }());
  return py::array_t<double, py::array::c_style>::ensure(a);
}

SourceMesh sourceFrom(const py::object& V, const py::object& F, const py::object& uv, const py::object& colors) {
  SourceMesh m;
  m.path = kArrays;
  m.format = "arrays";
  const auto v = floats(V, "V", {-1, 3});
  py::array f = py::array::ensure(F);
  if (!f || (f.dtype().kind() != 'i' && f.dtype().kind() != 'u'))
    throw InputError("F must be an integer array of triangle corner indices");
  if (f.ndim() != 2 || f.shape(1) != 3) throw InputError("F has shape " + shapeOf(f) + ", expected (m, 3)");
  const auto fi = py::array_t<long long, py::array::c_style>::ensure(f);
  auto vr = v.unchecked<2>();
  for (py::ssize_t i = 0; i < vr.shape(0); ++i) m.positions.emplace_back(vr(i, 0), vr(i, 1), vr(i, 2));
  auto fr = fi.unchecked<2>();
  for (py::ssize_t t = 0; t < fr.shape(0); ++t) {
    std::array<int, 3> tri{};
    for (int k = 0; k < 3; ++k) {
      const long long c = fr(t, k);
      if (c < 0 || c >= (long long)m.positions.size())
        throw InputError("F[" + std::to_string(t) + "] uses vertex " + std::to_string(c) + " of " + std::to_string(m.positions.size()));
      tri[size_t(k)] = int(c);
    }
    m.triangles.push_back(tri);
  }
  if (!uv.is_none()) {
    const auto u = floats(uv, "uv", {py::ssize_t(m.triangles.size()), 3, 2});
    auto ur = u.unchecked<3>();
    for (py::ssize_t t = 0; t < ur.shape(0); ++t) {
      std::array<Eigen::Vector2f, 3> c;
      for (int k = 0; k < 3; ++k) c[size_t(k)] = Eigen::Vector2f(float(ur(t, k, 0)), float(ur(t, k, 1)));
      m.corner_uv.push_back(c);
    }
  }
  if (!colors.is_none()) {
    py::array c = py::array::ensure(colors);
    if (!c || c.ndim() != 2 || (c.shape(1) != 3 && c.shape(1) != 4) || c.shape(0) != py::ssize_t(m.positions.size()))
      throw InputError("vertex_colors must be an (n, 3) or (n, 4) array with one row per vertex of V");
    const auto cf = floats(colors, "vertex_colors", {py::ssize_t(m.positions.size()), c.shape(1)});
    auto cr = cf.unchecked<2>();
    for (py::ssize_t i = 0; i < cr.shape(0); ++i)
      m.vertex_colors.emplace_back(float(cr(i, 0)), float(cr(i, 1)), float(cr(i, 2)), c.shape(1) == 4 ? float(cr(i, 3)) : 1.f);
  }
  validateSourceMesh(m, kArrays);
  return m;
}

// A base-colour texture: (H, W, 3|4) uint8 (sRGB-encoded, as files are) or float (linear).
std::shared_ptr<const Image> textureFrom(const py::object& o) {
  if (o.is_none()) return nullptr;
  py::array a = py::array::ensure(o);
  if (!a || a.ndim() != 3 || (a.shape(2) != 3 && a.shape(2) != 4) || a.shape(0) < 1 || a.shape(1) < 1)
    throw InputError("texture must be an (H, W, 3) or (H, W, 4) array");
  const bool bytes = a.dtype().kind() == 'u' && a.itemsize() == 1;
  const auto f = floats(o, "texture", {-1, -1, a.shape(2)});
  auto r = f.unchecked<3>();
  auto img = std::make_shared<Image>(int(a.shape(1)), int(a.shape(0)), 3);
  for (py::ssize_t y = 0; y < r.shape(0); ++y)
    for (py::ssize_t x = 0; x < r.shape(1); ++x)
      for (int c = 0; c < 3; ++c) {
        const double v = r(y, x, c);
        if (!std::isfinite(v)) throw InputError("texture has a non-finite value");
        img->at(int(x), int(y))[c] = bytes ? srgbToLinear(float(v / 255.0)) : float(v);
      }
  return img;
}

py::object json(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

py::object ns(py::dict d) { return py::module_::import("types").attr("SimpleNamespace")(**d); }

// The mesh a job ran on (cleaned, with its topology edits) and a per-corner array of it.
void meshArrays(const TriMesh& M, py::dict& d) {
  py::array_t<double> V({py::ssize_t(M.n_vertices()), py::ssize_t(3)});
  auto v = V.mutable_unchecked<2>();
  for (auto vh : M.vertices())
    for (int c = 0; c < 3; ++c) v(vh.idx(), c) = M.point(vh)[c];
  py::array_t<int> F({py::ssize_t(M.n_faces()), py::ssize_t(3)});
  auto f = F.mutable_unchecked<2>();
  for (auto fh : M.faces()) {
    int k = 0;
    for (auto h : M.fh_range(fh)) f(fh.idx(), k++) = M.to_vertex_handle(h).idx();
  }
  d["V"] = V;
  d["F"] = F;
}

py::array_t<int> intArray(const std::vector<int>& a) {
  py::array_t<int> out(py::ssize_t(a.size()));
  std::copy(a.begin(), a.end(), out.mutable_data());
  return out;
}

// Which mesh the per-corner results are for: the caller's own F ("input", the default) or the
// mesh the job made ("own": V, F of the result).
bool onInputMesh(const std::string& mesh) {
  if (mesh == "input") return true;
  if (mesh == "own") return false;
  throw InputError("mesh must be 'input' or 'own', got '" + mesh + "'");
}

// Per-corner UVs on the caller's triangles (NaN where unmapped) and the mask of mapped faces.
void inputCornerArrays(const AssetMesh& asset, const SourceMesh& source, const std::vector<int>& position_rep, py::dict& d,
                       double period = 1, int axis = 0) {
  const InputFaceUV in = inputFaceUV(asset, source.triangles, position_rep, period, axis);
  py::array_t<double> a({py::ssize_t(in.uv.size()), py::ssize_t(3), py::ssize_t(2)});
  auto r = a.mutable_unchecked<3>();
  py::array_t<bool> mapped(py::ssize_t(in.uv.size()));
  auto m = mapped.mutable_unchecked<1>();
  for (size_t t = 0; t < in.uv.size(); ++t) {
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 2; ++c) r(py::ssize_t(t), k, c) = in.uv[t][size_t(k)][c];
    m(py::ssize_t(t)) = in.mapped[t] != 0;
  }
  d["uv"] = a;
  d["mapped"] = mapped;
}

// The asset's own mesh, its maps back to the input, and uv for the mesh asked for.
void assetArrays(const AssetMesh& asset, const SourceMesh& source, const std::vector<int>& position_rep, bool on_input,
                 py::dict& d, double period = 1);

py::array_t<double> cornerArray(const TriMesh& M, const std::vector<Eigen::Vector2d>& per_halfedge) {
  py::array_t<double> a({py::ssize_t(M.n_faces()), py::ssize_t(3), py::ssize_t(2)});
  auto r = a.mutable_unchecked<3>();
  for (auto fh : M.faces()) {
    int k = 0;
    for (auto h : M.fh_range(fh)) {
      r(fh.idx(), k, 0) = per_halfedge[size_t(h.idx())].x();
      r(fh.idx(), k, 1) = per_halfedge[size_t(h.idx())].y();
      ++k;
    }
  }
  return a;
}

py::array_t<float> imageArray(const Image& img) {
  py::array_t<float> a({py::ssize_t(img.height), py::ssize_t(img.width), py::ssize_t(img.channels)});
  std::copy(img.pixels.begin(), img.pixels.end(), a.mutable_data());
  return a;
}

void assetArrays(const AssetMesh& asset, const SourceMesh& source, const std::vector<int>& position_rep, bool on_input,
                 py::dict& d, double period) {
  meshArrays(asset.mesh, d);
  d["face_map"] = intArray(asset.face_map);
  d["vertex_map"] = intArray(asset.vertex_map);
  if (on_input) inputCornerArrays(asset, source, position_rep, d, period);
  else d["uv"] = cornerArray(asset.mesh, asset.layout.uv);
}

// The map part of a request from keyword arguments.
MapRequest mapRequest(const py::object& V, const py::object& F, const py::object& uv, const py::object& colors,
                      const py::object& outer, const py::object& inner, double weld) {
  MapRequest req;
  req.input = kArrays;
  req.source = std::make_shared<const SourceMesh>(sourceFrom(V, F, uv, colors));
  if (!(weld >= 0)) throw InputError("weld must be >= 0");
  req.clean.weld_eps = weld;
  if (!outer.is_none() && !py::isinstance<py::str>(outer) && !py::isinstance<py::int_>(outer))
    throw InputError("outer must be a loop index, 'far' or None");
  if (!inner.is_none() && !py::isinstance<py::int_>(inner)) throw InputError("inner must be a loop index or None");
  if (py::isinstance<py::str>(outer)) {
    const std::string o = outer.cast<std::string>();
    if (o != "far") throw InputError("outer must be a loop index or 'far', got '" + o + "'");
    if (!inner.is_none()) throw InputError("outer='far' makes gamma_1 too: give no inner");
    req.topology.far_poles = true;
  } else {
    req.map.outer = outer.is_none() ? 0 : outer.cast<int>();
    req.map.inner = inner.is_none() ? 1 : inner.cast<int>();
  }
  return req;
}

py::object mapArrays(const py::object& V, const py::object& F, const py::object& outer, const py::object& inner,
                     const std::string& domain, double weld, const std::string& solver, const std::string& mesh) {
  const bool on_input = onInputMesh(mesh);
  MapRequest req = mapRequest(V, F, py::none(), py::none(), outer, inner, weld);
  req.map.solver = parseSolverKind(solver);
  if (domain == "parallel") req.domain = Domain::Parallel;
  else if (domain == "circular") req.domain = Domain::Circular;
  else throw InputError("domain must be 'parallel' or 'circular', got '" + domain + "'");
  Progress progress(true);
  MapResult r;
  {
    py::gil_scoped_release release;
    r = runSlitMap(req, progress);
  }
  const nlohmann::json report = mapReport(r, progress);
  py::dict d;
  if (on_input) {
    // The domain coordinates on the caller's faces: the map's asset (fans flat on their loop).
    const TriMesh& M = r.surface.clean.mesh;
    AtlasLayout L;
    L.uv = r.uv;
    L.uv_exact = r.uv;
    L.width = L.height = 1;
    const AssetMesh asset = buildAssetMesh(M, L, r.surface.topology.poles);
    const bool parallel = req.domain == Domain::Parallel;  // the circular domain does not repeat
    assetArrays(asset, *req.source, r.surface.clean.position_rep, true, d, parallel ? 1.0 : 0.0);
    L.uv = r.tau;
    L.uv_exact = r.tau;
    const AssetMesh tau = buildAssetMesh(M, L, r.surface.topology.poles);
    py::dict t;
    inputCornerArrays(tau, *req.source, r.surface.clean.position_rep, t, parallel ? 2 * M_PI : 0.0, 1);  // tau = (u, v): v repeats
    d["tau"] = t["uv"];
  } else {
    meshArrays(r.surface.clean.mesh, d);
    d["uv"] = cornerArray(r.surface.clean.mesh, r.uv);
    d["tau"] = cornerArray(r.surface.clean.mesh, r.tau);
  }
  d["log_rho"] = r.map.log_rho;
  d["fingerprint"] = json(report["fingerprint"]);
  d["boundaries"] = json(report["boundaries"]);
  d["report"] = json(report);
  return ns(d);
}

py::object atlasArrays(const py::object& V, const py::object& F, const py::object& uv, const py::object& texture,
                       const py::object& colors, int size, const std::string& layout, const std::vector<std::string>& bake,
                       int samples, double slit_gap, const py::object& outer, const py::object& inner, int threads,
                       const std::string& mesh) {
  const bool on_input = onInputMesh(mesh);
  AtlasRequest req;
  req.map = mapRequest(V, F, uv, colors, outer, inner, 0.0);
  req.layout.size = size;
  req.layout.layout = parseLayoutKind(layout);
  req.layout.slit_gap_px = slit_gap;
  if (!(slit_gap >= 0 && slit_gap <= 64)) throw InputError("slit_gap must be between 0 and 64");
  std::string list;
  for (const auto& b : bake) list += (list.empty() ? "" : ",") + b;
  req.bake.bakes = parseBakeList(list);
  req.bake.samples = samples;
  req.bake.threads = threads;
  if (threads < 1 || threads > 256) throw InputError("threads must be between 1 and 256");
  req.texture_image = textureFrom(texture);
  Progress progress(true);
  AtlasResult r;
  {
    py::gil_scoped_release release;
    r = computeAtlas(req, progress);
  }
  py::dict d;
  assetArrays(r.asset, *req.map.source, r.map.surface.clean.position_rep, on_input, d, r.parts.empty() ? 1.0 : 0.0);
  py::dict images;
  for (const auto& [name, img] : r.bake.images) images[py::str(name)] = imageArray(img);
  d["images"] = images;
  d["width"] = r.layout.width;
  d["height"] = r.layout.height;
  d["report"] = json(atlasReport(r, progress));
  return ns(d);
}

// "auto" | "none" -> QuadOptions::Adapt.
QuadOptions::Adapt parseAdapt(const py::object& adapt) {
  if (!py::isinstance<py::str>(adapt)) throw InputError("adapt must be 'auto' or 'none'");
  const std::string s = adapt.cast<std::string>();
  if (s != "auto" && s != "none") throw InputError("adapt must be 'auto' or 'none'");
  return s == "none" ? QuadOptions::Adapt::None : QuadOptions::Adapt::Auto;
}

py::object quadArrays(const py::object& V, const py::object& F, long quads, const py::object& grade, const py::object& outer,
                      const py::object& inner, const py::object& adapt) {
  const MapRequest req = mapRequest(V, F, py::none(), py::none(), outer, inner, 0.0);
  if (quads <= 0) throw InputError("quads must be positive");
  std::vector<double> gradings = kAutoQuadGradings;
  if (py::isinstance<py::str>(grade)) {
    if (grade.cast<std::string>() != "auto") throw InputError("grade must be between 0 and 4, or 'auto'");
  } else if (!grade.is_none()) {
    if (!py::isinstance<py::float_>(grade) && !py::isinstance<py::int_>(grade)) throw InputError("grade must be a number or 'auto'");
    gradings = {grade.cast<double>()};
  }
  for (double g : gradings)
    if (!(g >= 0 && g <= 4)) throw InputError("grade must be between 0 and 4, or 'auto'");
  const QuadOptions::Adapt adapt_mode = parseAdapt(adapt);
  Progress progress(true);
  MapResult r;
  QuadRemeshResult q;
  {
    py::gil_scoped_release release;
    r = runSlitMap(req, progress);
    const DomainLocator loc(r.surface.clean.mesh, r.map);
    QuadOptions qo;
    qo.quads = quads;
    qo.adapt = adapt_mode;
    qo.poles = r.surface.topology.poles;
    q = quadRemeshFewestFlips(r.surface.clean.mesh, r.map, loc, qo, gradings);
  }
  py::array_t<double> P({py::ssize_t(q.quads.points.size()), py::ssize_t(3)}), T({py::ssize_t(q.quads.points.size()), py::ssize_t(2)});
  py::array_t<int> Q({py::ssize_t(q.quads.quads.size()), py::ssize_t(4)});
  for (size_t i = 0; i < q.quads.points.size(); ++i)
    for (int c = 0; c < 3; ++c) P.mutable_at(i, c) = q.quads.points[i][c];
  for (size_t i = 0; i < q.quads.tau.size(); ++i)
    for (int c = 0; c < 2; ++c) T.mutable_at(i, c) = q.quads.tau[i][c];
  for (size_t i = 0; i < q.quads.quads.size(); ++i)
    for (int c = 0; c < 4; ++c) Q.mutable_at(i, c) = q.quads.quads[i][size_t(c)];
  nlohmann::json report = mapReport(r, progress);
  report["quad"] = quadReport(q);
  py::dict d;
  d["points"] = P;
  d["quads"] = Q;
  d["tau"] = T;
  d["report"] = json(report);
  return ns(d);
}

py::object cageArrays(const py::object& V, const py::object& F, long quads, bool fit, const py::object& displacement, int size,
                      const std::string& layout, const py::object& outer, const py::object& inner, int threads,
                      const py::object& adapt) {
  CageRequest req;
  req.map = mapRequest(V, F, py::none(), py::none(), outer, inner, 0.0);
  req.quads.quads = quads;
  req.quads.adapt = parseAdapt(adapt);
  req.cage.fit = fit;
  req.displacement = !displacement.is_none();
  if (req.displacement && !py::isinstance<py::str>(displacement)) throw InputError("displacement must be 'vector', 'normal' or None");
  if (req.displacement) req.displace.mode = parseDisplacementMode(displacement.cast<std::string>());
  if (threads < 1 || threads > 256) throw InputError("threads must be between 1 and 256");
  req.displace.threads = threads;
  req.atlas.size = size;
  if (size < 16 || size > 16384) throw InputError("size must be between 16 and 16384");
  req.atlas.layout = parseLayoutKind(layout);
  Progress progress(true);
  CageJobResult r;
  {
    py::gil_scoped_release release;
    r = runCage(req, progress);
  }
  py::array_t<double> P({py::ssize_t(r.cage.points.size()), py::ssize_t(3)});
  py::array_t<int> Q({py::ssize_t(r.cage.quads.quads.size()), py::ssize_t(4)});
  for (size_t i = 0; i < r.cage.points.size(); ++i)
    for (int c = 0; c < 3; ++c) P.mutable_at(i, c) = r.cage.points[i][c];
  for (size_t i = 0; i < r.cage.quads.quads.size(); ++i)
    for (int c = 0; c < 4; ++c) Q.mutable_at(i, c) = r.cage.quads.quads[i][size_t(c)];
  py::dict d;
  d["points"] = P;
  d["quads"] = Q;
  d["displacement"] = py::none();
  d["uv"] = py::none();
  if (req.displacement) {
    d["displacement"] = imageArray(r.displacement.image);
    py::array_t<double> U({py::ssize_t(r.cage_uv.size()), py::ssize_t(4), py::ssize_t(2)});
    for (size_t i = 0; i < r.cage_uv.size(); ++i)
      for (int k = 0; k < 4; ++k)
        for (int c = 0; c < 2; ++c) U.mutable_at(i, k, c) = r.cage_uv[i][size_t(k)][c];
    d["uv"] = U;
  }
  d["report"] = json(cageReport(req, r, progress));
  return ns(d);
}

py::object readArrays(const std::string& path, bool allow_external_files) {
  ReadOptions opt;
  opt.allow_external_files = allow_external_files;
  SourceMesh m;
  {
    py::gil_scoped_release release;
    m = readMesh(path, opt);
  }
  py::dict d;
  py::array_t<double> V({py::ssize_t(m.positions.size()), py::ssize_t(3)});
  for (size_t i = 0; i < m.positions.size(); ++i)
    for (int c = 0; c < 3; ++c) V.mutable_at(i, c) = m.positions[i][c];
  py::array_t<int> F({py::ssize_t(m.triangles.size()), py::ssize_t(3)});
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (int c = 0; c < 3; ++c) F.mutable_at(t, c) = m.triangles[t][size_t(c)];
  d["V"] = V;
  d["F"] = F;
  d["uv"] = py::none();
  d["vertex_colors"] = py::none();
  if (!m.corner_uv.empty()) {
    py::array_t<double> U({py::ssize_t(m.triangles.size()), py::ssize_t(3), py::ssize_t(2)});
    for (size_t t = 0; t < m.corner_uv.size(); ++t)
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 2; ++c) U.mutable_at(t, k, c) = double(m.corner_uv[t][size_t(k)][c]);
    d["uv"] = U;
  }
  if (!m.vertex_colors.empty()) {
    py::array_t<float> C({py::ssize_t(m.vertex_colors.size()), py::ssize_t(4)});
    for (size_t i = 0; i < m.vertex_colors.size(); ++i)
      for (int c = 0; c < 4; ++c) C.mutable_at(i, c) = m.vertex_colors[i][c];
    d["vertex_colors"] = C;
  }
  py::object texture = py::none();
  py::list materials;
  for (const auto& mat : m.materials) {
    if (texture.is_none() && !mat.base_color.path.empty()) texture = py::str(mat.base_color.path);
    py::dict md;
    md["name"] = mat.name;
    md["texture"] = mat.base_color.path.empty() ? py::object(py::none()) : py::object(py::str(mat.base_color.path));
    md["embedded"] = !mat.base_color.bytes.empty();
    md["udim"] = mat.udim;
    md["factor"] = py::make_tuple(mat.factor[0], mat.factor[1], mat.factor[2], mat.factor[3]);
    materials.append(md);
  }
  d["texture"] = texture;
  d["materials"] = materials;
  d["face_material"] = m.face_material.empty() ? py::object(py::none()) : py::object(intArray(m.face_material));
  d["format"] = m.format;
  return ns(d);
}

py::object exportArrays(const py::object& V, const py::object& F, const std::string& path, const py::object& uv,
                        const py::object& texture, const py::object& colors, const std::string& surface, int size,
                        const std::string& layout, long quads, int level, bool displaced, int threads) {
  ExportRequest req;
  req.atlas.map = mapRequest(V, F, uv, colors, py::none(), py::none(), 0.0);
  req.atlas.layout.size = size;
  req.atlas.layout.layout = parseLayoutKind(layout);
  req.atlas.layout.power_of_two = true;
  req.atlas.bake.bakes = {"color", "normal"};
  if (threads < 1 || threads > 256) throw InputError("threads must be between 1 and 256");
  req.atlas.bake.threads = threads;
  req.atlas.texture_image = textureFrom(texture);
  req.surface = surface;
  req.quads = quads;
  req.level = level;
  req.displaced = displaced;
  req.output = path;
  Progress progress(true);
  ExportResult r;
  {
    py::gil_scoped_release release;
    r = runExport(req, progress);
  }
  return json(exportReport(r, progress));
}

}  // namespace

PYBIND11_MODULE(slitmap, m) {
  m.doc() = "Conformal slit maps of scanned surfaces and the asset-pipeline outputs built on them "
            "(single-chart atlases, quad remeshes, Catmull-Clark cages, glTF), on numpy arrays.";
  m.attr("__version__") = SLITMAP_VERSION;
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const InternalError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });
  m.def("read", &readArrays, py::arg("path"), py::arg("allow_external_files") = false,
        "Reads a mesh file (OBJ, PLY, OFF, STL, glTF, GLB) as slitmap reads it: V (n, 3) float64, F (m, 3) int32,\n"
        "uv (m, 3, 2) per corner or None, vertex_colors (n, 4) float32 or None, texture (the first material's image path)\n"
        "or None, materials [{name, texture, embedded, udim, factor}], face_material (m,) int32 or None, format.");
  m.def("map", &mapArrays, py::arg("V"), py::arg("F"), py::arg("outer") = py::none(), py::arg("inner") = py::none(),
        py::arg("domain") = "parallel", py::arg("weld") = 0.0, py::arg("solver") = "auto", py::arg("mesh") = "input",
        "The slit map of the triangle mesh (V, F). outer / inner: boundary loop indices of gamma_0 / gamma_1 (default\n"
        "0 and 1, see report['boundaries']), or outer='far'. solver: 'auto', 'cholmod' or 'amg' (as --solver; the\n"
        "report's solver_details.reason says which ran). Returns uv and tau (len(F), 3, 2) per corner of the caller's\n"
        "F (parallel: U = v / 2 pi, V = u / log rho; NaN where mapped is False), mapped (len(F),) bool, V, F of the\n"
        "mesh slitmap made (cleaned, every input face kept) with face_map / vertex_map (its face / vertex -> the\n"
        "input's, -1 for a vertex slitmap added), log_rho, fingerprint, boundaries and report (the CLI's --json).\n"
        "mesh='own': uv and tau per corner of the mesh mapped (cleaned, with its topology edits: punctured, cut).");
  m.def("atlas", &atlasArrays, py::arg("V"), py::arg("F"), py::arg("uv") = py::none(), py::arg("texture") = py::none(),
        py::arg("vertex_colors") = py::none(), py::arg("size") = 2048, py::arg("layout") = "even",
        py::arg("bake") = std::vector<std::string>{"color", "normal"}, py::arg("samples") = 4, py::arg("slit_gap") = 4.0,
        py::arg("outer") = py::none(), py::arg("inner") = py::none(), py::arg("threads") = 2, py::arg("mesh") = "input",
        "The single-chart atlas: uv (len(F), 3, 2) atlas UVs per corner of the caller's F (origin bottom-left; NaN\n"
        "where mapped is False), mapped (len(F),) bool, V, F of the asset slitmap baked (every input face, in the\n"
        "input's order) with face_map / vertex_map (-> the input's faces / vertices), images {bake: (H, W, C)\n"
        "float32, row 0 at the top, linear; normals encoded (n + 1) / 2}, width, height, report. mesh='own': uv per\n"
        "corner of V, F. texture: (H, W, 3|4) uint8 (sRGB) or float (linear) sampled through uv.");
  m.def("quad", &quadArrays, py::arg("V"), py::arg("F"), py::arg("quads") = 4000, py::arg("grade") = py::none(),
        py::arg("outer") = py::none(), py::arg("inner") = py::none(), py::arg("adapt") = "auto",
        "Quad remesh from the iso-lines of the map: points (n, 3), quads (q, 4) counter-clockwise, tau (n, 2), report.\n"
        "adapt='auto' refines the grid locally where its quads miss the surface (report['quad']['adapt']); 'none' keeps\n"
        "the tensor grid.");
  m.def("cage", &cageArrays, py::arg("V"), py::arg("F"), py::arg("quads") = 2000, py::arg("fit") = true,
        py::arg("displacement") = py::none(), py::arg("size") = 2048, py::arg("layout") = "even", py::arg("outer") = py::none(),
        py::arg("inner") = py::none(), py::arg("threads") = 2, py::arg("adapt") = "auto",
        "Catmull-Clark control cage fitted to the scan: points (n, 3), quads (q, 4), report; with displacement='vector'\n"
        "or 'normal' also displacement (H, W, 3|1) float32 in mesh units and uv (q, 4, 2) atlas UVs per face corner.");
  m.def("export_gltf", &exportArrays, py::arg("V"), py::arg("F"), py::arg("path"), py::arg("uv") = py::none(),
        py::arg("texture") = py::none(), py::arg("vertex_colors") = py::none(), py::arg("surface") = "original",
        py::arg("size") = 2048, py::arg("layout") = "even", py::arg("quads") = 2000, py::arg("level") = 3,
        py::arg("displaced") = false, py::arg("threads") = 2,
        "Maps, bakes colour and normal and writes glTF 2.0 (.glb or .gltf) at path; returns the report.");
}
