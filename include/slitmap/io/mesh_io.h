// Mesh input: reads OBJ (+ MTL materials), PLY (ASCII/binary, vertex colours, extra elements
// and properties, faces stored as `tristrips`), OFF, STL and glTF 2.0 (.gltf/.glb, through
// tinygltf) into a triangle soup that keeps every corner's source UV and every face's
// material. One reader per format (src/io/read_*.cpp), chosen by extension from one table.
// Nothing is cleaned here: see mesh_clean.h.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace slitmap {

// Where a base-colour image comes from.
struct TextureRef {
  std::string path;                  // file on disk (OBJ map_Kd, glTF uri), resolved
  std::vector<unsigned char> bytes;  // encoded image bytes when embedded (GLB) or loaded
  std::string mime;                  // "image/png", "image/jpeg" when known
  bool present() const { return !path.empty() || !bytes.empty(); }
};

// A surface material as the file states it (docs/formats.md "Materials and textures").
struct Material {
  std::string name;
  TextureRef base_color;  // its base-colour image, if any
  // A set of UDIM tiles: base_color.path holds "<UDIM>" for the tile number 1001 + u + 10 v
  // of the UV square [u, u+1] x [v, v+1] (u in 0..9) that a face's UVs lie in.
  bool udim = false;
  // Linear RGBA multiplying the image, or the vertex colours, or white (glTF
  // baseColorFactor; OBJ Kd of a material without map_Kd on a file without vertex colours).
  Eigen::Vector4f factor = Eigen::Vector4f::Ones();
  // The image's texture transform on the UVs as read (slitmap's convention): uv' = transform
  // (u, v, 1) (glTF KHR_texture_transform, OBJ map_Kd -o / -s).
  Eigen::Matrix<float, 2, 3> transform = (Eigen::Matrix<float, 2, 3>() << 1, 0, 0, 0, 1, 0).finished();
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
  // The file's materials and, per triangle, the index of its material (-1: none); both empty
  // for a file without materials.
  std::vector<Material> materials;
  std::vector<int> face_material;
  long polygons_read = 0;           // faces in the file (polygons or strip triangles)
  long polygons_triangulated = 0;   // faces with more than 3 corners
  std::vector<std::string> notes;   // reader remarks worth reporting
};

// Reads a mesh file (the readers are listed in meshFormats()). Throws InputError
// ("<path>: <problem>") for a missing file, a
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

// The formats readMesh knows, by lower-case extension, in the order the errors list them.
const std::vector<std::string>& meshFormats();

// Lower-case extension without the dot ("obj"), or "" if none.
std::string fileExtension(const std::string& path);

}  // namespace slitmap
