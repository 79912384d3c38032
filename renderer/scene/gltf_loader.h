// renderer/scene/gltf_loader.h: glTF 2.0 (.gltf/.glb) import into a Scene.
#pragma once

#include <string>

#include "renderer/scene/scene.h"

namespace relief {

/// Where an import put its data in the Scene (ranges of appended elements).
struct GltfImport {
    size_t first_mesh = 0, mesh_count = 0;
    size_t first_material = 0, material_count = 0;
    size_t first_camera = 0, camera_count = 0;
    size_t first_light = 0, light_count = 0;
};

/// Appends the default scene of a glTF file (all scenes' roots when there is no default):
/// meshes flattened to world space through `transform` * node transforms, gltf_pbr
/// materials, perspective cameras and KHR_lights_punctual lights. The file is validated first
/// (bounds, indices, NaNs, degenerate triangles, uris, GLB chunks); every problem is reported
/// in one InputError naming the file and the JSON path (e.g. "accessors[3].count").
GltfImport append_gltf(const std::string& path, const mat4& transform, Scene& scene);

}  // namespace relief
