// renderer/scene/mesh_import.h: mesh files by extension (glTF, OBJ with its MTL, PLY) and what
// the OBJ and PLY readers share: one mesh in object space made into a Scene mesh.
#pragma once

#include <string>
#include <vector>

#include "renderer/scene/scene.h"
#include "renderer/util/error.h"

namespace relief {

/// Where an import put its data in the Scene (ranges of appended elements).
struct AssetImport {
    size_t first_mesh = 0, mesh_count = 0;
    size_t first_material = 0, material_count = 0;
    size_t first_camera = 0, camera_count = 0;
    size_t first_light = 0, light_count = 0;
};

/// True for the extensions append_asset reads (lower case, with the dot): .gltf, .glb, .obj,
/// .ply.
bool is_asset_extension(const std::string& ext);
/// "a .gltf, .glb, .obj or .ply file", for messages.
inline constexpr const char* kAssetKinds = "a .gltf, .glb, .obj or .ply file";

/// Appends a mesh file through `transform`, chosen by its extension (case-insensitive):
/// append_gltf, append_obj or append_ply. Throws InputError naming the file and the place in it.
AssetImport append_asset(const std::string& path, const mat4& transform, Scene& scene);

/// True when a triangle has zero area relative to its size (loaders drop it): |cross| <= 1e-7
/// times the longest edge squared.
bool zero_area(const vec3& a, const vec3& b, const vec3& c);

/// Removes zero-area triangles from `indices`: a warning naming them when some are, a problem
/// at `path` (and false) when all are. `stitching` (strips and fans, which repeat indices on
/// purpose): triangles with a repeated index are dropped silently.
bool drop_degenerate_triangles(std::vector<uint32_t>& indices, const std::vector<vec3>& positions,
                               bool stitching, const std::string& file, const std::string& path,
                               ProblemList& problems);

/// "3, 17, 20, ..." for messages: the listed items, and "..." when there are more in total.
std::string list_indices(const std::vector<size_t>& items, size_t total);

/// One mesh of an OBJ or PLY file as read, in object space, with glTF's uv convention (v down:
/// the readers flip the files' v up) and indexed triangles.
struct ObjectMesh {
    std::string name;  ///< for messages and `relief` listings
    std::string path;  ///< where it is in the file, for messages ("o Rock", "element face")
    std::vector<vec3> positions;
    std::vector<vec3> normals;  ///< per vertex, or empty (flat shading)
    std::vector<vec2> uvs;      ///< per vertex, or empty
    std::vector<vec4> colors;   ///< linear RGBA per vertex, or empty
    std::vector<uint32_t> indices;
    int material = -1;  ///< index into the scene's materials
};

/// Checks and appends `m` to the scene through `transform`: positions, normals, uvs and colours
/// must be finite (a problem naming the first vertex otherwise), zero-length normals make the
/// mesh flat-shaded, zero-area triangles are dropped with a warning (a problem when all are),
/// normals are made unit. Returns false after adding a problem.
bool append_object_mesh(ObjectMesh m, const mat4& transform, const std::string& file,
                        ProblemList& problems, Scene& scene);

/// Prints "warning: FILE: PATH: MESSAGE" on stderr (loaders' warnings: the render goes on).
void warn_at(const std::string& file, const std::string& path, const std::string& message);

}  // namespace relief
