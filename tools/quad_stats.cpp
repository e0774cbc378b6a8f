// quad_stats QUAD.obj REFERENCE [--label NAME]: quality of a quad remesh from any tool
// (slitmap, Blender's QuadriFlow, ...), measured from the files alone, the same way for all:
//   - faces: quads and other polygons; irregular vertices (interior valence != 4, boundary
//     vertices in other than two faces); boundary loops (holes kept);
//   - corner angles (min / mean / max, degrees) and the mean aspect (longer / shorter pair of
//     opposite sides);
//   - distance to the reference surface, relative to its bounding-box diagonal: each face
//     sampled bilinearly at 5 x 5 points (a polygon: fan triangles' centroids and edge
//     midpoints), nearest-point distance to the reference (RMS over samples, max), and the
//     other way, the reference's vertices to the quad surface (its quads split in two): the
//     larger max is the two-sided Hausdorff distance.
// Prints one line of JSON. Not a test: tools/bench_quad.sh runs it on each method's output.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "slitmap/displace/surface_distance.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/util/error.h"

using namespace slitmap;

namespace {

struct Poly {
  std::vector<Eigen::Vector3d> points;
  std::vector<std::vector<int>> faces;
};

Poly readObj(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "quad_stats: %s: cannot open\n", path.c_str());
    std::exit(2);
  }
  Poly p;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string k;
    ss >> k;
    if (k == "v") {
      Eigen::Vector3d x;
      ss >> x.x() >> x.y() >> x.z();
      p.points.push_back(x);
    } else if (k == "f") {
      std::vector<int> f;
      std::string c;
      while (ss >> c) {
        const int i = std::stoi(c.substr(0, c.find('/')));
        f.push_back(i > 0 ? i - 1 : int(p.points.size()) + i);
      }
      if (f.size() >= 3) p.faces.push_back(f);
    }
  }
  if (p.faces.empty()) {
    std::fprintf(stderr, "quad_stats: %s: no faces\n", path.c_str());
    std::exit(2);
  }
  return p;
}

std::vector<std::array<int, 3>> triangles(const Poly& p) {
  std::vector<std::array<int, 3>> t;
  for (const auto& f : p.faces)
    for (size_t k = 1; k + 1 < f.size(); ++k) t.push_back({f[0], f[k], f[k + 1]});
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: quad_stats QUAD.obj REFERENCE.obj [--label NAME]\n");
    return 2;
  }
  const std::string label = argc >= 5 && std::string(argv[3]) == "--label" ? argv[4] : argv[1];
  const Poly Q = readObj(argv[1]);
  Poly R;  // the reference: any mesh format slitmap reads (the scan itself), as triangles
  try {
    const SourceMesh src = readMesh(argv[2]);
    R.points = src.positions;
    for (const auto& t : src.triangles) R.faces.push_back({t[0], t[1], t[2]});
  } catch (const std::exception& e) {
    std::fprintf(stderr, "quad_stats: %s\n", e.what());
    return 2;
  }
  Eigen::Vector3d lo = R.points[0], hi = lo;
  for (const auto& x : R.points) {
    lo = lo.cwiseMin(x);
    hi = hi.cwiseMax(x);
  }
  const double diag = (hi - lo).norm();
  // Topology.
  std::map<std::pair<int, int>, int> edge_faces;
  long quads = 0, others = 0;
  for (const auto& f : Q.faces) {
    (f.size() == 4 ? quads : others) += 1;
    for (size_t k = 0; k < f.size(); ++k) ++edge_faces[std::minmax(f[k], f[(k + 1) % f.size()])];
  }
  std::vector<int> valence(Q.points.size(), 0), faces_at(Q.points.size(), 0);
  std::vector<char> boundary(Q.points.size(), 0);
  std::map<int, std::vector<int>> bnd;
  long nonmanifold_edges = 0;
  for (const auto& [e, n] : edge_faces) {
    ++valence[size_t(e.first)];
    ++valence[size_t(e.second)];
    if (n == 1) {
      boundary[size_t(e.first)] = boundary[size_t(e.second)] = 1;
      bnd[e.first].push_back(e.second);
      bnd[e.second].push_back(e.first);
    }
    if (n > 2) ++nonmanifold_edges;
  }
  for (const auto& f : Q.faces)
    for (int v : f) ++faces_at[size_t(v)];
  long irregular = 0;
  for (size_t v = 0; v < Q.points.size(); ++v) {
    if (faces_at[v] == 0) continue;
    irregular += boundary[v] ? faces_at[v] != 2 : valence[v] != 4;
  }
  std::set<int> seen;
  long loops = 0;
  for (const auto& [v, n] : bnd) {
    if (seen.count(v)) continue;
    ++loops;
    std::vector<int> stack{v};
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      if (!seen.insert(x).second) continue;
      for (int y : bnd[x]) stack.push_back(y);
    }
  }
  // Shape.
  double amin = 360, amax = 0, asum = 0, aspect_sum = 0;
  long corners = 0;
  for (const auto& f : Q.faces) {
    const size_t n = f.size();
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d p = Q.points[size_t(f[k])], a = Q.points[size_t(f[(k + n - 1) % n])] - p,
                            b = Q.points[size_t(f[(k + 1) % n])] - p;
      if (a.norm() == 0 || b.norm() == 0) continue;
      const double ang = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180 / M_PI;
      amin = std::min(amin, ang);
      amax = std::max(amax, ang);
      asum += ang;
      ++corners;
    }
    if (n == 4) {
      auto len = [&](int i, int j) { return (Q.points[size_t(f[size_t(i)])] - Q.points[size_t(f[size_t(j)])]).norm(); };
      const double s1 = len(0, 1) + len(2, 3), s2 = len(1, 2) + len(3, 0);
      aspect_sum += s1 > 0 && s2 > 0 ? std::max(s1 / s2, s2 / s1) : 1e9;
    }
  }
  // Distances: samples on the quad surface -> reference; reference vertices -> quad surface.
  const TriangleBvh ref(R.points, triangles(R));
  std::vector<Eigen::Vector3d> samples;
  for (const auto& f : Q.faces) {
    if (f.size() == 4) {
      const Eigen::Vector3d P[4] = {Q.points[size_t(f[0])], Q.points[size_t(f[1])], Q.points[size_t(f[2])], Q.points[size_t(f[3])]};
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 5; ++j) {
          const double s = i / 4.0, t = j / 4.0;
          samples.push_back((1 - s) * (1 - t) * P[0] + s * (1 - t) * P[1] + s * t * P[2] + (1 - s) * t * P[3]);
        }
    } else {
      for (size_t k = 1; k + 1 < f.size(); ++k)
        samples.push_back((Q.points[size_t(f[0])] + Q.points[size_t(f[k])] + Q.points[size_t(f[k + 1])]) / 3);
      for (size_t k = 0; k < f.size(); ++k) samples.push_back(0.5 * (Q.points[size_t(f[k])] + Q.points[size_t(f[(k + 1) % f.size()])]));
    }
  }
  double sq = 0, dmax = 0;
  for (const auto& x : samples) {
    const double d = ref.closest(x).distance;
    sq += d * d;
    dmax = std::max(dmax, d);
  }
  const TriangleBvh quad_surface(Q.points, triangles(Q));
  double back = 0;
  std::vector<char> used(R.points.size(), 0);  // the reference's vertices that are on a face
  for (const auto& f : R.faces)
    for (int v : f) used[size_t(v)] = 1;
  for (size_t i = 0; i < R.points.size(); ++i)
    if (used[i]) back = std::max(back, quad_surface.closest(R.points[i]).distance);
  std::printf("{\"label\": \"%s\", \"faces\": %zu, \"quads\": %ld, \"other_polygons\": %ld, \"irregular\": %ld, "
              "\"nonmanifold_edges\": %ld, \"boundary_loops\": %ld, \"angle_min\": %.2f, \"angle_mean\": %.2f, "
              "\"angle_max\": %.2f, \"aspect_mean\": %.3f, \"rms\": %.3e, \"max\": %.3e, \"hausdorff\": %.3e}\n",
              label.c_str(), Q.faces.size(), quads, others, irregular, nonmanifold_edges, loops, amin, corners ? asum / double(corners) : 0,
              amax, quads ? aspect_sum / double(quads) : 0, std::sqrt(sq / double(samples.size())) / diag, dmax / diag,
              std::max(dmax, back) / diag);
  return 0;
}
