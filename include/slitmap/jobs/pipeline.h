// The `map` job as one library call: read -> clean -> topology -> slit map -> quality.
// The CLI only parses flags and writes what this returns.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "slitmap/atlas/loop_choice.h"
#include "slitmap/map/map_quality.h"
#include "slitmap/repair/mesh_clean.h"
#include "slitmap/io/mesh_io.h"
#include "slitmap/util/progress.h"
#include "slitmap/map/slit_map.h"
#include "slitmap/repair/topology.h"

namespace slitmap {

enum class Domain { Parallel, Circular };

struct MapRequest {
  std::string input;  // the file, or with `source` the name errors give the arrays
  // A mesh already in memory (the Python module): used instead of reading `input`; checked
  // by validateSourceMesh.
  std::shared_ptr<const SourceMesh> source;
  ReadOptions read;
  CleanOptions clean;
  TopologyOptions topology;
  SlitMapOptions map;
  Domain domain = Domain::Parallel;
  // --outer auto (atlas, export, run): gamma_0 and gamma_1 chosen by the even layout's
  // efficiency (loop_choice.h), with the layout options of the atlas that follows.
  bool choose_loops = false;
  EvenLayoutOptions probe_layout;
};

// The prepared surface: cleaned and brought to genus 0 with >= 2 boundary loops.
struct PreparedSurface {
  SourceMesh source_info;  // positions/faces released after cleaning; counts and notes kept
  CleanMesh clean;         // clean.mesh is the edited mesh the map lives on
  TopologyResult topology;
};

struct MapResult {
  PreparedSurface surface;
  SlitMap map;
  std::vector<Eigen::Vector2d> tau;  // per corner (u, v)
  std::vector<Eigen::Vector2d> uv;   // per corner, the output texture coordinates
  MapQuality quality;                // of the chosen domain's map
  double straightness = 0;           // max |u - level| on the loops / |log rho|
  double cauchy_riemann = 0;
  Domain domain = Domain::Parallel;
  long untangled_vertices = 0;       // interior vertices moved to remove folds (untangleFolds)
  LoopChoice loop_choice;            // with --outer auto: the pairs tried (else no trials)
  bool loop_choice_reverted = false; // the chosen pair's layout fell below the first pair's probe
};

// A part of a multi-part asset that could not be brought to the map's domain (too small to
// puncture, ...): listed in the report, never silently dropped.
struct PartFailure {
  int component = -1;
  long faces = 0;
  std::string reason;
};

// Every part of a multi-part asset (PartRule, mesh_clean.h) prepared: read and cleaned once,
// the topology edits per part. The largest part's errors are the job's; another part that
// fails is listed in `failed`.
std::vector<PreparedSurface> prepareParts(const MapRequest& request, const PartRule& rule, Progress& progress,
                                          std::vector<PartFailure>& failed);

void prepareSurface(const std::string& input, const CleanOptions& clean, const TopologyOptions& topology,
                    Progress& progress, PreparedSurface& out, const ReadOptions& read = {},
                    const SourceMesh* source = nullptr);
MapResult runSlitMap(const MapRequest& request, Progress& progress);
// The map part of runSlitMap on R.surface (already prepared): loop choice, map, quality.
void mapSurface(const MapRequest& request, Progress& progress, MapResult& R);

// The texture coordinates of the output (docs/formats.md "Conventions"):
//  parallel: U = v / 2 pi, V = u / log rho  (gamma_0 at V = 0, gamma_1 at V = 1);
//  circular: U = (Re phi + 1) / 2, V = (Im phi + 1) / 2.
std::vector<Eigen::Vector2d> domainToUV(const std::vector<Eigen::Vector2d>& tau, double log_rho, Domain domain);

}  // namespace slitmap
