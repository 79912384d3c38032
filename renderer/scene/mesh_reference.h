// renderer/scene/mesh_reference.h: a high-poly mesh as the ground truth of `relief compare`,
// in place of the low-poly meshes that carry its baked maps (docs/bake.md).
#pragma once

#include <string>
#include <vector>

#include "renderer/scene/scene.h"

namespace relief {

/// Loads the glTF file `path` (through `transform`) as the reference of scene.meshes[i] for
/// every i in `replaces` and adds it to scene.mesh_references. Its meshes take a copy of the
/// first replaced mesh's material with no detail (the high mesh carries the relief itself).
/// Throws InputError naming the file.
void add_mesh_reference(Scene& scene, const std::string& path, const mat4& transform,
                        std::vector<uint32_t> replaces);

/// Puts every mesh reference in place of the meshes it replaces (the reference render of
/// `relief compare`); returns the triangles it added. The references are then cleared.
size_t use_mesh_references(Scene& scene);

}  // namespace relief
