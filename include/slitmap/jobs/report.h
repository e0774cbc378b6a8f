// JSON reports of `slitmap info` and `slitmap map` (schema in docs/cli.md, "JSON report").
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "slitmap/jobs/pipeline.h"
#include "slitmap/quad/quad_remesh.h"

namespace slitmap {

nlohmann::json infoReport(const PreparedSurface& surface);
nlohmann::json mapReport(const MapResult& result, const Progress& progress);

// The "quad" section of the quad report: counts, angles, distances, grading, slit ends.
nlohmann::json quadReport(const QuadRemeshResult& result);
// The local refinement of a quad remesh or cage grid (QuadMesh::Adaptation).
nlohmann::json adaptReport(const QuadMesh::Adaptation& adaptation);

// Appends "timing_s" and "peak_memory_mb".
void addRunStats(nlohmann::json& report, const Progress& progress);

// Writes the report atomically (2-space indented, trailing newline).
void writeJson(const std::string& path, const nlohmann::json& report);

// Human-readable summaries for stdout.
std::string infoSummary(const PreparedSurface& surface);
std::string mapSummary(const MapResult& result);

}  // namespace slitmap
