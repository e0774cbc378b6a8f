// Atomic output: every file slitmap writes goes to a temporary file in the destination
// folder first and is renamed over the destination only when complete, so an error never
// leaves a half-written output, and an input file is never overwritten.
#pragma once
#include <functional>
#include <string>

namespace slitmap {

// Calls write(tmp_path) and then renames tmp_path to path. On any exception the temporary
// is removed and the exception propagates. Throws InputError when path names one of the
// protected input files (see protectInputPath) or its folder is not writable.
void writeAtomically(const std::string& path, const std::function<void(const std::string&)>& write);

// Registers a file that must never be overwritten (the CLI registers its inputs).
void protectInputPath(const std::string& path);

// Throws InputError when path is a protected input or its folder cannot be written.
void checkOutputPath(const std::string& path);

}  // namespace slitmap
