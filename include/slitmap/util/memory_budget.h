// Memory budget: work that would not fit is refused before the big allocations, with one
// line naming the limit (an InputError, exit 2), instead of an OOM kill half-way through.
//
// The budget is a process-wide setting (like an rlimit): `--max-memory MB` sets it, the
// default is 80% of the physical memory. The estimates are upper bounds fitted to measured
// peaks (docs/reliability.md, "Limits"): per face of the cleaned mesh for the map (CHOLMOD's factor
// included) and for the even layout, per texel for the atlas images, per pixel for a
// decoded texture, and twice the file size for reading a mesh.
#pragma once

#include <string>

namespace slitmap {

// Physical memory of the machine in bytes (sysconf), or 0 when unknown.
double physicalMemoryBytes();

// Sets the budget in MiB; 0 restores the default (80% of physical memory).
void setMemoryBudgetMiB(double mib);
double memoryBudgetMiB();

// Throws InputError("<file>: <what> needs about N MB, over the memory budget of M MB
// (--max-memory)") when bytes exceed the budget.
void checkMemory(const std::string& file, const std::string& what, double bytes);

// Upper-bound estimates of the peak bytes of each stage.
double estimateReadBytes(double file_bytes);
double estimateMapBytes(double faces);
double estimateEvenLayoutBytes(double faces);
double estimateAtlasImageBytes(double texels, int bakes);
double estimateDecodedImageBytes(double pixels, int channels);

}  // namespace slitmap
