// Mesh input: reads OBJ (+MTL base-colour texture reference), PLY (ASCII/binary, vertex
// colours, extra elements and properties, faces stored as `tristrips`), OFF and STL through
// OpenMesh's readers, and glTF 2.0 (.gltf/.glb) through tinygltf, into a triangle soup that
// keeps every corner's source UV. Nothing is cleaned here: see mesh_clean.h.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace slitmap {

// Where the base-colour texture of a mesh comes from.
struct TextureRef {
  std::string path;                  // file on disk (OBJ map_Kd, glTF uri), resolved
  std::vector<unsigned char> bytes;  // encoded image bytes when embedded (GLB) or loaded
  std::string mime;                  // "image/png", "image/jpeg" when known
  bool present() const { return !path.empty() || !bytes.empty(); }
};

// A triangle soup exactly as read (polygons fan-triangulated).
struct SourceMesh {
  std::string path;
  std::string format;  // "obj", "ply", "off", "stl", "gltf", "glb"
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
  // One UV triple per triangle (the corners' source UVs), or empty. Always in slitmap's
  // convention: origin at the image's bottom-left (glTF's top-left UVs are flipped on read).
  std::vector<std::array<Eigen::Vector2f, 3>> corner_uv;
  // One RGBA colour in 0..1 per position, or empty.
  std::vector<Eigen::Vector4f> vertex_colors;
  TextureRef base_color;
  long polygons_read = 0;           // faces in the file (polygons or strip triangles)
  long polygons_triangulated = 0;   // faces with more than 3 corners
  std::vector<std::string> notes;   // reader remarks worth reporting
};

// Reads a mesh file. Throws InputError ("<path>: <problem>") for a missing file, a
// directory, an unknown extension, an empty or truncated file, NaN/infinite coordinates,
// out-of-range indices, or a file without triangles.
// References to other files (glTF buffers and images, mtllib, map_Kd) resolve only inside
// the input's folder unless allow_external_files (file_refs.h); one that leaves it is an
// InputError naming the reference, raised before the target is touched.
// max_faces > 0 refuses larger meshes (InputError "<path>: N faces exceed --max-faces M"),
// before allocating for them where the file states its count (OFF, PLY, binary STL).
struct ReadOptions {
  bool allow_external_files = false;
  long max_faces = 0;
};
SourceMesh readMesh(const std::string& path, const ReadOptions& opt = {});

// Checks a mesh built in memory (the Python module's arrays) as the readers check files:
// at least one triangle, finite positions, corner indices in range, one UV triple per
// triangle and one colour per position when given, finite UVs and colours. Throws
// InputError "<name>: <problem>".
void validateSourceMesh(const SourceMesh& mesh, const std::string& name);

// Lower-case extension without the dot ("obj"), or "" if none.
std::string fileExtension(const std::string& path);

}  // namespace slitmap
