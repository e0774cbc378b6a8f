// Confinement of the file references inside an input file: glTF buffer and image URIs, an
// OBJ's mtllib, an MTL's map_Kd.
//
// Why: a pipeline that converts uploaded models must not read files the uploader names. A
// reference resolves only inside the input file's folder (its subfolders included) unless the
// user allows external files: no absolute path, no ".." that leaves the folder, no symbolic
// link (of the reference or of any folder on its way) that points out of it, no "file:" URI.
// Anything else is an InputError naming the input file and the reference, raised before the
// target is opened, stat'ed or read (the message says nothing about whether it exists).
#pragma once

#include <string>

namespace slitmap {

// The path to open for reference `ref` found in `input_file` (a path relative to the input's
// folder, as the formats define). Throws InputError if the reference leaves the folder and
// allow_external is false; with allow_external, returns the reference as the format would
// resolve it (absolute, or relative to the input's folder; a "file://" prefix removed).
std::string resolveFileReference(const std::string& input_file, const std::string& ref, bool allow_external);

// True if `path` lies inside `folder` after resolving ".." lexically and symbolic links of its
// existing part (the reference is not required to exist).
bool insideFolder(const std::string& folder, const std::string& path);

}  // namespace slitmap
