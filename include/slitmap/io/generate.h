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

// Benchmark surface: a bumpy disk-like sheet with 7 holes (8 boundary loops) of about
// `faces` triangles (built coarse, then midpoint-subdivided).
SourceMesh makeBenchmarkSheet(long faces, unsigned seed = 3);

// Writes a SourceMesh as OBJ (with vt when it has UVs, and `mtllib`/`usemtl` when
// mtl_name is given), atomically, with 17 significant digits.
void writeSourceObj(const std::string& path, const SourceMesh& mesh, const std::string& mtl_file = "",
                    const std::string& material = "");

}  // namespace slitmap
