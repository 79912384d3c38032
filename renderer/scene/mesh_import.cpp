// renderer/scene/mesh_import.cpp
#include "renderer/scene/mesh_import.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <iostream>

#include "renderer/scene/gltf_loader.h"
#include "renderer/scene/obj_loader.h"
#include "renderer/scene/ply_loader.h"
#include "renderer/scene/shapes.h"

namespace relief {

namespace {

constexpr double kDegenerateSine = 1e-7;
constexpr size_t kListedTriangles = 5;  // degenerate triangles named in messages

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
    return ext;
}

template <glm::length_t N>
bool all_finite(const glm::vec<N, float>& v) {
    for (glm::length_t i = 0; i < N; ++i)
        if (!std::isfinite(v[i])) return false;
    return true;
}

std::string vertex_message(size_t i, const char* what) {
    return "vertex " + std::to_string(i) + ": its " + what + " is not a finite number";
}

}  // namespace

bool is_asset_extension(const std::string& ext) {
    return ext == ".gltf" || ext == ".glb" || ext == ".obj" || ext == ".ply";
}

AssetImport append_asset(const std::string& path, const mat4& transform, Scene& scene) {
    const std::string ext = lower_extension(path);
    if (ext == ".gltf" || ext == ".glb") return append_gltf(path, transform, scene);
    if (ext == ".obj") return append_obj(path, transform, scene);
    if (ext == ".ply") return append_ply(path, transform, scene);
    throw InputError(path + ": expected " + kAssetKinds + ", got \"" + ext + "\"");
}

bool zero_area(const vec3& a, const vec3& b, const vec3& c) {
    const glm::dvec3 p0(a), p1(b), p2(c);
    const double longest = std::max(
        {glm::dot(p1 - p0, p1 - p0), glm::dot(p2 - p0, p2 - p0), glm::dot(p2 - p1, p2 - p1)});
    return glm::length(glm::cross(p1 - p0, p2 - p0)) <= kDegenerateSine * longest;
}

std::string list_indices(const std::vector<size_t>& items, size_t total) {
    std::string s;
    for (size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + std::to_string(items[i]);
    return total > items.size() ? s + ", ..." : s;
}

void warn_at(const std::string& file, const std::string& path, const std::string& message) {
    std::cerr << "warning: " << Location{file, path}.str() << ": " << message << "\n";
}

bool drop_degenerate_triangles(std::vector<uint32_t>& indices, const std::vector<vec3>& positions,
                               bool stitching, const std::string& file, const std::string& path,
                               ProblemList& problems) {
    std::vector<uint32_t> kept;
    kept.reserve(indices.size());
    std::vector<size_t> listed;
    size_t dropped = 0;
    const size_t triangles = indices.size() / 3;
    for (size_t t = 0; t < triangles; ++t) {
        const uint32_t a = indices[3 * t], b = indices[3 * t + 1], c = indices[3 * t + 2];
        if (stitching && (a == b || b == c || a == c)) continue;
        if (zero_area(positions[a], positions[b], positions[c])) {
            if (dropped++ < kListedTriangles) listed.push_back(t);
            continue;
        }
        kept.insert(kept.end(), {a, b, c});
    }
    indices = std::move(kept);
    if (indices.empty()) {
        problems.add(
            file, path,
            triangles == 0
                ? std::string("has no triangles")
                : (triangles == 1 ? std::string("its only triangle is")
                                  : "all " + std::to_string(triangles) + " triangles are") +
                      " degenerate (zero area): triangles " + list_indices(listed, dropped));
        return false;
    }
    if (dropped)
        warn_at(file, path,
                "dropped " + std::to_string(dropped) + " of " + std::to_string(triangles) +
                    " triangles with zero area: " + list_indices(listed, dropped));
    return true;
}

bool append_object_mesh(ObjectMesh m, const mat4& transform, const std::string& file,
                        ProblemList& problems, Scene& scene) {
    for (size_t i = 0; i < m.positions.size(); ++i)
        if (!all_finite(m.positions[i])) {
            problems.add(file, m.path, vertex_message(i, "position"));
            return false;
        }
    for (size_t i = 0; i < m.uvs.size(); ++i)
        if (!all_finite(m.uvs[i])) {
            problems.add(file, m.path, vertex_message(i, "texture coordinate"));
            return false;
        }
    for (size_t i = 0; i < m.colors.size(); ++i)
        if (!all_finite(m.colors[i])) {
            problems.add(file, m.path, vertex_message(i, "colour"));
            return false;
        }
    bool flat = false;
    for (size_t i = 0; i < m.normals.size() && !flat; ++i) {
        const float len = glm::length(m.normals[i]);
        if (!std::isfinite(len)) {
            problems.add(file, m.path, vertex_message(i, "normal"));
            return false;
        }
        flat = len == 0.0f;
        if (!flat) m.normals[i] /= len;
    }
    if (flat) {
        warn_at(file, m.path, "a zero-length normal: the mesh is shaded flat");
        m.normals.clear();
    }

    if (!drop_degenerate_triangles(m.indices, m.positions, false, file, m.path, problems))
        return false;

    Mesh mesh;
    mesh.name = m.name;
    mesh.positions = std::move(m.positions);
    mesh.normals = std::move(m.normals);
    if (!m.uvs.empty()) mesh.uvs.push_back(std::move(m.uvs));
    mesh.colors = std::move(m.colors);
    mesh.indices = std::move(m.indices);
    mesh.material = m.material;
    try {
        transform_mesh(mesh, transform);
    } catch (const InputError& e) {
        problems.add(file, m.path, e.what());
        return false;
    }
    scene.meshes.push_back(std::move(mesh));
    return true;
}

}  // namespace relief
