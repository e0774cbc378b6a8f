// Procedural meshes for samples, tests and benchmarks. Everything is deterministic: the
// only randomness is a jitter drawn from a seeded std::mt19937_64 converted by hand.
//
// Planar domains are meshed by a Delaunay triangulation (Bowyer-Watson) of points spaced h
// along every boundary curve plus a jittered hexagonal lattice kept at least 0.6 h away from
// the curves; with that margin every boundary segment is a Gabriel edge, so the curves are
// recovered exactly and triangles are kept or dropped by their centroid.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "slitmap/io/mesh_io.h"

namespace slitmap {

// A closed curve as a function of t in [0, 1): the outer curve counter-clockwise, holes
// clockwise or counter-clockwise (orientation is fixed internally).
using Curve = std::function<Eigen::Vector2d(double)>;

Curve circleCurve(const Eigen::Vector2d& center, double radius);
Curve ellipseCurve(const Eigen::Vector2d& center, double a, double b, double angle = 0);

// Triangulates the region inside `outer` and outside every hole, edge length about h.
// Positions have z = 0, faces counter-clockwise seen from +z. jitter in units of h.
SourceMesh meshPlanarDomain(const Curve& outer, const std::vector<Curve>& holes, double h, double jitter = 0.15,
                            unsigned seed = 1);

// An open cylinder of radius r and height H (axis z), edge length about h.
SourceMesh meshCylinder(double r, double H, double h);

// A torus (genus 1), major radius R, minor r, edge length about h.
SourceMesh meshTorus(double R, double r, double h);

// An icosphere-like closed genus-0 surface (subdivided octahedron projected on the sphere).
SourceMesh meshSphere(double radius, int subdivisions);

// Inverse stereographic projection of the plane to the unit sphere (conformal).
void stereographicToSphere(SourceMesh& mesh);

// Splits every triangle into four (midpoint subdivision), `levels` times; corner UVs too.
void subdivideMidpoint(SourceMesh& mesh, int levels);

// The face-like sample: a bumpy shell with an open rim, two eye holes and a mouth hole,
// UVs from the planar parameter (in [0,1]^2). About `faces` triangles.
SourceMesh makeFaceShell(long faces, unsigned seed = 7);

// The planar sample: a disk of radius 1 with three circular holes.
SourceMesh makePlanarThreeHoles(double h);

// A photogrammetry-style textured scan: a bumpy height field over the unit square (a disk, one
// boundary loop) of about `faces` triangles on a regular grid, its texture split into `tiles`
// UDIM tiles the way Meshroom writes them: tile k covers a cell of a tx x ty grid of the square
// (tx = tiles up to 10, else sqrt(tiles), which must then be a whole number), the faces of a
// cell have their UVs in the tile's square [u, u+1] x [v, v+1] (tile 1001 + u + 10 v) and the
// material "TextureAtlas_<tile>" with map_Kd "texture_<tile>.png". Grid lines run along the
// cell edges, so no face crosses a tile. The colour is analytic (scanColor of the point's
// position on the square), so tests and benchmarks know it at every surface point.
struct TexturedScan {
  SourceMesh mesh;   // positions, triangles, corner UVs, materials (relative file names), face_material
  int tiles_x = 1, tiles_y = 1;
};
TexturedScan makeTexturedScan(long faces, int tiles);
// The analytic colour (linear RGB) at the point (x, y) of the unit square.
Eigen::Vector3f scanColor(double x, double y);
// The point of the unit square a tile texel centre shows: tile k (0-based cell index), pixel
// (px, py) of a size x size image (row 0 at the top).
Eigen::Vector2d scanTilePoint(const TexturedScan& scan, int k, int px, int py, int size);
// The height field's point over (x, y) of the square.
Eigen::Vector3d scanSurfacePoint(double x, double y);

// Benchmark surface: a bumpy disk-like sheet with 7 holes (8 boundary loops) of about
// `faces` triangles (built coarse, then midpoint-subdivided).
SourceMesh makeBenchmarkSheet(long faces, unsigned seed = 3);

// Writes a SourceMesh as OBJ (with vt when it has UVs, and `mtllib`/`usemtl` when
// mtl_name is given), atomically, with 17 significant digits.
// An MTL file with each material's Kd (its factor) and map_Kd (its base colour path as given).
void writeSourceMtl(const std::string& path, const std::vector<Material>& materials);
// OBJ of a source mesh; with face_material, a usemtl line wherever the material changes.
void writeSourceObj(const std::string& path, const SourceMesh& mesh, const std::string& mtl_file = "",
                    const std::string& material = "");

}  // namespace slitmap
