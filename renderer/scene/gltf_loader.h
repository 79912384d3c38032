// renderer/scene/gltf_loader.h: glTF 2.0 (.gltf/.glb) import into a Scene.
#pragma once

#include <memory>
#include <string>

#include "renderer/scene/mesh_import.h"
#include "renderer/scene/scene.h"

namespace tinygltf {
class Model;
}

namespace relief {

/// Appends the default scene of a glTF file (all scenes' roots when there is no default):
/// meshes flattened to world space through `transform` * node transforms, gltf_pbr
/// materials, perspective cameras and KHR_lights_punctual lights. The file is validated first
/// (bounds, indices, NaNs, degenerate triangles, uris, GLB chunks); every problem is reported
/// in one InputError naming the file and the JSON path (e.g. "accessors[3].count").
AssetImport append_gltf(const std::string& path, const mat4& transform, Scene& scene);

/// One mesh primitive decoded in object space as the loader reads it (normals unit, TANGENT w
/// forced to +-1 and dropped without NORMAL, strips and fans as triangle lists), before the
/// loader drops zero-area triangles and generates tangents.
struct GltfPrimitive {
    size_t mesh = 0, primitive = 0;
    std::string path;  ///< "meshes[0].primitives[1]"
    bool ok = false;   ///< false for points and lines (skipped by the loader)
    std::vector<vec3> positions;
    std::vector<vec3> normals;  ///< empty: NORMAL missing (or zero-length: flat shading)
    std::vector<vec4> tangents;
    std::vector<std::vector<vec2>> uvs;  ///< uvs[set][vertex]; a missing set is empty
    std::vector<uint32_t> indices;       ///< 3 per triangle, every triangle of the file
    std::vector<bool> degenerate;        ///< per triangle: zero area, dropped by the loader
    int material = -1;                   ///< glTF material index, -1 = default
};

/// A glTF file read and validated exactly as append_gltf reads it, for tools that inspect or
/// rewrite the document itself (relief tangents, relief lint). Throws InputError naming the
/// file and JSON path on any problem.
struct GltfDocument {
    std::string file;
    std::string base_dir;                          ///< the asset's folder, absolute
    std::shared_ptr<const tinygltf::Model> model;  ///< as tinygltf read it (images not decoded)
    std::vector<std::string> image_files;          ///< per image: the file OpenImageIO reads
    std::vector<GltfPrimitive> primitives;         ///< every primitive, in mesh order
    std::shared_ptr<TextureStore> textures;        ///< owns the files of embedded images
};
/// `allow_missing_uv_sets`: a primitive lacking a TEXCOORD_n its material reads is accepted
/// (for relief lint, which reports it) instead of being a problem.
GltfDocument read_gltf_document(const std::string& path, bool allow_missing_uv_sets = false);

}  // namespace relief
