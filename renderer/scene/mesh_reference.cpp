// renderer/scene/mesh_reference.cpp
#include "renderer/scene/mesh_reference.h"

#include <algorithm>

#include "renderer/scene/mesh_import.h"
#include "renderer/util/error.h"

namespace relief {

void add_mesh_reference(Scene& scene, const std::string& path, const mat4& transform,
                        std::vector<uint32_t> replaces) {
    if (replaces.empty()) throw InputError(path + ": a reference mesh needs meshes to replace");
    Scene high;
    high.source = path;
    high.textures = scene.textures;
    append_asset(path, transform, high);
    if (high.meshes.empty()) throw InputError(path + ": the reference mesh file has no meshes");
    Material material = scene.materials.at(size_t(scene.meshes.at(replaces.front()).material));
    material.detail.clear();
    material.name += " (reference " + path + ")";
    scene.materials.push_back(material);
    MeshReference ref;
    ref.source = path;
    ref.replaces = std::move(replaces);
    ref.meshes = std::move(high.meshes);
    for (Mesh& m : ref.meshes) {
        m.material = int(scene.materials.size() - 1);
        m.displaced = true;  // the ground truth: traced watertight, as displaced geometry is
    }
    scene.mesh_references.push_back(std::move(ref));
}

size_t use_mesh_references(Scene& scene) {
    std::vector<bool> replaced(scene.meshes.size(), false);
    std::vector<Mesh> added;
    for (MeshReference& ref : scene.mesh_references) {
        for (uint32_t i : ref.replaces)
            if (i < replaced.size()) replaced[i] = true;
        for (Mesh& m : ref.meshes) added.push_back(std::move(m));
    }
    scene.mesh_references.clear();
    std::vector<Mesh> kept;
    for (size_t i = 0; i < scene.meshes.size(); ++i)
        if (!replaced[i]) kept.push_back(std::move(scene.meshes[i]));
    size_t triangles = 0;
    for (Mesh& m : added) {
        triangles += m.triangle_count();
        kept.push_back(std::move(m));
    }
    scene.meshes = std::move(kept);
    return triangles;
}

}  // namespace relief
