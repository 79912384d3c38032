// renderer/scene/gltf_writer.cpp
#include "renderer/scene/gltf_writer.h"

#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "renderer/util/atomic_file.h"
#include "renderer/util/error.h"

namespace relief {

namespace {

/// The binary buffer and the accessors that view it.
struct BufferBuilder {
    std::string bytes;
    nlohmann::json views = nlohmann::json::array();
    nlohmann::json accessors = nlohmann::json::array();

    /// Appends floats of `components` per element; returns the accessor index.
    int add_floats(const std::vector<float>& v, int components, bool with_bounds,
                   int target = 34962) {
        align();
        const size_t offset = bytes.size();
        bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(float));
        views.push_back({{"buffer", 0},
                         {"byteOffset", offset},
                         {"byteLength", v.size() * sizeof(float)},
                         {"target", target}});
        const size_t count = v.size() / size_t(components);
        nlohmann::json a = {{"bufferView", views.size() - 1},
                            {"componentType", 5126},
                            {"count", count},
                            {"type", components == 2   ? "VEC2"
                                     : components == 3 ? "VEC3"
                                                       : "VEC4"}};
        if (with_bounds) {
            std::vector<float> lo(size_t(components), 1e30f), hi(size_t(components), -1e30f);
            for (size_t i = 0; i < count; ++i)
                for (int c = 0; c < components; ++c) {
                    const float x = v[i * size_t(components) + size_t(c)];
                    lo[size_t(c)] = std::min(lo[size_t(c)], x);
                    hi[size_t(c)] = std::max(hi[size_t(c)], x);
                }
            a["min"] = lo;
            a["max"] = hi;
        }
        accessors.push_back(a);
        return int(accessors.size() - 1);
    }
    int add_indices(const std::vector<uint32_t>& v) {
        align();
        const size_t offset = bytes.size();
        bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(uint32_t));
        views.push_back({{"buffer", 0},
                         {"byteOffset", offset},
                         {"byteLength", v.size() * sizeof(uint32_t)},
                         {"target", 34963}});
        accessors.push_back({{"bufferView", views.size() - 1},
                             {"componentType", 5125},
                             {"count", v.size()},
                             {"type", "SCALAR"}});
        return int(accessors.size() - 1);
    }
    void align() {
        while (bytes.size() % 4) bytes.push_back('\0');
    }
};

}  // namespace

void write_gltf(const std::vector<Mesh>& meshes, const std::string& path,
                const GltfWriteMaterial* material) {
    namespace fs = std::filesystem;
    const fs::path file(path);
    if (file.extension() != ".gltf") throw InputError(path + ": expected a .gltf file name");
    const std::string bin_name = file.stem().string() + ".bin";
    BufferBuilder buffer;
    nlohmann::json gltf_meshes = nlohmann::json::array(), nodes = nlohmann::json::array();
    for (const Mesh& m : meshes) {
        std::vector<float> pos, nrm, tan;
        for (const vec3& p : m.positions) pos.insert(pos.end(), {p.x, p.y, p.z});
        nlohmann::json attributes = {{"POSITION", buffer.add_floats(pos, 3, true)}};
        if (!m.normals.empty()) {
            for (size_t i = 0; i < m.positions.size(); ++i) {
                const vec3 n = m.world_normal(i);
                nrm.insert(nrm.end(), {n.x, n.y, n.z});
            }
            attributes["NORMAL"] = buffer.add_floats(nrm, 3, false);
            if (m.tangents.size() == m.positions.size()) {
                for (size_t i = 0; i < m.positions.size(); ++i) {
                    const vec4 t = m.world_tangent(i);
                    tan.insert(tan.end(), {t.x, t.y, t.z, t.w < 0.0f ? -1.0f : 1.0f});
                }
                attributes["TANGENT"] = buffer.add_floats(tan, 4, false);
            }
        }
        for (size_t set = 0; set < m.uvs.size(); ++set) {
            std::vector<float> uv;
            for (const vec2& t : m.uvs[set]) uv.insert(uv.end(), {t.x, t.y});
            attributes["TEXCOORD_" + std::to_string(set)] = buffer.add_floats(uv, 2, false);
        }
        std::vector<uint32_t> indices;
        for (size_t t = 0; t < m.triangle_count(); ++t) {
            const glm::uvec3 c = m.triangle(t);
            indices.insert(indices.end(), {c.x, c.y, c.z});
        }
        nlohmann::json primitive = {
            {"attributes", attributes}, {"indices", buffer.add_indices(indices)}, {"mode", 4}};
        if (material) primitive["material"] = 0;
        gltf_meshes.push_back({{"name", m.name}, {"primitives", {primitive}}});
        nodes.push_back({{"mesh", nodes.size()}, {"name", m.name}});
    }
    buffer.align();
    nlohmann::json scene_nodes = nlohmann::json::array();
    for (size_t i = 0; i < nodes.size(); ++i) scene_nodes.push_back(i);
    nlohmann::json gltf = {{"asset", {{"version", "2.0"}, {"generator", "Relief"}}},
                           {"scene", 0},
                           {"scenes", {{{"nodes", scene_nodes}}}},
                           {"nodes", nodes},
                           {"meshes", gltf_meshes},
                           {"buffers", {{{"uri", bin_name}, {"byteLength", buffer.bytes.size()}}}},
                           {"bufferViews", buffer.views},
                           {"accessors", buffer.accessors}};
    if (material) {
        nlohmann::json mat = {{"name", material->name},
                              {"pbrMetallicRoughness",
                               {{"baseColorFactor",
                                 {material->base_color.x, material->base_color.y,
                                  material->base_color.z, material->base_color.w}},
                                {"metallicFactor", material->metallic},
                                {"roughnessFactor", material->roughness}}}};
        if (!material->normal_texture.empty()) {
            mat["normalTexture"] = {{"index", 0},
                                    {"texCoord", material->normal_tex_coord},
                                    {"scale", material->normal_scale}};
            gltf["textures"] = {{{"source", 0}}};
            gltf["images"] = {{{"uri", material->normal_texture}}};
        }
        gltf["materials"] = {mat};
    }
    const std::string bin_path = (file.parent_path() / bin_name).string();
    write_text_atomically(bin_path, buffer.bytes);
    write_text_atomically(path, gltf.dump(1) + "\n");
}

}  // namespace relief
