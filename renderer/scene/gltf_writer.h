// renderer/scene/gltf_writer.h: writing meshes as a glTF 2.0 asset (a .gltf and its .bin), for
// baked low-poly copies with their maps (`relief bake --write-gltf`) and for exporting Relief's
// own geometry (tests build high-poly references from displaced meshes this way).
#pragma once

#include <string>
#include <vector>

#include "renderer/scene/scene.h"

namespace relief {

/// A glTF material to attach to the written meshes: a normal map and base colour factor.
struct GltfWriteMaterial {
    std::string name = "material";
    std::string normal_texture;  ///< image uri relative to the .gltf ("" = none)
    int normal_tex_coord = 0;
    float normal_scale = 1.0f;
    vec4 base_color{0.8f, 0.8f, 0.8f, 1.0f};
    float metallic = 0.0f, roughness = 0.5f;
};

/// Writes `meshes` (world-space positions; their normals and tangents taken to world space) as
/// one node per mesh with identity transforms, every uv set, uint32 indices and, when given,
/// `material` on every primitive. `path` ends in .gltf; the buffer goes beside it as
/// <stem>.bin. Both are written to temporary files and renamed. InputError on failure.
void write_gltf(const std::vector<Mesh>& meshes, const std::string& path,
                const GltfWriteMaterial* material = nullptr);

}  // namespace relief
